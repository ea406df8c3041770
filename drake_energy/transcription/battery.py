"""The sagging battery's rows in the transcription: the extension "battery"
(:class:`Pack`, which the terms of :mod:`drake_energy.problems.battery` ask for with
``tr.extension``): the pack's state of charge and RC voltage as the program's states "soc"
and "v_rc" at every knot (``tr.add_states``), its current at the Gauss-Legendre nodes
inside every interval, and the rows that tie them (see :class:`_Layout`)."""

from __future__ import annotations

import numpy as np
from pydrake.symbolic import Expression, Variable

from ..models import aero
from ..models import dynamics as dyn
from ..vehicles.params import Battery
from ..problems.battery import GAUSS_NODES, electrical_power_hover
from ..solvers import Template


def _expressions(values) -> tuple:
    return tuple(e if isinstance(e, Expression) else Expression(e) for e in values)


def _load(tr, x, a, vehicle, regeneration: bool):
    """The pack's load [W] at the SI state ``x`` and rotor accelerations ``a`` (symbolic):
    the vehicle's power, avionics included once (``aero.vehicle_power``; the static model
    reads only the rotor speeds of ``x``)."""
    return aero.vehicle_power(x, a, vehicle, tr.model, drawn=not regeneration,
                              eps=tr.drawn_eps)


def _rotor_state(tr, w):
    """An SI state (symbolic) whose rotor speeds are ``w`` and whose rigid body is zero:
    all the static model's power reads."""
    x = [0.0] * tr.model.n_x
    for j, wj in enumerate(w):
        x[tr.model.rotors.start + j] = wj
    return x


