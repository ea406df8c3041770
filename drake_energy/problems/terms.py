"""Problem terms: each part of a problem brings its constraints (or cost) and its own check.

A term implements

* ``add_to(tr)``: its rows, placed by the transcription ``tr``
  (:class:`~drake_energy.transcription.Transcription`) with its placement vocabulary, in SI
  units: ``tr.subject_to(what, lb, ub, grid=...)`` (state bounds or expressions of the
  states at the knots of ``grid``: "knots", "path", "initial", "final" or knot numbers;
  expressions of the position at the "interior" points; rows between knots on
  "intervals"; the time at a knot), ``tr.add_input_bounds``, ``tr.add_running_cost``,
  ``tr.add_final_cost``, ``tr.add_time_cost``, ``tr.add_drawn_energy``, and for variables
  and rows of its own ``tr.add_states`` / ``tr.extension``; a term never touches the Drake
  program itself (``tests/test_layers.py``);
* ``check(flight, tol) -> (fields, checks)``: what the verified flight shows of it, measured
  on the result's dense interpolant and its open-loop replay (``flight``:
  :class:`~drake_energy.verification.verify.Flight`), as report fields and named pass/fail checks;
  optionally ``refine(flight, tol)``: a per-interval ratio (> 1: split that interval).

``Result.success`` is the conjunction of every term's checks (and the dynamics' own), so a
constraint cannot ship without the check that it holds in the flight.  The time modes
(:mod:`.modes`) follow the same contract.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.registry import build, find, register, to_data

# The inner Bernstein control points of w on the two halves of an interval, as
# g = w_k + h (p0 a_k + p1 a_k+1): see RotorBoundsBetweenKnots.
INNER_CONTROL_POINTS = ((1 / 4, 0.0), (3 / 8, 1 / 8), (1 / 2, 1 / 4))


class Term:
    """A constraint or cost of a problem, with its check (see the module docstring).

    A term a problem carries in ``extra_terms`` is a frozen dataclass of its own
    parameters (the problem it belongs to is ``tr.problem`` and ``flight.problem``); it
    round-trips through :func:`term_to_dict` / :func:`term_from_dict`, found by its import
    path (every subclass registers itself: :mod:`drake_energy.core.registry`)."""

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        register(cls)

    def add_to(self, tr) -> None:
        raise NotImplementedError

    def check(self, flight, tol) -> tuple[dict, dict]:
        raise NotImplementedError

    def refine(self, flight, tol) -> np.ndarray | None:
        """Per-interval ratio (N-1) of what this term needs to what the mesh gives (> 1:
        split); None when the mesh does not matter to it."""
        return None


@dataclass(frozen=True)
class BoundaryStates(Term):
    """The start state, and the end: imposed (``weight`` None) or the terminal penalty
    h = weight ||x(T) - x_T||^2 [J] (morbidi2021 eq. 3) on the problem's terminal states."""

    problem: object

    def add_to(self, tr) -> None:
        p = self.problem
        n = len(tr.state_names)
        x0 = np.append(p.x_start[:n], 0.0)  # and no energy spent yet
        tr.subject_to(range(n + 1), x0, x0, grid="initial")
        fixed = [i for i in p.terminal_indices if i < n]
        xf = p.x_goal[fixed]
        if p.terminal_weight is None:
            tr.subject_to(fixed, xf, xf, grid="final")
        else:
            tr.add_final_cost(fixed, xf, p.terminal_weight)
        add_sign_bounds(tr, on_sphere(tr.model, tr.model.state_names, p.x_goal)[1], p.x_goal,
                        "final")

    def check(self, flight, tol) -> tuple[dict, dict]:
        """The optimum's last knot reaches the goal (the states imposed at tf); the replay's
        rotor speeds end at theirs."""
        p, m = self.problem, flight.model
        imposed = np.isin(np.arange(m.n_x), p.terminal_indices)
        knot_err = np.where(imposed, flight.result.x[-1, :m.n_x] - p.x_goal, 0.0)
        sim_err = np.where(imposed, flight.sim["x"][-1] - p.x_goal, 0.0)
        fields = dict(
            knot_terminal_position_error_m=float(np.linalg.norm(knot_err[list(m.position)])),
            knot_terminal_velocity_error_m_s=float(np.linalg.norm(knot_err[list(m.velocity)])),
            knot_terminal_attitude_error_rad=float(np.max(np.abs(knot_err[list(m.attitude)]))),
            terminal_rotor_speed_error_rad_s=float(np.max(np.abs(sim_err[m.rotors]))),
            terminal_state_imposed=[m.state_names[i] for i in p.terminal_indices])
        checks = dict(
            end=(fields["knot_terminal_position_error_m"] <= tol.position_m
                 and fields["knot_terminal_velocity_error_m_s"] <= tol.velocity_m_s
                 and fields["knot_terminal_attitude_error_rad"] <= tol.attitude_rad),
            rotor_speed=fields["terminal_rotor_speed_error_rad_s"] <= tol.rotor_speed_rad_s)
        return fields, checks


