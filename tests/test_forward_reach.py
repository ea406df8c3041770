"""The forward-flight power (models/aero.py) reaches every user of the power: the pack's
load in the plan (transcription/battery.py) and in the checks (problems/battery.py), the
drawn energy, the flight Diagram's KiBaM and equivalent circuit, the disturbed flight of
``track`` (the C++ plant and the LeafSystems), the thrust-torque method, a whole plan (the
inflow one opaque Drake node that the CasADi walk unrolls); the indirect method, which
cannot, refuses in one line.  Each is checked against aero's own power to
1e-9 on samples, and the static model's numbers stay what they were."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from drake_energy.core.errors import InputError
from drake_energy.models import aero, model_of
from drake_energy.models import dynamics as dyn
from drake_energy.vehicles.files import get_vehicle

REL = 1e-9


def _m100():
    return get_vehicle("m100")


def _samples(n: int = 5, seed: int = 3):
    """SI states of the 3D model at speed, tilted and yawed, and rotor accelerations."""
    rng = np.random.default_rng(seed)
    x = np.zeros((n, 16))
    x[:, [1, 3, 5]] = rng.uniform(-8.0, 8.0, (n, 3)) * [1.0, 1.0, 0.3]
    x[:, [6, 8, 10]] = rng.uniform(-0.3, 0.3, (n, 3))
    x[:, [7, 9, 11]] = rng.uniform(-0.5, 0.5, (n, 3))
    x[:, 12:] = rng.uniform(420.0, 560.0, (n, 4))
    u = rng.uniform(-200.0, 200.0, (n, 4))
    return x, u


def _aero(v, x, u):
    return np.array([float(aero.rotor_state_power(list(xi), list(ui), v))
                     for xi, ui in zip(x, u)])


@pytest.mark.fast
def test_the_checks_load_is_aeros_power():
    from drake_energy.problems.battery import electrical_power, electrical_power_hover
    v = _m100()
    x, u = _samples()
    for regen in (True, False):
        p = electrical_power(v, x, u, regeneration=regen, motor_model=False)
        assert p == pytest.approx(_aero(v, x, u), rel=REL)
    problem = dataclasses.make_dataclass("P", ["vehicle"])(v)
    assert electrical_power_hover(problem) == pytest.approx(aero.hover_power(v), rel=REL)


@pytest.mark.fast
@pytest.mark.parametrize("name", ["crazyflie21", "phantom2"])
def test_the_static_packs_load_counts_the_avionics_once(name):
    """The static model's load is eq. (7) + the avionics once (the transcription's rows and
    the hover load had added the avionics a second time: crazyflie21's 0.687 W)."""
    from drake_energy.problems.battery import electrical_power, electrical_power_hover
    v = get_vehicle(name)
    x, u = _samples()
    w = x[:, 12:]
    want = np.array(dyn.total_power(w.T, u.T, v.energy))
    assert electrical_power(v, x, u, motor_model=False) == pytest.approx(want, rel=1e-12)
    problem = dataclasses.make_dataclass("P", ["vehicle"])(v)
    assert electrical_power_hover(problem) == pytest.approx(dyn.hover_power(v), rel=1e-12)


@pytest.mark.fast
def test_the_plans_pack_is_loaded_by_the_plans_own_power():
    """The transcription's battery rows of a forward-flight vehicle: inside an interval and
    at its knot (the least voltage) the load is the interval's mean power from the energy
    state, (E_k+1 - E_k) / h (the energy the plan prices); the rows' load function ``_load``
    is aero's power."""
    from types import SimpleNamespace

    from drake_energy.transcription import battery as tb
    v = _m100()
    m = model_of(v)
    tr = SimpleNamespace(model=m, drawn_eps=0.5, energy_unit=471.0, w_ref=v.hover_speed)
    x, u = _samples(3)
    for regen in (True, False):
        for xi, ui in zip(x, u):
            load = float(tb._load(tr, list(xi), list(ui), v, regen))
            assert load == pytest.approx(float(aero.rotor_state_power(list(xi), list(ui), v)),
                                         rel=REL)
    layout = SimpleNamespace(forward=True, E0=3.0, E1=5.5, h=0.4, tr=tr, w0=[0.0] * 4)
    for c in (0.1, 0.5, 0.9):
        assert tb._Layout.load(layout, c) == pytest.approx((5.5 - 3.0) * 471.0 / 0.4,
                                                           rel=REL)
    # the static model: eq. (7) at the rotor speeds, the avionics once
    cf = get_vehicle("crazyflie21")
    w = x[0, 12:] * 0.05 + 2000.0
    static = float(tb._load(tr, tb._rotor_state(tr, list(w)), list(u[0]), cf, True))
    assert static == pytest.approx(float(dyn.total_power(w, u[0], cf.energy)), rel=1e-12)


