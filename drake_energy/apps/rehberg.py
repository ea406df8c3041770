"""``drake-energy reproduce rehberg2023``: the Rehberg et al. 2023 benchmark's problems
(arXiv 2304.14062) solved by the package (method ``rk4``), each written as
``<problem>.json``, and the table beside the published costs (report.md)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ..core.errors import InputError
from ..core.progress import checkpoint, stage
from ..pipeline.benchmark import solve_rk4
from ..problems.benchmark import INPUT_NAMES, PROBLEMS, REFERENCE_COSTS, STATE_NAMES

STATE_INDEX = {n: i for i, n in enumerate(STATE_NAMES)}


def solve_all(only=None, progress: bool = True) -> list:
    """The solutions of ``only`` (problem names; default all five), in the benchmark's
    order."""
    names = list(PROBLEMS) if not only else list(only)
    unknown = [n for n in names if n not in PROBLEMS]
    if unknown:
        raise InputError(f"unknown benchmark problem(s) {', '.join(unknown)}; known: "
                         f"{', '.join(PROBLEMS)}")
    out = []
    for name in names:
        with stage(f"{name}") if progress else _nothing():
            out.append(solve_rk4(PROBLEMS[name]))
    return out


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def table(solutions) -> list[str]:
    """The report's table: success by the benchmark's test, cost [N^2], the published
    CASADI and KOMO costs and where the package is below them, iterations, wall time."""
    lines = ["| problem | success | cost [N^2] | CASADI | vs CASADI | KOMO | vs KOMO | "
             "iterations | wall [s] |", "|---|---|---|---|---|---|---|---|---|"]
    for s in solutions:
        ref = REFERENCE_COSTS.get(s.problem.name, {})
        cells = []
        for solver in ("CASADI", "KOMO"):
            r = ref.get(solver)
            if r is None:
                cells += ["-", "-"]
            else:
                d = s.cost - r
                cells += [f"{r:.6f}", f"{d:+.2e}" + (" (below)" if d <= 0 else "")]
        ok = "yes" if s.checks.get("success") else "NO: " + "; ".join(s.checks["failed"])
        its = str(s.iterations)
        if s.starts:  # several starts: the chosen one's iterations and all of them
            its += (f" (best of {len(s.starts)} starts; "
                    f"{sum(st['iterations'] for st in s.starts)} in all)")
        lines.append(f"| {s.problem.name} | {ok} | {s.cost:.9f} | {' | '.join(cells)} | "
                     f"{its} | {s.wall_seconds:.2f} |")
    return lines


NOTES = [
    "",
    "Cost: the sum of the squared rotor forces over the 99 actions (no dt), as the benchmark's "
    "result files state it.  Success: the benchmark's own test (check_solution.py), "
    "re-implemented in `drake_energy/verification/rehberg.py` (ends and vias to rtol 0.01 / "
    "atol 1e-3, every step re-integrated by RK4, state and action boxes, 3 cm into an "
    "obstacle at most).",
    "Only the CASADI column solved this discretisation (100 states, one RK4 step per "
    "action): the KOMO and SCVX solutions integrate their own steps and fail an RK4 "
    "re-integration, so a cost below KOMO's is of a different discrete problem.  "
    "simple_flight's published solutions are of an older 30-step setup: no reference.",
    "Wall time: this machine, one solve after the other, from the package's default guess "
    "(the flip: its structured start; measured, not a result).",
]


def blocks_notes(solutions) -> list[str]:
    """A note where the RK4 steps' blocks were not compiled (solvers.compiled: no working C
    compiler, or a cache it cannot write): the solutions are the same, each iteration
    1.5 to 2 times as slow as the timings the docs give."""
    slow = sorted({s.blocks for s in solutions if s.blocks != "compiled"})
    return [f"Note: the RK4 steps' blocks were evaluated in CasADi's virtual machine "
            f"({'; '.join(b.removeprefix('virtual machine: ') for b in slow)}): the same "
            "solutions, each iteration 1.5 to 2 times as slow as compiled."] if slow else []


def as_result(solution):
    """A benchmark solution as a package Result (``drake-energy plot``, ``replay`` and
    ``export`` read it): the 13 states at the step times, the forces f1..f4 [N] held over
    each step (the last repeated at the last state), the problem's description with the
    quaternion model named (the replay draws its attitude; no rotor speeds, so no spin).
    The benchmark's vehicle has no motor model, so no energy: the column energy_J is
    zero and ``cost_N2`` holds the benchmark's cost; ``success`` is its test's verdict."""
    from ..core.interpolation import ZERO_ORDER_HOLD
    from ..outputs.results import Result
    s = solution
    u = np.vstack([s.u, s.u[-1]])
    return Result.of_trajectory(
        t=s.t, state_names=STATE_NAMES, x=s.x, energy=np.zeros(len(s.t)),
        input_names=INPUT_NAMES, u=u, interpolation=ZERO_ORDER_HOLD,
        success=bool(s.checks.get("success")), solver="ipopt", solver_status=s.status,
        iterations=s.iterations, solve_time_s=s.solve_seconds,
        vehicle=s.problem.vehicle.name, knots=s.problem.steps, method="rk4",
        solver_name="IPOPT (CasADi, exact Hessian)", solver_converged=s.converged,
        problem=dict(s.problem.describe(), model="quaternion", vehicle=s.problem.vehicle.name),
        verification=dict(s.checks, passed=bool(s.checks.get("success"))),
        extra=dict(cost_N2=s.cost, guess=s.guess, starts=s.starts, blocks=s.blocks,
                   energy_note="the benchmark's vehicle has no motor model: no energy; "
                               "cost_N2 is its cost, the sum of the squared rotor forces"))


def reproduce_rehberg2023(out, only=None, progress: bool = True, writing=None) -> Path:
    """Solve, write ``out/<problem>.json`` (the benchmark's form), ``out/<problem>.result.json``
    (a package Result: :func:`as_result`) and ``out/report.md``; return the report.
    Every problem is solved before any file is written (``writing`` is called then)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    solutions = solve_all(only, progress)
    checkpoint()  # a press that C code swallowed: nothing written after it
    if writing:
        writing()
    for s in solutions:
        (out / f"{s.problem.name}.json").write_text(json.dumps(s.to_dict(), indent=1) + "\n")
        as_result(s).save(out / f"{s.problem.name}.result.json")
    figures = _figures(solutions, out)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    lines = ["# Rehberg et al. 2023 (arXiv 2304.14062): the field's benchmark", "",
             *table(solutions), *NOTES, f"Load average during the run: {load:.1f}.",
             *blocks_notes(solutions)]
    if figures:
        lines += ["", "Figures: " + ", ".join(f"`{f}`" for f in figures)]
    report = out / "report.md"
    checkpoint()
    report.write_text("\n".join(lines) + "\n")
    return report


def _figures(solutions, out: Path) -> list[str]:
    """The flip and the recovery in 3D (their thrust axes: upright and upside down)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..outputs.attitude_plots import plot_attitude_path
    names = []
    for s in solutions:
        if s.problem.name not in ("flip", "recovery_flight"):
            continue
        fig = plot_attitude_path(s.x[:, :3], s.x[:, 6:10], every=3, length=0.15,
                                 title=f"{s.problem.name}: cost {s.cost:.6f} N^2")
        name = f"{s.problem.name}.png"
        fig.savefig(out / name, dpi=110, bbox_inches="tight")
        plt.close(fig)
        names.append(name)
    return names


# -- beyond the benchmark: the maneuvers with the package's BLDC motor ----------------------

BLDC_MANEUVERS = ("obstacle_flight", "flip", "loop")  # recovery starts upside down: a
# Problem's start is a hover (level, at rest), so it is not posed here


def bldc_problem(bench, vehicle, knots: int | None = None):
    """The benchmark problem ``bench`` for a 3D ``vehicle`` flying the quaternion body with
    its BLDC motor model: the same start, goal, vias (at the same times: ``steps`` knots
    over 0.99 tf, so knot k is at step k's time) and spheres (the vehicle's own radius
    keeps it clear), fixed time, the electrical energy as the objective, no floor."""
    from ..models.quaternion import with_quaternion
    from ..problems import FixedTime, Problem
    from ..problems.world import Sphere, World
    n = bench.steps if knots is None else knots
    if (bench.steps - 1) % (n - 1):
        raise InputError(f"{n} knots do not fall on the benchmark's steps")
    stride = (bench.steps - 1) // (n - 1)
    if any(v.knot % stride for v in bench.vias):
        raise InputError(f"{n} knots do not fall on {bench.name}'s via steps")
    vias = tuple(type(v)(v.knot // stride, v.states, v.values) for v in bench.vias)
    world = World(floor=None, obstacles=tuple(
        Sphere(centre=(cx, cy, cz), radius=r) for cx, cy, cz, r in bench.obstacles))
    return Problem(vehicle=with_quaternion(vehicle), start=tuple(bench.x0[:3]),
                   goal=tuple(bench.xf[:3]), time=FixedTime((bench.steps - 1) * bench.dt),
                   name=f"rehberg2023 {bench.name} (BLDC)", world=world, extra_terms=vias)


def guess_from_forces(solution, vehicle):
    """A guess for :func:`bldc_problem` from a benchmark solution: its rigid body as it is,
    the rotor speeds that give its thrust (scaled by the masses) and torques (scaled by the
    inertias) through the vehicle's allocation (eq. 2), clipped to [0, w_max], their
    accelerations by differentiation; a Result of the quaternion model."""
    from ..models import dynamics as dyn
    from ..models.base import derivative
    from ..models.quaternion import INPUT_NAMES, STATE_NAMES
    from ..outputs.results import Result
    bench = solution.problem
    cf = bench.vehicle
    af = vehicle.airframe
    wrench = solution.u @ cf.allocation.T  # (steps-1, 4): T, tau
    wrench = np.vstack([wrench, wrench[-1]])
    scale = np.array([af.m / cf.m, af.I_x / cf.inertia[0], af.I_y / cf.inertia[1],
                      af.I_z / cf.inertia[2]])
    squares = (wrench * scale) @ dyn.allocation_inverse(vehicle).T
    w = np.sqrt(np.clip(squares, 0.0, vehicle.w_max**2))
    t = solution.t
    return Result.of_trajectory(t=t, state_names=STATE_NAMES,
                                x=np.column_stack([solution.x, w]), energy=np.zeros(len(t)),
                                input_names=INPUT_NAMES, u=derivative(w, t),
                                interpolation="first_order_hold", success=False,
                                solver="guess", solver_status="", iterations=0,
                                solve_time_s=0.0)


def sum_of_squares(result, vehicle) -> float:
    """The benchmark's cost of a BLDC flight: sum of the squared rotor forces kb w^2 [N^2]
    at its knots but the last (the actions of the steps)."""
    w = result.x[:-1, 13:17]
    return float(np.sum((vehicle.kappa_b * w**2) ** 2))


def electrical_energy_of_forces(solution, vehicle) -> float:
    """The electrical energy [J] (morbidi2016 eq. 7, the vehicle's coefficients) the rotors
    of ``vehicle`` spend flying a benchmark solution's forces scaled by the masses: rotor
    speeds sqrt(f m / (m_cf kb)) at the steps, their accelerations by differentiation, the
    power integrated by the trapezoid rule."""
    from ..models import dynamics as dyn
    from ..models.base import derivative
    cf = solution.problem.vehicle
    f = np.vstack([solution.u, solution.u[-1]]) * vehicle.m / cf.m
    w = np.sqrt(np.clip(f / vehicle.kappa_b, 0.0, None))
    a = derivative(w, solution.t)
    p = np.array([float(dyn.total_power(wk, ak, vehicle.energy)) for wk, ak in zip(w, a)])
    return float(np.trapezoid(p, solution.t))


def scaled(solution, length: float):
    """A benchmark solution and its problem Froude-scaled by ``length`` (positions x L,
    times x sqrt(L), so accelerations keep their ratio to g; spheres too): a larger,
    slower vehicle's version of the maneuver (the Phantom 2 turns 45 times slower than the
    Crazyflie: its flip needs room).  The forces are left as they are (a guess only)."""
    import dataclasses
    p = solution.problem
    r = np.sqrt(length)
    sx = np.array([length] * 3 + [r] * 3 + [1.0] * 4 + [1 / r] * 3)
    bench = dataclasses.replace(
        p, name=f"{p.name} x{length:g}", tf=p.tf * r,
        x0=tuple(np.asarray(p.x0) * sx), xf=tuple(np.asarray(p.xf) * sx),
        vias=tuple(type(v)(v.knot, v.states, tuple(
            val * sx[STATE_INDEX[n]] for n, val in zip(v.states, v.values)))
            for v in p.vias),
        obstacles=tuple((cx * length, cy * length, cz * length, rad * length)
                        for cx, cy, cz, rad in p.obstacles))
    return dataclasses.replace(solution, problem=bench, t=solution.t * r, x=solution.x * sx)


def bldc_maneuver(name: str, vehicle, *, benchmark_solution=None, knots: int | None = None,
                  length: float = 1.0):
    """One maneuver on ``vehicle`` with the BLDC motor (Froude-scaled by ``length``, see
    :func:`scaled`), warm from the benchmark's RK4 solution (solved here if not given);
    returns (the package's verified Result, the benchmark solution)."""
    from ..pipeline import SolveOptions, solve
    from ..problems.benchmark import PROBLEMS as BENCH
    s = benchmark_solution or solve_rk4(BENCH[name])
    if length != 1.0:
        s = scaled(s, length)
    bench = s.problem
    problem = bldc_problem(bench, vehicle, knots)
    n = bench.steps if knots is None else knots
    r = solve(problem, SolveOptions(knots=n, max_knots=n), guess=guess_from_forces(s, vehicle))
    return r, s