@dataclass(frozen=True)
class Bounds(Term):
    """State bounds (rotor speeds in [0, w_max] always) and the input bound, at every knot;
    with a headroom, the reduced bounds (:attr:`~.problem._FlightProblem.w_max_plan`,
    ``accel_bound``), checked as ``rotor_headroom``."""

    problem: object

    def add_to(self, tr) -> None:
        n = len(tr.state_names)
        lo, hi = self.problem.state_lower_upper()
        for k in tr.knots("all"):
            tr.subject_to(range(n), lo[:n], hi[:n], grid=k)
            tr.add_input_bounds(k)

    def check(self, flight, tol) -> tuple[dict, dict]:
        """Largest excursions beyond the bounds, on the replay's dense grid and on the
        result's interpolant."""
        p, m = self.problem, flight.model
        lo, hi = p.state_lower_upper()

        def beyond(x):
            return float(np.max(np.maximum(lo - x, 0.0) + np.maximum(x - hi, 0.0)))

        x, w = flight.sim["x"], flight.sim["x"][:, m.rotors]
        fields = dict(
            max_rotor_speed_rad_s=float(np.max(w)), min_rotor_speed_rad_s=float(np.min(w)),
            max_abs_rotor_accel_rad_s2=float(np.max(np.abs(flight.sim["u"]))),
            max_state_bound_violation=beyond(x),
            max_state_bound_violation_interpolant=beyond(flight.dense_x[:, :m.n_x]),
            max_rotor_speed_bound_violation=float(np.max(
                np.maximum(-w, 0.0) + np.maximum(w - p.w_max_plan, 0.0))),
            max_rotor_accel_bound_violation=0.0 if p.accel_bound is None else float(np.max(
                np.maximum(np.abs(flight.sim["u"]) - p.accel_bound, 0.0))))
        worst = max(fields[k] for k in fields if k.endswith("violation")
                    or k.endswith("violation_interpolant"))
        checks = dict(bounds=worst <= tol.bound_violation)
        if p.headroom:
            fields.update(self._headroom(flight))
            checks["rotor_headroom"] = fields["rotor_headroom_violation"] <= tol.bound_violation
        return fields, checks

    def _headroom(self, flight) -> dict:
        """What the plan promised by its ``headroom``: its rotor speeds (the replay's and the
        interpolant's, whose exact peaks between knots :func:`interval_extrema` gives) below
        the reduced w_max and its accelerations below the reduced bound, and its least
        margin to the true limits [%]."""
        p, r = self.problem, flight.model.rotors
        top = max(float(np.max(flight.sim["x"][:, r])), float(np.max(flight.dense_x[:, r])))
        if flight.result.input_interpolation.linear:
            top = max(top, float(np.max(interval_extrema(flight.result, p.model.rotors)[0])))
        a = float(np.max(np.abs(flight.sim["u"])))
        limit, bound = p.rotor_accel_limit, p.accel_bound
        over = max(top - p.w_max_plan, 0.0 if bound is None else a - bound, 0.0)
        margins = [1.0 - top / p.vehicle.w_max] + ([] if limit is None else [1.0 - a / limit])
        return dict(headroom_pct=100.0 * p.headroom, plan_rotor_speed_bound_rad_s=p.w_max_plan,
                    plan_rotor_accel_bound_rad_s2=bound, rotor_headroom_violation=over,
                    least_rotor_margin_pct=100.0 * min(margins))