def _template_with(tr, name):
    (t,) = [t for t in tr.templates if name in {v.get_name() for v in t.variables}]
    return t


def _evaluate(template, values: dict, row: int = 0) -> float:
    env = {v: values.get(v.get_name(), 0.0) for v in template.variables + template.parameters}
    return float(template.expressions[row].Evaluate(env))


class _Program:
    """The parts of a transcription the battery's rows use, on a real MathematicalProgram."""

    def __init__(self, problem, N=4):
        from types import SimpleNamespace

        from pydrake.solvers import MathematicalProgram
        self.problem, self.model = problem, model_of(problem.vehicle)
        self.prog, self.templates = MathematicalProgram(), []
        self.options = SimpleNamespace(knots=N)
        self.fixed_steps = None
        self.interpolation = SimpleNamespace(held=False)
        self.state_names = list(self.model.state_names)
        self.w_ref, self.energy_unit, self.drawn_eps = problem.vehicle.hover_speed, 471.0, 0.5
        n, m = self.model.n_x, self.model.n_u
        X = self.prog.NewContinuousVariables(n + 1, N, "x")
        U = self.prog.NewContinuousVariables(m, N, "u")
        H = self.prog.NewContinuousVariables(1, N - 1, "h")
        self.mt = SimpleNamespace(state=lambda k: X[:, k], input=lambda k: U[:, k],
                                  time_step=lambda k: H[:, k])
        self.X, self.H = X, H
        self.knot_state, self.knot_input = self.mt.state, self.mt.input

    def add_states(self, name, lb=-np.inf, ub=np.inf):
        return self.prog.NewContinuousVariables(self.options.knots, name)


@pytest.mark.fast
def test_the_least_voltage_rows_load_the_knots_interval_mean_power():
    from drake_energy import FixedTime, Problem
    from drake_energy.problems.battery import BatteryPlan, electrical_power_hover
    from drake_energy.transcription import battery as tb
    v = _m100()
    problem = Problem(v, (2.0, 0.0, 1.0), time=FixedTime(2.0),
                      battery=BatteryPlan(min_voltage_V=18.0))
    tr = _Program(problem)
    layout = tb._Layout(tr, v.battery, problem)
    tb.place_min_voltage(tr, layout, 18.0, problem)
    knot = _template_with(tr, "kI")
    p_ref = max(electrical_power_hover(problem), 1.0)
    row = _evaluate(knot, dict(E0=3.0, E1=5.5, h=0.4))
    assert -row * p_ref == pytest.approx((5.5 - 3.0) * 471.0 / 0.4, rel=REL)
    # each knot's binding holds its interval's step and energy states (the last: the one
    # before it)
    n = len(tr.state_names)
    bound = [{v.get_id() for v in b.variables()} for b in tr.prog.GetAllConstraints()
             if b.evaluator().num_constraints() == 2]
    assert len(bound) == 4
    for k, ids in enumerate(bound):
        j = min(k, 2)
        assert {tr.X[n, j].get_id(), tr.X[n, j + 1].get_id(), tr.H[0, j].get_id()} <= ids


@pytest.mark.fast
def test_the_drawn_energy_of_a_forward_flight_drive_is_its_energy_state():
    """Without regeneration the forward-flight plan's objective is its energy state (the
    softplus drive is already in aero's power), not the static quadrature of eq. (7)."""
    from types import SimpleNamespace

    from drake_energy.transcription import costs
    final = object()
    tr = SimpleNamespace(mt=None, prog=None, model=model_of(_m100()), drawn=None,
                         options=SimpleNamespace(knots=4), energy_final=final,
                         problem=SimpleNamespace(vehicle=_m100()))
    assert costs.drawn_energy(tr) is final and tr.drawn is None