class _Layout:
    """The battery's variables in a transcription: the state of charge ``soc`` (N), the RC
    voltage ``v_rc`` (N, or None without the pair), the pack current ``current`` (N-1,
    GAUSS_NODES) at the Gauss-Legendre nodes of each interval (at c_q in [0, 1]), and the
    rows that tie them: at each node the current is the load's (a forward-flight vehicle's
    load is the interval's mean power, (E_k+1 - E_k) / h of the plan's energy state: its
    power reads the airspeed and attitude, which the nodes do not hold, and so the pack
    pays exactly the energy the plan prices), implicitly,
    I (V_oc(s) - r - R I) = P (no square root: the solver sees a polynomial), with
    V_oc(s) - r - 2 R I >= 0 choosing the low root (the pack's most power); per interval
    s_k+1 = s_k - h/C sum w_q I_q and r_k+1 = r_k + h sum w_q (I_q / C1 - r_q / (R1 C1)).

    One interval's nodes are one template instance (its rows at the GAUSS_NODES nodes, c_q
    constants): one binding per interval, and with an even mesh's fixed step one Drake
    evaluator for all of them (``solvers.Template``)."""

    def __init__(self, tr, battery: Battery, problem):
        m, prog, N = tr.model, tr.prog, tr.options.knots
        self.pack, self.rc, self.fixed = battery, battery.has_rc, tr.fixed_steps is not None
        self.zoh = tr.interpolation.held
        nodes, weights = np.polynomial.legendre.leggauss(GAUSS_NODES)
        self.nodes, self.weights = 0.5 * (nodes + 1.0), 0.5 * weights
        self.soc = tr.add_states("soc", 0.0, 1.0)
        self.v_rc = tr.add_states("v_rc") if self.rc else None
        # the currents in units of the hover current (the solver's variables near 1)
        self.i_ref = max(float(dyn.pack_current(battery, battery.soc0,
                                                electrical_power_hover(problem))), 1e-3)
        self.current = prog.NewContinuousVariables(N - 1, GAUSS_NODES, "pack_current")
        V = Variable
        # The interval template's symbols: I_q, s0, s1, (r0, r1), (h), w0, a0, (a1).
        self.I = [V(f"I{q}") for q in range(GAUSS_NODES)]
        self.s0, self.s1, self.r0, self.r1, self.h = V("s0"), V("s1"), V("r0"), V("r1"), V("h")
        self.w0 = [V(f"w{j}") for j in range(m.n_u)]
        self.a0 = [V(f"a{j}") for j in range(m.n_u)]
        self.a1 = self.a0 if self.zoh else [V(f"b{j}") for j in range(m.n_u)]
        self.forward = aero.flies_forward(problem.vehicle)
        self.E0, self.E1 = V("E0"), V("E1")  # forward flight: the energy state at the knots
        self.tr, self.problem = tr, problem
        self.knot_current = None  # the knots' currents, with a least voltage

    def load(self, c: float):
        """The pack's load [W] at node c of the interval (symbolic)."""
        h, w_ref, n_u = self.h, self.tr.w_ref, len(self.w0)
        if self.forward:
            return (self.E1 - self.E0) * self.tr.energy_unit / h
        a = [(self.a0[j] + (self.a1[j] - self.a0[j]) * c) * w_ref for j in range(n_u)]
        w = [(self.w0[j] + h * (self.a0[j] * c + (self.a1[j] - self.a0[j]) * c * c / 2))
             * w_ref for j in range(n_u)]
        return _load(self.tr, _rotor_state(self.tr, w), a, self.problem.vehicle,
                     self.problem.regeneration)

    def open(self, c: float):
        """V_oc(s) - v_rc [V] at node c of the interval."""
        s = self.s0 + (self.s1 - self.s0) * c
        r = self.r0 + (self.r1 - self.r0) * c if self.rc else 0.0
        return dyn.battery_ocv(self.pack, s) - r

    def amps(self, q: int):
        """Node q's current [A]."""
        return self.i_ref * self.I[q]

    def power_slots(self) -> list:
        """The symbols of the interval's load: its step (a variable unless fixed) and the
        rotor speed and accelerations or, forward flight, the energy state at its knots."""
        h = [] if self.fixed else [self.h]
        if self.forward:
            return h + [self.E0, self.E1]
        return h + self.w0 + self.a0 + ([] if self.zoh else self.a1)

    def slots(self, with_power: bool = True) -> list:
        return (self.I + [self.s0, self.s1] + ([self.r0, self.r1] if self.rc else [])
                + (self.power_slots() if with_power else []))

    def parameters(self, with_power: bool = True) -> tuple:
        return (self.h,) if self.fixed and with_power else ()

    def add(self, tr, template, k: int, lb, ub, with_power: bool = True) -> None:
        """``template`` at the nodes of interval k."""
        mt, m = tr.mt, tr.model
        variables = (list(self.current[k]) + [self.soc[k], self.soc[k + 1]]
                     + ([self.v_rc[k], self.v_rc[k + 1]] if self.rc else []))
        values = []
        if with_power:
            variables += [] if self.fixed else [mt.time_step(k)[0]]
            if self.forward:
                n = len(tr.state_names)  # the energy state, last in the plant's
                variables += [tr.knot_state(k)[n], tr.knot_state(k + 1)[n]]
            else:
                variables += (list(tr.knot_state(k)[m.rotors]) + list(tr.knot_input(k))
                              + ([] if self.zoh else list(tr.knot_input(k + 1))))
            values = [tr.fixed_steps[k]] if self.fixed else []
        template.add(tr.prog, variables, values, lb, ub)


class Pack:
    """The extension "battery": the pack's states and rows in ``tr`` (:func:`place_states`),
    the verbs of the other battery terms, and its guess along the flight's."""

    def __init__(self, tr, battery: Battery, problem):
        self.tr, self.problem = tr, problem
        self.layout = place_states(tr, battery, problem)

    def min_voltage(self, vmin: float) -> None:
        """The terminal voltage under load >= ``vmin`` [V] at the knots and the nodes."""
        place_min_voltage(self.tr, self.layout, vmin, self.problem)

    def charge_objective(self) -> None:
        """The charge drawn from the pack replaces the motors' energy as what the time
        mode minimizes."""
        place_charge_objective(self.tr, self.layout)

    def guess(self, t, x, u) -> None:
        guess_states(self.tr, self.layout, t, x, u)