@dataclass(frozen=True)
class RotorBoundsBetweenKnots(Term):
    """Rotor-speed bounds that hold inside the intervals ``tr.between_knots`` (interval,
    rotor pairs chosen by the solve's passes), not only at their knots.

    With a first-order-hold input the rotor speed is exactly quadratic in an interval,
    w(c h) = w_k + h (a_k c + (a_k+1 - a_k) c^2 / 2), c in [0, 1].  Bounding only the
    knots lets the optimizer overshoot w_max between them.  Split at c = 1/2, each half is
    a quadratic whose Bernstein control points are w_k, w_k + h a_k / 4,
    w(1/2) = w_k + h (3 a_k + a_k+1) / 8 and w_k + h (2 a_k + a_k+1) / 4, w_k+1; a
    quadratic lies in the convex hull of its control points, so bounding the three inner
    ones (the knots already are) bounds the whole interval rigorously.  It is exact where
    the interval is straight or peaks at c = 1/2 and conservative by at most
    h |a_k+1 - a_k| / 32.

    The middle point is the mean of the other two (w(1/2) = (P1 + P3) / 2), so it adds no
    bound; where a rotor rides w_max all three rows and the knot bounds are active at once,
    linearly dependent.  A solve with its objective scaled (``SolveOptions.objective_scale``,
    which :mod:`~drake_energy.pipeline.rotor_bounds` sets for fixed-time flights at the rotor
    limit) leaves it out (:attr:`RIDING_POINTS`); the other solves keep all three rows
    (DESIGN.md, "Measurements behind the design", says why).
    """

    problem: object
    RIDING_POINTS = (INNER_CONTROL_POINTS[0], INNER_CONTROL_POINTS[2])  # P1, P3

    @classmethod
    def control_points(cls, options) -> tuple:
        """The (p0, p1) rows for a solve with ``options`` (see the class docstring)."""
        return (cls.RIDING_POINTS if options.objective_scale != 1.0
                else INNER_CONTROL_POINTS)

    def add_to(self, tr) -> None:
        """The inner control points' rows at each (interval, rotor) pair of
        ``tr.between_knots`` (first-order-hold inputs only): linear for fixed time steps,
        quadratic in (h, w, a) for free ones."""
        pairs = tr.between_knots
        if pairs == "all":
            pairs = [(k, j) for k in range(tr.options.knots - 1) for j in range(tr.model.n_u)]
        if not tr.interpolation.linear or not pairs:
            return
        lo, hi = self.problem.state_lower_upper()
        rotors = np.arange(len(lo))[tr.model.rotors]
        rows = [(k, int(rotors[j]), j) for k, j in pairs]
        tr.subject_to(rows, [lo[i] for _, i, _ in rows], [hi[i] for _, i, _ in rows],
                      grid="intervals", coefficients=self.control_points(tr.options))

    def check(self, flight, tol) -> tuple[dict, dict]:
        """The exact largest excursion of the rotor speeds beyond their bounds inside the
        intervals (the result's quadratic rotor speed)."""
        over = rotor_speed_overshoot(flight.result, self.problem)
        return (dict(max_rotor_speed_overshoot_between_knots_rad_s=over),
                dict(rotor_speed_between_knots=over <= tol.bound_violation))


@dataclass(frozen=True)
class DrawnEnergy(Term):
    """Drives that cannot regenerate: the battery pays each motor's e*i where positive,
    integrated exactly per interval (``Transcription.add_drawn_energy`` says how and why).
    The objective and the budget then see the total (``tr.energy_final``); the net
    energy state stays what regeneration would net.
    """

    problem: object

    def add_to(self, tr) -> None:
        tr.add_drawn_energy()

    def check(self, flight, tol) -> tuple[dict, dict]:
        """The net energy state against the replay's net e*i (the drawn energy is the
        verification's main energy check)."""
        net = flight.result.extra.get("energy_net_J")
        sim_net = float(flight.sim["energy_J"][-1])
        rel = float("inf") if net is None else abs(sim_net - net) / max(abs(sim_net), 1e-12)
        return dict(energy_net_rel_error=rel), dict(energy_net=rel <= tol.energy_rel)