def _battery_diagram_power(vehicle, x, a):
    from drake_energy.models.systems import build_flight_diagram
    from drake_energy.vehicles.params import Battery
    diagram, parts = build_flight_diagram(vehicle, battery=vehicle.battery or Battery())
    ctx = diagram.CreateDefaultContext()
    diagram.GetSubsystemContext(parts["quad"], ctx).SetContinuousState(x)
    diagram.get_input_port(0).FixValue(ctx, a)
    circuit = parts["circuit"]
    cctx = diagram.GetSubsystemContext(circuit, ctx)
    load = float(circuit.get_input_port(0).Eval(cctx)[0])
    current = float(circuit.GetOutputPort("current").Eval(cctx)[0])
    kibam = parts["battery"]
    drawn = float(kibam.get_input_port(0).Eval(diagram.GetSubsystemContext(kibam, ctx))[0])
    return load, current, drawn


@pytest.mark.fast
def test_the_kibam_diagram_flies_the_forward_flight_power():
    """The flight Diagram with a battery: the circuit's load is aero's power (avionics
    once), and the KiBaM is discharged by the pack current that delivers it."""
    v = _m100()
    x, u = _samples(2)
    for xi, ui in zip(x, u):
        load, current, drawn = _battery_diagram_power(v, xi, ui)
        p = float(aero.rotor_state_power(list(xi), list(ui), v))
        assert load == pytest.approx(p, rel=REL)
        b = v.battery
        assert current == pytest.approx(float(dyn.pack_current(b, b.soc0, p)), rel=REL)
        assert drawn == pytest.approx(current, rel=REL)


@pytest.mark.fast
def test_the_static_diagrams_circuit_counts_the_avionics_once():
    from drake_energy.models.systems import flight_power
    v = get_vehicle("phantom2")  # its motors' e*i (eqs. 1-3), and a 40 W draw beside them
    v = dataclasses.replace(v, energy=dataclasses.replace(v.energy, avionics_power=40.0))
    x, u = _samples(1)
    x[:, 12:] = v.hover_speed
    load, _, _ = _battery_diagram_power(v, x[0], u[0])
    assert load == pytest.approx(float(flight_power(x[0], u[0], v)), rel=1e-12)
    still = dataclasses.replace(v, energy=dataclasses.replace(v.energy, avionics_power=0.0))
    assert load - float(flight_power(x[0], u[0], still)) == pytest.approx(40.0, rel=1e-9)


@pytest.mark.fast
def test_the_disturbed_flight_prices_the_wind_in_aeros_power():
    """track's closed-loop plant of a forward-flight vehicle (the LeafSystems, which
    ``harness.fly`` chooses for it): the power is aero's at the airspeed v - wind, the
    velocity rates the drag of that airspeed (neither linear in the wind)."""
    from drake_energy.models.systems import build_disturbed_flight_diagram
    v = dataclasses.replace(_m100(), wind=(3.0, -1.5, 0.5))
    m = model_of(v)
    x, u = _samples(2)
    leaf, parts = build_disturbed_flight_diagram(v)
    for xi, ui in zip(x, u):
        p = float(aero.rotor_state_power(list(xi), list(ui), v))
        ctx = leaf.CreateDefaultContext()
        leaf.GetMutableSubsystemContext(parts["quad"], ctx).SetContinuousState(xi)
        leaf.GetInputPort("rotor_accel_command").FixValue(ctx, ui)
        assert float(leaf.GetOutputPort("power").Eval(ctx)[0]) == pytest.approx(p, rel=REL)
        d = leaf.EvalTimeDerivatives(ctx).CopyToVector()
        assert d[:16] == pytest.approx(np.asarray(m.rhs(xi, ui, v), float), rel=REL,
                                       abs=1e-12)
    still = dataclasses.replace(v, wind=(0.0, 0.0, 0.0))
    assert float(aero.rotor_state_power(list(x[0]), list(u[0]), still)) != pytest.approx(
        float(aero.rotor_state_power(list(x[0]), list(u[0]), v)), rel=1e-3)


