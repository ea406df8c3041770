"""The ``Result`` of a solve and its JSON schema (save/load with a version check)."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..core.errors import InputError, read_document
from ..core.interpolation import FIRST_ORDER_HOLD, INTERPOLATIONS, Interpolation, interpolation
from ..core.registry import find, register, type_name

SCHEMA_VERSION = 1


@dataclass
class Result:
    """Named time series and metadata of one trajectory (SI units).

    ``x`` has one row per knot (columns ``state_names``), ``u`` likewise for
    ``input_names``; ``input_interpolation`` says how u is meant between knots (an
    :class:`~drake_energy.core.interpolation.Interpolation`; its name is looked up when the
    result is made, and written to files).  ``xdot``
    (collocation results) holds the dynamics' state derivatives at the knots, so that
    :meth:`state_trajectory` is the collocation's own cubic Hermite interpolant.
    ``solver_converged`` is the solver's own verdict, ``success`` that and the
    verification's; ``objective_J`` is what was minimized (energy, plus a terminal penalty
    or time weight where the problem has one).  ``extra`` holds free-form diagnostics.
    """

    t: np.ndarray
    state_names: list
    x: np.ndarray
    input_names: list
    u: np.ndarray
    input_interpolation: Interpolation
    energy_J: float
    tf_s: float
    success: bool
    solver: str
    solver_status: str
    iterations: int | None
    solve_time_s: float
    vehicle: str = ""
    knots: int | None = None
    method: str = ""  # "collocation", "transcription", "indirect", "closed loop"
    solver_name: str = ""  # e.g. "IPOPT (CasADi, exact Hessian)"
    solver_converged: bool | None = None
    objective_J: float | None = None
    problem: dict = field(default_factory=dict)
    verification: dict = field(default_factory=dict)
    battery: dict | None = None
    extra: dict = field(default_factory=dict)
    xdot: np.ndarray | None = None  # d/dt of x at the knots (SI units per second)
    schema_version: int = SCHEMA_VERSION

    @classmethod
    def of_trajectory(cls, *, t, state_names, x, energy, input_names, u,
                      interpolation: Interpolation | str,
                      **fields) -> "Result":
        """The one constructor of computed results (solves, the indirect method, closed-loop
        flights): times ``t`` [s], states ``x`` (N, n) named ``state_names``, the energy
        spent so far ``energy`` (N) [J] appended as the column ``energy_J``, inputs ``u``
        (N, m) held by ``interpolation``; ``energy_J`` and ``tf_s`` are the last sample's
        unless given; ``fields`` are the other fields (success, solver, status, ...)."""
        t, energy = np.asarray(t, float), np.asarray(energy, float)
        fields.setdefault("energy_J", float(energy[-1]))
        fields.setdefault("tf_s", float(t[-1]))
        return cls(t=t, state_names=list(state_names) + ["energy_J"],
                   x=np.column_stack([np.asarray(x, float), energy]),
                   input_names=list(input_names), u=np.asarray(u, float),
                   input_interpolation=interpolation, **fields)

    def __post_init__(self):
        self.input_interpolation = interpolation(self.input_interpolation)

    def state(self, name: str) -> np.ndarray:
        """Knot values of one state by name."""
        return self.x[:, self.state_names.index(name)]

    def input(self, name: str) -> np.ndarray:
        """Knot values of one input by name."""
        return self.u[:, self.input_names.index(name)]

    def state_trajectory(self):
        """The states between knots as the transcription means them, a Drake
        ``PiecewisePolynomial`` (columns ``state_names``, SI): cubic Hermite through the
        knot values and the dynamics' derivatives for collocation (what
        ``DirectCollocation.ReconstructStateTrajectory`` returns), piecewise linear
        otherwise (explicit Euler's straight steps; dense simulated samples)."""
        from pydrake.trajectories import PiecewisePolynomial
        if self.xdot is not None:
            return PiecewisePolynomial.CubicHermite(self.t, self.x.T, self.xdot.T)
        return PiecewisePolynomial.FirstOrderHold(self.t, self.x.T)

    def input_trajectory(self):
        """The inputs between knots (columns ``input_names``, SI), a Drake
        ``PiecewisePolynomial``: first-order hold or zero-order hold, per
        ``input_interpolation``."""
        return self.input_interpolation.trajectory(self.t, self.u.T)

    def sample(self, t) -> tuple:
        """States (M, n_x) and inputs (M, n_u) at times ``t`` [s] from the interpolants."""
        t = np.clip(np.atleast_1d(np.asarray(t, float)), self.t[0], self.t[-1])
        X, U = self.state_trajectory(), self.input_trajectory()
        return X.vector_values(t).T, U.vector_values(t).T

    def power(self, t) -> np.ndarray | None:
        """Electrical power [W] at times ``t`` [s]: the derivative of the energy column's
        interpolant (at a collocation result's knots, the motors' e*i of the dynamics);
        None without an energy column."""
        if "energy_J" not in self.state_names:
            return None
        k = self.state_names.index("energy_J")
        return self.state_trajectory().derivative(1).vector_values(np.atleast_1d(t))[k]

    @property
    def stopped_by_time(self) -> bool:
        """Whether a wall-clock budget the user gave (``--time-limit``) stopped the solve:
        then the user's limit stopped it, not the problem (how far it got depends on the
        machine's load): IPOPT's ``Maximum_WallTime_Exceeded``, the indirect method's
        "time_limit"."""
        status = self.solver_status or ""
        return bool(self.extra.get("stopped_by_time")) or "WallTime" in status \
            or "CpuTime" in status

    def to_dict(self) -> dict:
        d = {"type": type_name(Result), **asdict(self)}
        d["input_interpolation"] = self.input_interpolation.name
        d["t"] = self.t.tolist()
        d["x"] = self.x.tolist()
        d["u"] = self.u.tolist()
        extra = d.pop("extra")
        if d["xdot"] is None:
            d.pop("xdot")
        else:
            d["xdot"] = np.asarray(self.xdot).tolist()
        if d["battery"] is None:
            d.pop("battery")
        d.update(extra)
        return _jsonable(d)

    def save(self, path) -> None:
        Path(path).write_text(json.dumps(self.to_dict(), indent=1))

    @staticmethod
    def from_dict(d: dict, source: str = "<dict>") -> "Result":
        version = d.get("schema_version", 1)
        if not isinstance(version, int) or isinstance(version, bool) or version < 1:
            raise InputError(f"{source}: field 'schema_version' must be a positive integer, "
                             f"got {version!r}"[:200])
        if version > SCHEMA_VERSION:
            raise InputError(f"{source}: schema version {version} is newer than this "
                             f"drake_energy understands ({SCHEMA_VERSION}); upgrade the package")
        required = ["t", "state_names", "x", "input_names", "u", "energy_J", "tf_s", "success"]
        missing = [k for k in required if k not in d]
        if missing:
            bench = (isinstance(d.get("problem"), dict)
                     and d["problem"].get("kind") == "rehberg2023" and source.endswith(".json"))
            raise InputError(f"{source}: not a drake_energy result, missing keys: "
                             + ", ".join(missing)
                             + (f" (a benchmark solution in its own form: its package result "
                                f"is {source[:-5]}.result.json)" if bench else ""))
        if "type" in d:  # files written before the type key have none
            find(d["type"], Result, "result")
        known = {f for f in Result.__dataclass_fields__ if f != "extra"} | {"type"}
        extra = {k: v for k, v in d.items() if k not in known}
        t, x, u, state_names, input_names = _checked_arrays(d, source)
        check_fields(d, source)
        problem = d.get("problem") or {}
        if problem.get("world") is not None:
            _check_world(problem["world"], source)
        named = problem.get("vehicle")
        if named and d.get("vehicle") and named != d["vehicle"]:
            raise InputError(f"{source}: the result names two vehicles, '{d['vehicle']}' "
                             f"(field 'vehicle') and '{named}' (its problem's): which flew?")
        xdot = None
        if d.get("xdot") is not None:
            xdot = _array(d, "xdot", x.shape, "the state derivatives at the knots", source)
        return Result(
            t=t, state_names=state_names, x=x, input_names=input_names, u=u,
            input_interpolation=d.get("input_interpolation", FIRST_ORDER_HOLD.name),
            energy_J=float(d["energy_J"]), tf_s=float(d["tf_s"]), success=bool(d["success"]),
            solver=d.get("solver", ""), solver_status=d.get("solver_status", ""),
            iterations=d.get("iterations"), solve_time_s=float(d.get("solve_time_s", 0.0)),
            vehicle=d.get("vehicle", ""), knots=d.get("knots"), method=d.get("method", ""),
            solver_name=d.get("solver_name", ""), solver_converged=d.get("solver_converged"),
            objective_J=d.get("objective_J"), problem=d.get("problem") or {},
            verification=d.get("verification") or {}, battery=d.get("battery"), extra=extra,
            xdot=xdot, schema_version=version)

    @staticmethod
    def load(path) -> "Result":
        p = Path(path)
        d = read_document(p, "result", json.loads, (json.JSONDecodeError,), "JSON")
        if not isinstance(d, dict):
            raise InputError(f"result file {p} holds a JSON {type(d).__name__}, not an object")
        return Result.from_dict(d, source=str(p))


register(Result)

# problem kinds a result may hold besides the time modes' (problems.modes): a closed-loop
# flight of the sliding-mode baseline, a Rehberg et al. 2023 benchmark problem
# (problems.benchmark.BenchmarkProblem.kind)
OTHER_KINDS = ("closed_loop_baseline", "rehberg2023")


def problem_kinds() -> tuple:
    """The problem kinds a result file may name: every registered time mode's (the
    registry's: a new mode needs no list here) and :data:`OTHER_KINDS`."""
    from ..problems.modes import mode_kinds
    return mode_kinds() + OTHER_KINDS


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def check_fields(d: dict, source: str = "<dict>") -> None:
    """The scalar fields of a result dict, field by field: types, finiteness, signs, a known
    problem kind and the problem's numbers (InputError naming the field).  The arrays are
    :func:`_checked_arrays`'s."""
    def bad(key, rule):
        shown = repr(_field(d, key))
        raise InputError(f"{source}: field '{key}' must be {rule}, got "
                         f"{shown[:60] + '...' if len(shown) > 60 else shown}")
    bad.source = source

    if not isinstance(d["success"], bool):
        bad("success", "true or false")
    if d["tf_s"] <= 0:
        bad("tf_s", "a positive end time [s]")
    t_end = d["t"][-1] - d["t"][0]
    if abs(d["tf_s"] - t_end) > 1e-6 * max(1.0, abs(t_end)):
        raise InputError(f"{source}: field 'tf_s' ({d['tf_s']!r} s) is not the span of the "
                         f"knot times 't' ({t_end!r} s)")
    if d["energy_J"] < 0 and d["success"]:
        bad("energy_J", "an energy >= 0 [J] (a verified flight spends energy)")
    for key in ("solver", "solver_status", "vehicle", "method", "solver_name"):
        if key in d and not isinstance(d[key], str):
            bad(key, "a string")
    held = d.get("input_interpolation", FIRST_ORDER_HOLD.name)
    if not isinstance(held, str) or held not in INTERPOLATIONS:
        bad("input_interpolation", " or ".join(INTERPOLATIONS))
    for key, lo in (("iterations", 0), ("knots", 2)):
        v = d.get(key)
        if v is not None and not (isinstance(v, int) and not isinstance(v, bool) and v >= lo):
            bad(key, f"an integer >= {lo} or null")
    if "solve_time_s" in d and not (_is_number(d["solve_time_s"]) and d["solve_time_s"] >= 0):
        bad("solve_time_s", "a time >= 0 [s]")
    if d.get("objective_J") is not None and not _is_number(d["objective_J"]):
        bad("objective_J", "a finite number [J] or null")
    if d.get("solver_converged") is not None and not isinstance(d["solver_converged"], bool):
        bad("solver_converged", "true, false or null")
    for key in ("problem", "verification"):
        if d.get(key) is not None and not isinstance(d[key], dict):
            bad(key, "an object")
    if d.get("battery") is not None and not isinstance(d["battery"], dict):
        bad("battery", "an object or null")
    _check_problem(d, d.get("problem") or {}, bad)


def _field(d: dict, key: str):
    """``d``'s value at a dotted ``key`` ("problem.goal")."""
    for part in key.split("."):
        d = d.get(part) if isinstance(d, dict) else None
    return d


def _check_problem(d: dict, problem: dict, bad) -> None:
    """The problem a result was planned in: a known kind, finite positions of the result's
    dimension, finite angles, positive times and vehicle figures."""
    time = problem.get("time")
    if time is not None:
        if not isinstance(time, dict):
            bad("problem.time", "a time mode {type: ..., its fields}")
        _check_time(time, bad)
    _check_types(problem, "problem", bad.source)
    kinds = problem_kinds()
    if "kind" in problem and problem["kind"] not in kinds:
        bad("problem.kind", "one of " + ", ".join(kinds))
    for key in ("start", "goal"):
        v = problem.get(key)
        if v is not None and not (isinstance(v, list) and len(v) in (2, 3)
                                  and all(_is_number(c) for c in v)):
            bad(f"problem.{key}", "a list of 2 or 3 finite coordinates [m]")
    for key in ("drag", "wind"):
        v = problem.get(key)
        if v is not None and not (isinstance(v, list) and all(_is_number(c) for c in v)):
            bad(f"problem.{key}", "a list of finite numbers")
    for key in ("start_yaw", "goal_yaw", "terminal_weight"):
        if problem.get(key) is not None and not _is_number(problem[key]):
            bad(f"problem.{key}", "a finite number")
    for key in ("mass_kg", "w_max_rad_s", "hover_speed_rad_s", "max_rotor_accel", *TIMES):
        v = problem.get(key)
        if v is not None and not (_is_number(v) and v > 0):
            bad(f"problem.{key}", "a positive finite number or null")
    for key in ("name", "model", "vehicle", "inputs"):
        if key in problem and not isinstance(problem[key], str):
            bad(f"problem.{key}", "a string")
    via = problem.get("via")
    if via is not None and not (isinstance(via, list) and all(
            isinstance(w, dict) and isinstance(w.get("position"), list)
            and all(_is_number(c) for c in w["position"]) for w in via)):
        bad("problem.via", "a list of waypoints {position: [finite coordinates], ...}")


TIMES = ("tf", "tf_min", "tf_max", "energy_J")  # a time mode's numbers that are > 0


def _check_time(time: dict, bad) -> None:
    """A problem's time mode: a registered mode (its module imported when the type names one
    outside the package) with positive times and budget."""
    from ..problems.modes import mode_class
    try:
        mode_class(time.get("type"))
    except InputError as e:
        raise InputError(f"{bad.source}: field 'problem.time': {e}") from None
    for key in TIMES:
        v = time.get(key)
        if v is not None and not (_is_number(v) and v > 0):
            bad(f"problem.time.{key}", "a positive finite number or null")


def _check_types(data, key: str, source: str) -> None:
    """Every type key in ``data`` naming a class outside the package (an extra term of the
    user's) names a registered class, its module importable, else one line naming the
    field, the type and why.  The package's own are found when they are read (importing
    them here would load pydrake before the CLI's refusals)."""
    if isinstance(data, list):
        for i, v in enumerate(data):
            _check_types(v, f"{key}[{i}]", source)
    elif isinstance(data, dict):
        name = data.get("type")
        if isinstance(name, str) and ":" in name and not name.startswith("drake_energy."):
            try:
                find(name)
            except InputError as e:
                raise InputError(f"{source}: field '{key}': {e}") from None
        for k, v in data.items():
            if isinstance(v, (dict, list)):
                _check_types(v, f"{key}.{k}", source)


def _check_world(world, source: str) -> None:
    """The world a result was planned in is read back as a World (its shapes checked)."""
    from ..problems.world import World
    try:
        if not isinstance(world, dict):
            raise InputError(f"must be a table, got {type(world).__name__}")
        World.from_dict(world)
    except (InputError, TypeError, ValueError, KeyError) as e:
        raise InputError(f"{source}: field 'problem.world' is not a valid world: "
                         f"{e}") from None


def _names(d: dict, key: str, source: str) -> list:
    names = d[key]
    if not (isinstance(names, list) and names and all(isinstance(n, str) for n in names)):
        raise InputError(f"{source}: field '{key}' must be a non-empty list of names, got "
                         f"{str(names)[:60]}")
    return names


def _array(d: dict, key: str, shape: tuple, what: str, source: str) -> np.ndarray:
    try:
        a = np.asarray(d[key], dtype=float)
    except (TypeError, ValueError):
        a = None
    if a is None or a.shape != shape:
        got = "non-numbers" if a is None else f"shape {a.shape}"
        raise InputError(f"{source}: field '{key}' must be a {shape} array of numbers "
                         f"({what}), got {got}")
    return a


def _checked_arrays(d: dict, source: str):
    """t, x, u and the names, their types and shapes checked against each other."""
    state_names = _names(d, "state_names", source)
    input_names = _names(d, "input_names", source)
    t = d["t"]
    n = len(t) if isinstance(t, list) else -1
    t = _array(d, "t", (max(n, 0),), "knot times [s]", source)
    if n < 2 or not np.all(np.isfinite(t)) or not np.all(np.diff(t) > 0):
        raise InputError(f"{source}: field 't' must be at least two increasing finite times "
                         "[s]")
    x = _array(d, "x", (n, len(state_names)), "one row per knot, one column per state name",
               source)
    u = _array(d, "u", (n, len(input_names)), "one row per knot, one column per input name",
               source)
    for key, a in (("x", x), ("u", u)):
        if not np.all(np.isfinite(a)):
            raise InputError(f"{source}: field '{key}' holds NaN or infinite values (a failed "
                             "solve's iterate?): nothing to replay, export or fly")
    for key in ("energy_J", "tf_s"):
        if (not isinstance(d[key], (int, float)) or isinstance(d[key], bool)
                or not math.isfinite(d[key])):
            raise InputError(f"{source}: field '{key}' must be a finite number, got "
                             f"{d[key]!r}")
    return t, x, u, state_names, input_names


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def has_world(result) -> bool:
    """Whether the result's problem has obstacles or a geofence to draw."""
    w = (result.problem or {}).get("world") or {}
    return bool(w.get("obstacles") or w.get("geofence"))