def place_states(tr, b: Battery, problem) -> _Layout:
    prog, N = tr.prog, tr.options.knots
    L = _Layout(tr, b, problem)
    prog.AddBoundingBoxConstraint(b.soc0, b.soc0, L.soc[0])
    if L.rc:
        prog.AddBoundingBoxConstraint(0.0, 0.0, L.v_rc[0])  # a rested pack
    p_ref = max(electrical_power_hover(problem), 1.0)
    rows, lb, ub = [], [], []
    for q, c in enumerate(L.nodes):
        amps, v_open = L.amps(q), L.open(c)
        rows.append((amps * (v_open - b.R_internal * amps) - L.load(c)) / p_ref)
        lb.append(0.0)
        ub.append(0.0)
        if b.R_internal > 0:  # the low root: V_oc - r - 2 R I >= 0 (the pack's most power)
            rows.append((v_open - 2.0 * b.R_internal * amps) / b.voltage)
            lb.append(0.0)
            ub.append(np.inf)
    # the charge rows: s1 - s0 + h/C sum w_q I_q = 0 and, with the RC pair, (the
    # trapezoid of r(c) = r0 + (r1 - r0) c being exact) r1 - r0 - h (sum w_q I_q / C1 -
    # (r0 + r1) / (2 R1 C1)) = 0; linear at a fixed step
    drawn = sum(float(wq * L.i_ref) * Iq for wq, Iq in zip(L.weights, L.I))  # [A]
    rows.append(L.s1 - L.s0 + L.h / b.C * drawn)
    if L.rc:
        rows.append(L.r1 - L.r0 - L.h * (drawn / b.C1 - (L.r0 + L.r1) / (2 * b.R1 * b.C1)))
    lb += [0.0] * (1 + L.rc)
    ub += [0.0] * (1 + L.rc)
    node = Template(tuple(L.slots()), L.parameters(), _expressions(rows))
    tr.templates.append(node)
    for k in range(N - 1):
        L.add(tr, node, k, lb, ub)
    # A guess: the hover load all the way, the charge falling linearly in time.
    i = float(dyn.pack_current(b, b.soc0, electrical_power_hover(problem)))
    tf = problem.tf_guess()
    frac = np.concatenate([[0.0], np.cumsum(tr.fractions)])
    prog.SetInitialGuess(L.soc, np.clip(b.soc0 - frac * i * tf / b.C, 0.0, 1.0))
    prog.SetInitialGuess(L.current, np.full((N - 1, GAUSS_NODES), i / L.i_ref))
    if L.rc:
        prog.SetInitialGuess(L.v_rc, i * b.R1 * (1 - np.exp(-frac * tf / (b.R1 * b.C1))))
    return L


def guess_states(tr, L: _Layout, t, x, u) -> None:
    """The battery's guess from the flight's (SI samples ``t``, ``x``, ``u``): the circuit
    driven along the guess's load (``problems.battery.pack_flight``) at the knots and the
    nodes, so that its rows start nearly satisfied where the flight's guess is good."""
    from ..problems.battery import electrical_power, pack_flight
    problem = tr.problem
    t = np.asarray(t, float)
    knots = t[0] + np.concatenate([[0.0], np.cumsum((t[-1] - t[0]) * tr.fractions)])
    nodes = knots[:-1, None] + np.diff(knots)[:, None] * L.nodes[None, :]
    when = np.concatenate([knots[:-1, None], nodes], axis=1).ravel()
    when = np.append(when, knots[-1])  # knot, its nodes, the next knot, ...
    xs = np.column_stack([np.interp(when, t, c) for c in np.asarray(x, float).T])
    us = np.column_stack([np.interp(when, t, c) for c in np.asarray(u, float).T])
    load = electrical_power(problem.vehicle, xs, us, regeneration=problem.regeneration,
                            motor_model=False)
    flight = pack_flight(L.pack, when, load)
    if not np.all(np.isfinite(flight["current"])):
        return  # a load the pack cannot give: keep the hover guess
    at_knots = np.arange(0, len(when), GAUSS_NODES + 1)
    inside = np.setdiff1d(np.arange(len(when)), at_knots)
    tr.prog.SetInitialGuess(L.soc, np.clip(flight["soc"][at_knots], 0.0, 1.0))
    tr.prog.SetInitialGuess(L.current, flight["current"][inside].reshape(-1, GAUSS_NODES)
                            / L.i_ref)
    if L.rc:
        tr.prog.SetInitialGuess(L.v_rc, flight["v_rc"][at_knots])
    if L.knot_current is not None:
        tr.prog.SetInitialGuess(L.knot_current, flight["current"][at_knots] / L.i_ref)


