"""The methods a problem can be solved by, looked up by name: ``solve(problem,
method="indirect")`` works from a notebook as ``--method`` does from the command line."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..core.errors import InputError


@dataclass(frozen=True)
class Method:
    """A way to solve a problem: ``run(planner, problem, verify) -> Result`` (the planner's
    ``options``, every field passed on, ``options.method_options`` the method's own options
    if it has any; its ``tolerances``; its cancel ``token`` and ``progress``); None for a
    direct transcription, which the planner runs itself with ``options.method = name``
    (keeping every argument of the call).

    What the callers ask of it: ``transcription``, the ``SolveOptions.method`` (a
    ``transcription.DIRECT_METHODS`` name) its options carry (a direct method's own name);
    ``formulation``, the ``models.FORMULATIONS`` name a model must support to fly it (None:
    every model flies it) and ``option`` the command-line flag that chose it (for the
    refusal); ``rotor_states``, whether its flights hold the rotor speeds as states (the
    battery, --no-regen and the least knot count need them; without, the rotors are
    recovered after the solve); ``static_only``, why it cannot price a forward-flight
    vehicle's power (empty: it prices every vehicle's, through ``aero.vehicle_power``)."""

    name: str
    title: str
    run: Callable | None
    transcription: str = "collocation"
    formulation: str | None = None
    option: str = ""
    rotor_states: bool = True
    static_only: str = ""

    def __post_init__(self):
        if not self.option:
            object.__setattr__(self, "option", f"--method {self.name}")

    def check_power_model(self, vehicle) -> None:
        """Refuse (one line, why) a forward-flight vehicle if the method cannot price it."""
        if self.static_only and getattr(vehicle, "power_model", "static") != "static":
            raise InputError(f"{self.option} cannot fly vehicle '{vehicle.name}' with the "
                             f"forward-flight power model: {self.static_only}; fly it with "
                             "--method collocation, or its static model")

    @property
    def direct(self) -> bool:
        """Whether the planner transcribes it itself (mesh refinement, route candidates
        and mesh studies apply)."""
        return self.run is None


def _indirect(planner, problem, verify=True):
    """Algorithm 1 with ``options.method_options`` (an IndirectOptions, or its defaults),
    verified to the planner's tolerances, within the session's budget: its accepted
    iterations spend the planner's iterations (``--max-iter``) and its wall time is at most
    what is left of the planner's (``--time-limit``)."""
    from dataclasses import replace

    from ..methods.indirect import IndirectOptions, solve_indirect
    from ..verification.verify import verify_result
    METHODS["indirect"].check_power_model(problem.vehicle)
    o = planner.options.method_options or IndirectOptions()
    left, seconds = planner.budget.remaining_iterations(), planner.budget.remaining_s()
    if left is not None and (o.iteration_budget is None or left < o.iteration_budget):
        o = replace(o, iteration_budget=left)
    if seconds is not None and (o.max_seconds is None or seconds < o.max_seconds):
        o = replace(o, max_seconds=max(seconds, 1e-3))
    result = solve_indirect(problem, o, verify=False, cancel=planner.token)
    planner.budget.spend(result.extra.get("iterations_spent", result.iterations))
    if verify:
        report = verify_result(result, problem, planner.tolerances)
        report["optimality"] = dict(projected_gradient=result.extra.get("projected_gradient"))
    return result


def _thrust_torque(planner, problem, verify=True):
    from ..methods.thrust_torque import solve_thrust_torque
    return solve_thrust_torque(problem, planner.options, cancel=planner.token,
                               progress=planner.progress)


def _rk4(problem, options, tolerances, verify=True):
    """The benchmark's RK4 program (a BenchmarkProblem only; refused for the others)."""
    from .benchmark import solve_rk4
    return solve_rk4(problem)


METHODS = {m.name: m for m in (
    Method("collocation", "Hermite-Simpson collocation, first-order-hold input (Drake's "
           "DirectCollocation)", None),
    Method("transcription", "explicit Euler, zero-order-hold input (Drake's "
           "DirectTranscription; fixed time)", None, transcription="transcription"),
    Method("indirect", "morbidi2021's indirect projected gradient, Algorithm 1 (planar)",
           _indirect, formulation="indirect",
           static_only="its costates are closed forms of the static power polynomial "
                       "(morbidi2021 eqs. 8-18), which the airspeed-dependent power is not"),
    Method("thrust-torque", "ganchaudhuri OCP-II: thrust and torques as inputs (free time)",
           _thrust_torque, formulation="thrust-torque", option="--inputs thrust-torque",
           rotor_states=False),
    Method("rk4", "one RK4 step per held action, Rehberg et al. 2023's discrete problem "
           "(its benchmark problems only: drake-energy reproduce rehberg2023)", _rk4),
)}


def method(name: str) -> Method:
    """The method called ``name`` (InputError naming the known ones)."""
    if name not in METHODS:
        raise InputError(f"unknown method '{name}'; known: {', '.join(METHODS)}")
    return METHODS[name]