@pytest.mark.fast
def test_the_thrust_torque_method_prices_aeros_power():
    from drake_energy.methods import thrust_torque as tt
    v = _m100()
    scales = tt.input_scales(v)
    x, _ = _samples(3)
    lam = dyn.allocation_inverse(v)
    for xi in x:
        V = np.array(dyn.thrust_torques(xi[12:] ** 2, v), float)
        z = np.concatenate([xi[:12], [0.0]])
        rate = tt.scaled_rhs(z, V / scales, v, scales, 1000.0)
        w = np.sqrt(lam @ V + tt._EPS)
        p = float(aero.rotor_state_power(list(xi[:12]) + list(w), [0.0] * 4, v))
        assert float(rate[-1]) * 1000.0 == pytest.approx(p, rel=REL)
        # the body feels the drag the power prices
        static = dataclasses.replace(v, power_model="static")
        rs = tt.scaled_rhs(z, V / scales, static, scales, 1000.0)
        assert float(rate[1] - rs[1]) == pytest.approx(
            float(aero.drag_acceleration(xi, v)[0]), rel=REL)
    t = np.array([0.0, 1.0, 2.0])
    X = np.repeat(x[:1, :12], 3, axis=0)
    V = np.repeat(np.array(dyn.thrust_torques(x[0, 12:] ** 2, v), float)[None, :], 3, axis=0)
    rec = tt.recover_rotors(t, V, v, samples=11, x=X)
    w = np.sqrt(np.clip(lam @ V[0], 0.0, None))
    p = float(aero.rotor_state_power(list(X[0]) + list(w), [0.0] * 4, v))
    assert rec["energy_full_model_J"] == pytest.approx(2.0 * p, rel=REL)
    with pytest.raises(InputError, match="needs the states"):
        tt.recover_rotors(t, V, v)


@pytest.mark.fast
def test_the_indirect_method_refuses_a_forward_flight_vehicle_in_one_line(capsys):
    from drake_energy.cli import main
    from drake_energy.pipeline.methods import METHODS
    with pytest.raises(InputError, match="costates"):
        METHODS["indirect"].check_power_model(_m100())
    METHODS["indirect"].check_power_model(get_vehicle("planar-morbidi2021"))  # static: flies
    assert main(["solve", "--vehicle", "m100", "--method", "indirect"]) == 2
    err = capsys.readouterr().err.strip()
    assert "costates" in err and "\n" not in err and "Traceback" not in err


@pytest.mark.fast
def test_the_inflow_is_one_opaque_drake_node_that_the_walker_unrolls_in_casadi():
    """Glauert's inflow of Drake Expressions is one uninterpreted node (its Newton steps as
    a Drake expression took seconds per knot to evaluate); the CasADi walk turns it back
    into aero's Newton steps: the same numbers and exact derivatives as the floats'."""
    import casadi as ca
    from pydrake.symbolic import Expression, ExpressionKind, Variable

    from drake_energy.models.symbolic import Walker
    Z, X = Variable("Z"), Variable("X")
    node = aero.glauert_inflow(Expression(Z) * 1.0, Expression(X) * Expression(X))
    assert node.get_kind() == ExpressionKind.UninterpretedFunction
    assert aero.has_inflow_node([node, 1.0]) and not aero.has_inflow_node([Expression(Z)])
    z, x = ca.SX.sym("z"), ca.SX.sym("x")
    w = Walker({Z.get_id(): z, X.get_id(): x})(node)
    f = ca.Function("w", [z, x], [w, ca.jacobian(w, ca.vertcat(z, x))])
    for Zv, Xv in [(0.0, 0.0), (0.8, 0.3), (-1.2, 0.1), (0.2, 2.5)]:
        value, jac = (np.asarray(o, float).ravel() for o in f(Zv, Xv))
        assert value[0] == pytest.approx(aero.glauert_inflow(Zv, Xv * Xv), rel=1e-14)
        assert aero.glauert_residual(value[0], Zv, Xv * Xv) == pytest.approx(0.0, abs=1e-8)
        d = 1e-6
        fd = [(aero.glauert_inflow(Zv + d, Xv * Xv) - aero.glauert_inflow(Zv - d, Xv * Xv)),
              (aero.glauert_inflow(Zv, (Xv + d) ** 2) - aero.glauert_inflow(Zv, (Xv - d) ** 2))]
        assert jac == pytest.approx(np.array(fd) / (2 * d), rel=1e-6, abs=1e-8)
    # Drake cannot differentiate it: an expression constraint holding it is refused in one
    # line (Drake's ExpressionConstraint differentiates when it is made)
    from pydrake.solvers import MathematicalProgram

    from drake_energy.solvers.expressions import Template
    prog = MathematicalProgram()
    with pytest.raises(InputError, match="inflow") as refused:
        Template((Z, X), (), (node,)).add(prog, list(prog.NewContinuousVariables(2)), [],
                                          [0.0], [1.0])
    assert "\n" not in str(refused.value)


