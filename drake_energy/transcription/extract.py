"""A solved transcription's knots as a :class:`~drake_energy.Result` in SI units: states,
inputs, the knot slopes of the collocation's cubic Hermite, the collocation costates."""

from __future__ import annotations

import numpy as np
from pydrake.planning import DirectCollocation

from ..models import dynamics as dyn
from ..outputs.results import Result
from ..solvers import SOLVER_NAMES


def extract(tr, result, costates: bool = True) -> Result:
    """Knot values of transcription ``tr``'s solution in SI units, a (not yet verified)
    :class:`Result`."""
    mt = tr.mt
    N = tr.options.knots
    if isinstance(mt, DirectCollocation):
        t = mt.GetSampleTimes(result.drake)
    else:
        t = np.linspace(0.0, tr.problem.time.fixed_tf, N)
    Z = np.column_stack([result.GetSolution(tr.knot_state(k)) for k in range(N)]).T
    V = np.column_stack([result.GetSolution(tr.knot_input(k)) for k in range(N)]).T
    n = len(tr.state_names)
    x, u = tr.unscale(Z[:, :n], V)
    energy = Z[:, n] * tr.energy_unit
    net = {}
    if tr.drawn is not None:  # the energy the battery gives: drawn, per interval
        net = dict(energy_net_J=float(energy[-1]), drawn_power_eps_W=tr.drawn_eps)
        drawn = np.asarray(result.GetSolution(tr.drawn), float)
        energy = np.concatenate([[0.0], np.cumsum(drawn)]) * tr.objective_unit
    elif not getattr(tr.problem, "regeneration", True):
        # a forward-flight drive, which does not regenerate: its energy state is the drawn
        # energy and its net energy (costs.drawn_energy)
        net = dict(energy_net_J=float(energy[-1]))
    xdot = (knot_rates(tr, Z, V, x, u) if isinstance(mt, DirectCollocation)
            and np.all(np.isfinite(Z)) else None)
    cost = float(result.get_optimal_cost())
    # energy (+ penalty) [J]; a time objective (budget, minimum time) is in seconds
    energy_objective = tr.problem.time.energy_objective
    objective = cost * tr.objective_unit if energy_objective else None
    costate = (collocation_costate(tr, result, np.diff(t))
               if costates and result.is_success() else None)
    return Result.of_trajectory(
        t=t, state_names=tr.state_names, x=x, energy=energy, input_names=tr.input_names, u=u,
        interpolation=tr.interpolation, success=bool(result.is_success()), solver=result.solver,
        solver_status=result.status, iterations=result.iterations,
        solve_time_s=result.seconds, vehicle=tr.problem.vehicle.name, knots=N,
        method=tr.options.method, solver_name=SOLVER_NAMES[result.solver],
        solver_converged=bool(result.is_success()), objective_J=objective,
        problem=tr.problem.describe(), xdot=xdot,
        extra=dict(build_time_s=result.build_seconds, solver_cached=result.cached,
                   **waypoint_report(tr, t),
                   collocation_costate=costate, **net,
                   **({} if energy_objective else dict(objective_s=cost))))

def knot_rates(tr, Z, V, x, u) -> np.ndarray:
    """d/dt of the SI knot states, energy last [W]: the plant's derivatives at each knot
    (the slopes of DirectCollocation's cubic Hermite), unscaled (the scaling is linear).
    Without regeneration the energy column is the drawn energy, its rate the drawn
    power."""
    ctx = tr.plant.CreateDefaultContext()
    port = tr.plant.get_input_port(0)
    rates = []
    for z, v in zip(Z, V):
        ctx.SetContinuousState(z)
        port.FixValue(ctx, v)
        rates.append(tr.plant.EvalTimeDerivatives(ctx).CopyToVector())
    R = np.array(rates)
    n = len(tr.state_names)
    xd, _ = tr.unscale(R[:, :n], V)
    power = R[:, n] * tr.energy_unit
    if tr.drawn is not None:
        r = tr.model.rotors
        power = np.array(dyn.drawn_power(x[:, r].T, u.T, tr.problem.vehicle.energy,
                                         tr.drawn_eps), float)
    return np.column_stack([xd, power])

def waypoint_report(tr, t) -> dict:
    if not tr.problem.via:
        return {}
    return dict(waypoints=[dict(position=list(w.position), knot=int(j), time_s=float(t[j]),
                                stop=w.stop)
                           for w, j in zip(tr.problem.via, tr.junctions)])


def collocation_costate(tr, result, h) -> list | None:
    """dJ/dx [J per SI unit] at each interval's midpoint from the collocation multipliers.

    Drake's constraint is c_k = 3/(2h) (z_k+1 - z_k) - (f_k + f_k+1)/4 - f(x_c, u_c) = 0
    and its dual nu_k = d(optimal cost)/d(bound of c_k).  Shifting the bound by b moves
    z_k+1 by 2h b / 3, so dJ/dz(t_mid) = 3 nu_k / (2 h); then undo the energy's unit and the
    rotor-speed scaling.  The last entry (energy) should be 1.
    """
    if not isinstance(tr.mt, DirectCollocation):
        return None
    bindings = [b for b in tr.prog.GetAllConstraints()
                if type(b.evaluator()).__name__ == "DirectCollocationConstraint"]
    if len(bindings) != len(h):
        return None
    scale = np.append(tr.state_scale(), 1.0 / tr.energy_unit)
    rows = [1.5 / hk * np.asarray(result.GetDualSolution(b)) * tr.objective_unit * scale
            for b, hk in zip(bindings, h)]
    return np.array(rows).tolist()