def place_min_voltage(tr, L: _Layout, vmin: float, problem) -> None:
    b, m, prog, N = L.pack, tr.model, tr.prog, tr.options.knots
    inside = Template(tuple(L.slots(False)), L.parameters(False), _expressions(
        [(L.open(c) - b.R_internal * L.amps(q) - vmin) / b.voltage
         for q, c in enumerate(L.nodes)]))
    tr.templates.append(inside)
    for k in range(N - 1):
        L.add(tr, inside, k, [0.0] * GAUSS_NODES, [np.inf] * GAUSS_NODES, with_power=False)
    # At the knots: a current of the load of w_k, a_k (forward flight: the mean power of the
    # knot's interval, the last knot's the one before it, as inside the intervals: aero's
    # power holds the inflow's opaque node, which Drake's ExpressionConstraint cannot
    # differentiate, models/inflow.py), and its voltage.
    I, s, r = Variable("kI"), Variable("ks"), Variable("kr")
    if L.forward:
        power = L.power_slots()
        load = (L.E1 - L.E0) * tr.energy_unit / L.h
    else:
        w = [Variable(f"kw{j}") for j in range(m.n_u)]
        a = [Variable(f"ka{j}") for j in range(m.n_u)]
        power = w + a
        load = _load(tr, _rotor_state(tr, [x * tr.w_ref for x in w]),
                     [x * tr.w_ref for x in a], problem.vehicle, problem.regeneration)
    amps = L.i_ref * I
    v = dyn.battery_ocv(b, s) - (r if b.has_rc else 0.0) - b.R_internal * amps
    p_ref = max(electrical_power_hover(problem), 1.0)
    knot = Template(tuple([I, s] + ([r] if b.has_rc else []) + power),
                    L.parameters() if L.forward else (), _expressions(
                        [(amps * v - load) / p_ref, (v - vmin) / b.voltage]))
    tr.templates.append(knot)
    currents = L.knot_current = prog.NewContinuousVariables(N, "pack_current_knot")
    i0 = float(dyn.pack_current(b, b.soc0, electrical_power_hover(problem)))
    prog.SetInitialGuess(currents, np.full(N, i0 / L.i_ref))
    mt, n = tr.mt, len(tr.state_names)
    for k in range(N):
        variables = [currents[k], L.soc[k]] + ([L.v_rc[k]] if b.has_rc else [])
        values = []
        if L.forward:
            j = min(k, N - 2)  # the knot's interval
            variables += (([] if L.fixed else [mt.time_step(j)[0]])
                          + [tr.knot_state(j)[n], tr.knot_state(j + 1)[n]])
            values = [tr.fixed_steps[j]] if L.fixed else []
        else:
            variables += list(tr.knot_state(k)[m.rotors]) + list(tr.knot_input(k))
        knot.add(prog, variables, values, [0.0, 0.0], [0.0, np.inf])


def place_charge_objective(tr, L: _Layout) -> None:
    """The objective the time mode minimizes becomes the charge drawn, C (soc0 - s_N) [A s],
    times the nominal voltage (in the objective's unit, ``tr.objective_unit``)."""
    b = L.pack
    tr.energy_final = (b.soc0 - L.soc[-1]) * b.C * b.voltage / tr.objective_unit