@pytest.mark.fast
def test_the_plants_walked_dynamics_are_the_float_dynamics():
    """A forward-flight plan's plant (the LeafSystem: the node has no Drake derivative)
    traced by ToSymbolic() and walked into CasADi (what the exact-Hessian backend's
    defects integrate) gives the floats' right-hand side, energy rate included."""
    import casadi as ca

    from drake_energy.models.symbolic import walk_dynamics
    from drake_energy.problems import FixedTime, Problem
    from drake_energy.solvers.expressions import symbolic_dynamics
    from drake_energy.transcription import ScaledFlight, scaled_rhs, scaling_for
    v = _m100()
    scaling = scaling_for(Problem(vehicle=v, goal=(10.0, 0.0, 2.0), time=FixedTime(6.0)), 11)
    plant = ScaledFlight(v, scaling)
    xv, uv, xdot = symbolic_dynamics(plant, plant.CreateDefaultContext())
    assert aero.has_inflow_node(xdot)
    xs, us, f, walker = walk_dynamics(xv, uv, xdot)
    F = ca.Function("f", [xs, us, walker.constants], [f])
    x, u = _samples()
    w_ref = scaling.rotor_speed_rad_s
    for xi, ui in zip(x, u):
        z = np.append(xi, 0.0)
        z[12:16] /= w_ref
        want = scaled_rhs(z, ui / w_ref, v, scaling)
        got = np.asarray(F(z, ui / w_ref, walker.values), float).ravel()
        assert got == pytest.approx(np.asarray(want, float), rel=1e-12, abs=1e-12)


def test_a_forward_flight_hop_is_planned_and_its_energy_is_aeros_on_the_replay():
    """solve --vehicle m100 (10 m along, 2 m up in 6 s) builds at once (it built for 25 min
    and more with the inflow's Newton steps as Drake Expressions), converges and verifies;
    the plan's energy is aero's power integrated along the replayed flight."""
    from drake_energy.cli import main
    from drake_energy.pipeline.solve import solve
    from drake_energy.problems import FixedTime, Problem
    from drake_energy.transcription import SolveOptions
    from drake_energy.transcription.guesses import interpolate_result
    from drake_energy.verification.verify import simulate
    v = _m100()
    result = solve(Problem(vehicle=v, goal=(10.0, 0.0, 2.0), time=FixedTime(6.0)),
                   SolveOptions(knots=21))
    assert result.success and result.verification["passed"]
    assert result.verification["energy_model"].startswith("forward-flight")
    sim = simulate(result, v)
    p = aero.samples_power(v, sim["x"], sim["u"])
    dense = float(dyn.cumulative_trapezoid(p, sim["t"])[-1])
    assert result.energy_J == pytest.approx(dense, rel=2e-3)  # the replay drifts 0.3 m
    # on the plan's own path (its cubic states, its inputs) to the collocation's accuracy
    t, x, u = interpolate_result(result, 4001)
    own = float(dyn.cumulative_trapezoid(aero.samples_power(v, x, u), t)[-1])
    assert result.energy_J == pytest.approx(own, rel=3e-4)
    # at rest at both ends: no less than the least level-flight power for 6 s plus the
    # climb's potential energy through the drive (the model creates no energy), and less
    # than hovering 6 s and climbing at twice that price
    least = float(np.min(aero.level_power(v, np.linspace(0.0, 15.0, 151))))
    climb = v.m * v.g * 2.0 / v.forward_flight.eta
    assert least * 6.0 + climb < result.energy_J < aero.hover_power(v) * 6.0 + 2.0 * climb
    # the static model, still a flag away, plans another energy
    assert main(["solve", "--vehicle", "m100", "--power-model", "static", "--goal", "10",
                 "0", "2", "--tf", "6", "--knots", "11", "--max-knots", "11"]) in (0, 1)
    # a flight thrown out of any flyable state (a twentieth of the mass) is a failed flight
    # in one line, not the integrator's traceback
    from drake_energy.flight.tracking import track
    from drake_energy.vehicles.params import Disturbance
    flown = track(result, Disturbance(mass_factor=0.05))
    assert not flown.success and "could not be integrated" in flown.extra[
        "integration_stopped"]
    assert flown.t[-1] < 6.0 and "could not be integrated" in flown.solver_status