@dataclass(frozen=True)
class Waypoints(Term):
    """The waypoints: their positions at the junction knots ``tr.junctions`` (and zero
    velocity there with ``stop``, the passing time where given)."""

    problem: object

    def add_to(self, tr) -> None:
        m = tr.model
        for w, j in zip(self.problem.via, tr.junctions):
            target = np.array(w.position, float)
            tr.subject_to(m.position, target, target, grid=j)
            if w.stop:
                tr.subject_to(m.velocity, 0.0, 0.0, grid=j)
            if w.time is not None:
                tr.subject_to("time", w.time, w.time, grid=j)

    def check(self, flight, tol) -> tuple[dict, dict]:
        """How close the flight passes each waypoint [m]: at its knot (the optimum) and, open
        loop, at its passing time (the replay)."""
        pos, sim = list(flight.model.position), flight.sim
        knot, open_loop = [], []
        for w in flight.result.extra.get("waypoints", []):
            target = np.asarray(w["position"], float)
            knot.append(float(np.linalg.norm(flight.result.x[w["knot"], pos] - target)))
            at = [np.interp(w["time_s"], sim["t"], sim["x"][:, i]) for i in pos]
            open_loop.append(float(np.linalg.norm(np.asarray(at) - target)))
        missing = len(self.problem.via) - len(knot)
        knot += [float("inf")] * missing
        return (dict(waypoint_knot_error_m=knot, waypoint_open_loop_error_m=open_loop),
                dict(waypoints=max(knot) <= tol.position_m))


def on_sphere(model, names, values) -> tuple:
    """Of the states ``names`` with ``values`` (same order) fixed together: (the names to
    fix as equalities, the names to keep by their sign only).  Where ``names`` hold all of
    the model's ``unit_sphere``, its component of largest magnitude is kept by its sign:
    the kinematics' sphere fixes its size (see ``Model.unit_sphere``)."""
    sphere = tuple(model.unit_sphere)
    names = tuple(names)
    if not sphere or not set(sphere) <= set(names):
        return names, ()
    biggest = max(sphere, key=lambda n: abs(float(values[names.index(n)])))
    return tuple(n for n in names if n != biggest), (biggest,)


def add_sign_bounds(tr, names, values, knots) -> None:
    """The states ``names`` on the side of zero their ``values`` (a full state vector, SI)
    are at ``knots``: x >= 0 or x <= 0."""
    for name in names:
        i = tr.model.state_names.index(name)
        v = float(values[i])
        tr.subject_to([i], 0.0 if v > 0 else -np.inf, np.inf if v > 0 else 0.0, grid=knots)


def term_to_dict(term) -> dict:
    """A problem's extra term as JSON data: its type key (import path) and its fields."""
    return to_data(term)


def term_from_dict(d: dict):
    """The term :func:`term_to_dict` wrote: its class found by its import path (its module
    imported if it is not yet), or by the class name under "term" that files written
    before hold."""
    name = d.get("type", d.get("term"))
    return build(find(name, Term, "problem term"), d, "problem term", skip=("type", "term"))


def interval_extrema(result, rotors):
    """Largest and smallest rotor speed [rad/s] inside each interval, (N-1, n_u) each
    (``rotors``: the rotor speeds' state indices, the model's ``rotors``).

    Exact for a first-order-hold input: in each interval w is a quadratic whose extremum is
    where the interpolated acceleration crosses zero.
    """
    r = rotors
    w, a, h = result.x[:-1, r], result.u, np.diff(result.t)[:, None]
    a0, a1 = a[:-1], a[1:]
    with np.errstate(divide="ignore", invalid="ignore"):
        c = np.where(a0 * a1 < 0, a0 / (a0 - a1), 0.0)
    peak = w + h * (a0 * c + (a1 - a0) * c * c / 2)
    ends = np.stack([w, result.x[1:, r]])
    return np.maximum(peak, ends.max(0)), np.minimum(peak, ends.min(0))


def rotor_speed_overshoot(result, problem) -> float:
    """Largest excursion [rad/s] of the rotor speeds beyond their bounds inside intervals."""
    if not result.input_interpolation.linear or not np.all(np.isfinite(result.u)):
        return 0.0
    lo, hi = problem.state_lower_upper()
    r = problem.model.rotors
    top, bottom = interval_extrema(result, r)
    return float(max(np.max(top - hi[r]), np.max(lo[r] - bottom), 0.0))
