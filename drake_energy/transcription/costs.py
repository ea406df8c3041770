"""The transcription's costs: the energy or a terminal penalty at the end, the end time,
a running cost, and the drawn energy's quadrature (behind the ``Transcription.add_*_cost``
verbs and ``add_drawn_energy``)."""

from __future__ import annotations

import numpy as np
from pydrake.planning import DirectCollocation
from pydrake.solvers import ExpressionCost
from pydrake.symbolic import Expression, Variable

from ..models import aero
from ..models import dynamics as dyn
from ..solvers import Template


def final_cost(tr, what="energy", target=None, weight=None, *, states=None) -> None:
    """"energy": the energy the objective sees (in ``objective_unit``, linear); state
    indices: the
    terminal penalty ``weight`` ||z(T) - z_T||^2 [J] on those states' scaled values
    (rotor speeds / w_ref), ``target`` their SI values; or a function ``g(x)`` of the
    final SI states ``states`` (default: all) returning the cost expression."""
    final = tr.mt.final_state()
    if callable(what):
        idx = list(range(len(tr.state_names)) if states is None else states)
        scale = tr.state_scale()
        tr.prog.AddCost(what([final[i] if scale[i] == 1.0 else final[i] / scale[i]
                              for i in idx]))
        return
    if isinstance(what, str) and what == "energy":
        tr.prog.AddLinearCost(tr.energy_final)
        return
    idx = list(what)
    tr.prog.AddQuadraticErrorCost(np.eye(len(idx)) * weight / tr.objective_unit,
                                  tr.scaled_values(idx, target), final[idx])


def time_cost(tr) -> None:
    """The end time [s] as the objective: the sum of the time steps."""
    N = tr.options.knots
    steps = np.array([tr.mt.time_step(k)[0] for k in range(N - 1)])
    tr.prog.AddLinearCost(np.ones(N - 1), 0.0, steps)


def running_cost(tr, g):
    """int g(v) dt as Drake's AddRunningCost writes it (trapezoid over the knots for
    collocation, g h per step for Euler), but as ExpressionCosts: Drake would parse a
    polynomial of degree > 2 into a PolynomialCost, which has no symbolic form for the
    exact-Hessian backend."""
    mt, prog, N = tr.mt, tr.prog, tr.options.knots
    gk = [g(tr.knot_input(k)) for k in range(N)]
    for i in range(N - 1):
        if isinstance(mt, DirectCollocation):
            term = mt.time_step(i)[0] / 2 * (gk[i] + gk[i + 1])
        else:
            term = gk[i] * mt.fixed_time_step()
        cost = ExpressionCost(term if isinstance(term, Expression) else Expression(term))
        prog.AddCost(cost, cost.vars())


def drawn_energy(tr):
    """Per-interval drawn energy D_k [objective_unit] = int sum_j max(0, e_j i_j) dt, one
    variable per interval: the rotor speed is exactly quadratic and the acceleration
    linear inside an interval (first-order hold), so each motor's power is a known
    polynomial there, integrated by 8-point Gauss-Legendre of its smoothed positive part
    (``dynamics.drawn_power``), not only at the collocation points, which bang-bang
    accelerations between knots exploit (DESIGN.md).  Sets and returns
    ``energy_final``, the expression of the total (in ``objective_unit``)."""
    mt, prog, m = tr.mt, tr.prog, tr.model
    N, energy = tr.options.knots, tr.problem.vehicle.energy
    if aero.flies_forward(tr.problem.vehicle):
        # The forward-flight drive does not regenerate (its softplus is in
        # aero.vehicle_power), so the energy state, the collocation's integral of that one
        # power, is already the drawn energy; the quadrature below prices the rotor speeds
        # alone, which the forward-flight power (airspeed, attitude) is not a function of.
        return tr.energy_final
    nodes, weights = np.polynomial.legendre.leggauss(8)
    nodes, weights = 0.5 * (nodes + 1.0), 0.5 * weights  # on [0, 1]
    fixed = tr.fixed_steps is not None
    # One template, D - h sum_q weight_q drawn(w(c_q), a(c_q)) [J], in scaled variables
    # (D [objective_unit], w0 / w_ref, a0 / w_ref, a1 / w_ref; h a variable or, fixed, a
    # parameter).
    D, h = Variable("D"), Variable("h")
    w0 = [Variable(f"w{j}") for j in range(m.n_u)]
    a0 = [Variable(f"a{j}") for j in range(m.n_u)]
    a1 = a0 if tr.interpolation.held else [
        Variable(f"b{j}") for j in range(m.n_u)]  # (ZOH: the input holds a_k)
    total = 0.0
    for c, weight in zip(nodes, weights):
        a = [(a0[j] + (a1[j] - a0[j]) * c) * tr.w_ref for j in range(m.n_u)]
        w = [(w0[j] + h * (a0[j] * c + (a1[j] - a0[j]) * c * c / 2)) * tr.w_ref
             for j in range(m.n_u)]
        total = total + weight * dyn.drawn_power(w, a, energy, tr.drawn_eps)
    slots = [D] + ([] if fixed else [h]) + w0 + a0 + (
        [] if a1 is a0 else a1)
    tr.templates = [Template(tuple(slots), (h,) if fixed else (),
                             (D * tr.objective_unit - h * total,))]
    tr.drawn = prog.NewContinuousVariables(N - 1, "drawn")
    prog.AddBoundingBoxConstraint(0.0, np.inf, tr.drawn)
    h_fixed = tr.fixed_steps
    for k in range(N - 1):
        inputs = list(tr.knot_input(k)) + ([] if a1 is a0 else list(tr.knot_input(k + 1)))
        variables = ([tr.drawn[k]] + ([] if fixed else [mt.time_step(k)[0]])
                     + list(tr.knot_state(k)[m.rotors]) + inputs)
        tr.templates[0].add(prog, variables, [h_fixed[k]] if fixed else [], 0.0, 0.0)
    tr.energy_final = sum(tr.drawn[k] for k in range(N - 1))
    return tr.energy_final
