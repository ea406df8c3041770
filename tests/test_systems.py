import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, InitializeAutoDiff
from pydrake.systems.analysis import Simulator

from drake_energy import Battery, phantom2
from drake_energy.apps import scenarios
from drake_energy.models import dynamics as dyn
from drake_energy.models import model_of
from drake_energy.vehicles.files import get_vehicle
from drake_energy.models.systems import (BldcMotors, KiBaMBattery, QuadState, Quadrotor3D,
                                  build_flight_diagram)
from drake_energy.transcription import ScaledFlight, scaled_rhs, scaling_for, symbolic_plant

pytestmark = pytest.mark.fast  # the fast tier: python3 -m pytest -m fast


def _derivatives(system, x, u):
    context = system.CreateDefaultContext()
    context.SetContinuousState(x)
    system.get_input_port(0).FixValue(context, u)
    return system.EvalTimeDerivatives(context).CopyToVector()


def test_exact_hover_is_an_equilibrium():
    v = phantom2()
    x = np.zeros(16)
    x[12:16] = v.hover_speed_exact
    assert np.max(np.abs(_derivatives(Quadrotor3D(v), x, np.zeros(4)))) < 1e-12


def test_scalar_conversion_keeps_the_vehicle():
    v = phantom2(1.0)
    quad = Quadrotor3D(v)
    ad = quad.ToAutoDiffXd()
    sym = quad.ToSymbolic()
    assert ad.vehicle is v and sym.vehicle is v
    rng = np.random.default_rng(1)
    x = rng.normal(size=16)
    x[12:16] = 800 + 50 * rng.normal(size=4)
    u = rng.normal(size=4)
    ctx = ad.CreateDefaultContext()
    xa = InitializeAutoDiff(x).flatten()
    ctx.SetContinuousState(xa)
    ad.get_input_port(0).FixValue(ctx, np.array([AutoDiffXd(ui) for ui in u]))
    d = ad.EvalTimeDerivatives(ctx).CopyToVector()
    value = np.array([di.value() for di in d])
    np.testing.assert_allclose(value, _derivatives(quad, x, u), rtol=1e-12)
    # d(vz_dot)/d(w1) = 2 kappa_b w1 cos(theta) cos(phi) / m with the 1.0 kg mass.
    grad = ExtractGradient(d)
    expected = 2 * v.kappa_b * x[12] * np.cos(x[8]) * np.cos(x[6]) / v.m
    assert grad[5, 12] == pytest.approx(expected, rel=1e-10)


def test_transcription_plants_share_the_equations():
    v = phantom2()
    scaling = scaling_for(scenarios.scenario1(), 31)
    w = scaling.rotor_speed_rad_s
    assert w == v.hover_speed
    rng = np.random.default_rng(2)
    z = np.concatenate([rng.normal(size=12) * 0.3, 1 + 0.05 * rng.normal(size=4), [3.0]])
    u = 0.05 * rng.normal(size=4)
    leaf = _derivatives(ScaledFlight(v, scaling), z, u)
    symbolic = _derivatives(symbolic_plant(v, scaling), z, u)
    np.testing.assert_allclose(leaf, symbolic, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(leaf, scaled_rhs(z, u, v, scaling), rtol=1e-12)
    x = np.concatenate([z[:12], z[12:16] * w])
    quad = _derivatives(Quadrotor3D(v), x, u * w)
    np.testing.assert_allclose(leaf[:12], quad[:12], rtol=1e-12)
    # the energy state's rate is the electrical power in the scaling's unit
    power = dyn.total_power(x[12:16], u * w, v.energy)
    assert leaf[16] == pytest.approx(power / scaling.energy_J, rel=1e-12)


def test_motor_block_outputs_voltage_times_current():
    v = phantom2()
    motors = BldcMotors(v)
    ctx = motors.CreateDefaultContext()
    w = np.array([900.0, 910.0, 920.0, 930.0])
    a = np.array([10.0, -20.0, 30.0, -40.0])
    motors.GetInputPort("rotor_speed").FixValue(ctx, w)
    motors.GetInputPort("rotor_accel").FixValue(ctx, a)
    i = motors.GetOutputPort("current").Eval(ctx)
    e = motors.GetOutputPort("voltage").Eval(ctx)
    p = motors.GetOutputPort("power").Eval(ctx)[0]
    assert p == pytest.approx(np.dot(e, i), rel=1e-12)
    assert p == pytest.approx(dyn.total_power(w, a, v.energy), rel=1e-10)
    assert i[0] == pytest.approx((0.04 + v.kappa_tau * 900**2 + 2e-4 * 900 + v.J * 10)
                                 / v.motor.K_T, rel=1e-12)


def test_kibam_conserves_charge_and_starts_at_gamma_c():
    b = Battery(C=18720.0, gamma=0.85, k_F=4.5e-5)
    battery = KiBaMBattery(b)
    ctx = battery.CreateDefaultContext()
    y = ctx.get_continuous_state_vector().CopyToVector()
    np.testing.assert_allclose(y, [15912.0, 2808.0])
    ctx.SetContinuousState([10000.0, 2808.0])
    battery.get_input_port(0).FixValue(ctx, [50.0])
    dy = battery.EvalTimeDerivatives(ctx).CopyToVector()
    assert dy.sum() == pytest.approx(-50.0, rel=1e-12)
    assert dy[1] == pytest.approx(-4.5e-5 * (2808 / 0.15 - 10000 / 0.85), rel=1e-12)
    assert battery.ToAutoDiffXd().battery is b


def test_hovering_diagram_meters_hover_power():
    v = phantom2()
    diagram, parts = build_flight_diagram(v, battery=Battery())
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    x = np.zeros(16)
    x[12:16] = v.hover_speed_exact
    parts["quad"].GetMyMutableContextFromRoot(ctx).SetContinuousState(x)
    diagram.get_input_port(0).FixValue(ctx, np.zeros(4))
    sim.AdvanceTo(2.0)
    hover_power = dyn.total_power([v.hover_speed_exact] * 4, [0.0] * 4, v.energy)
    assert diagram.GetOutputPort("energy").Eval(ctx)[0] == pytest.approx(2 * hover_power,
                                                                          rel=1e-9)
    state = QuadState(diagram.GetOutputPort("state").Eval(ctx))
    assert abs(state.z) < 1e-9 and abs(state.vz) < 1e-9


@pytest.mark.fast
def test_a_replay_that_uses_up_its_steps_is_a_failed_check(monkeypatch):
    """The open-loop replay is bounded by integrator steps (not the clock): past the budget
    the verification fails with one line saying where the replay got to."""
    from drake_energy.pipeline import SolveOptions, solve
    from drake_energy.verification import verify
    p = scenarios.scenario1()
    r = solve(p, SolveOptions(knots=31, max_knots=31), verify=False)
    assert verify.verify_result(r, p)["passed"]
    monkeypatch.setattr(verify, "REPLAY_STEPS_PER_POINT", 0.4)  # a tenth of what it needs
    report = verify.verify_result(r, p)
    assert not report["passed"] and not r.success and report["checks"] == {"replay": False}
    assert "the open-loop replay diverged" in report["reason"]
    assert "\n" not in report["reason"] and "of 20 s" in report["reason"]
    monkeypatch.undo()

    def fails(*args, **kwargs):  # as Drake's integrator says it of a path thrown far off
        raise RuntimeError("Error control wants to select step smaller than minimum allowed "
                           "(1.9e-14). This is typically an indication that ...")
    monkeypatch.setattr(verify, "interval_defect_vectors", fails)
    report = verify.verify_result(r, p)
    assert not report["passed"] and report["checks"] == {"replay": False}
    assert "could not be integrated" in report["reason"] and "\n" not in report["reason"]


@pytest.mark.parametrize("vehicle_name, drawn", [("phantom2", False), ("phantom2", True),
                                                 ("q1", False),
                                                 ("planar-morbidi2021", True)])
def test_the_symbolic_flight_replays_as_the_leaf_system_diagram(vehicle_name, drawn):
    """The verification replays the flight as one C++ SymbolicVectorSystem traced from the
    models' equations (1.1 s -> 0.17 s for scenario 1); it is the LeafSystem Diagram
    (model, BLDC motors or the c1..c9 polynomial, energy meters) to rounding."""
    from drake_energy import Result
    from drake_energy.verification.verify import simulate
    vehicle = get_vehicle(vehicle_name)
    m = model_of(vehicle)
    rng = np.random.default_rng(1)
    t = np.linspace(0.0, 2.0, 21)
    x0 = m.boundary_state(vehicle, (0.0,) * m.dimension)
    u = rng.normal(0.0, 3000.0, (len(t), m.n_u))  # hard braking too: e*i < 0 at times
    r = Result.of_trajectory(t=t, state_names=m.state_names, x=np.tile(x0, (len(t), 1)),
                             energy=np.zeros(len(t)), input_names=m.input_names, u=u,
                             interpolation="first_order_hold", success=True, solver="test",
                             solver_status="", iterations=0, solve_time_s=0.0)
    a = simulate(r, vehicle, samples=101, drawn=drawn, plant="symbolic")
    b = simulate(r, vehicle, samples=101, drawn=drawn, plant="leaf")
    np.testing.assert_allclose(a["x"], b["x"], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(a["energy_J"], b["energy_J"], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(a["power_W"], b["power_W"], rtol=1e-9, atol=1e-9)
    if drawn:
        np.testing.assert_allclose(a["drawn_energy_J"], b["drawn_energy_J"], rtol=1e-7,
                                   atol=1e-7)
        assert a["drawn_energy_J"][-1] > a["energy_J"][-1] + 1.0  # the braking is not netted


@pytest.mark.fast
def test_the_template_scope_finder_agrees_with_pydrakes():
    """systems swaps pydrake's inspect.stack() scope lookup (24 ms a call) for a frame walk
    while it instantiates templates: the same module for a caller two levels up, and
    pydrake's own lookup back afterwards (importing the package patches nothing)."""
    import inspect

    from pydrake.common import cpp_template

    import drake_energy.models.leaf_systems as systems

    def original(frame=2):
        return inspect.getmodule(inspect.stack()[frame][0])

    def ask(lookup):
        def two_levels_down():
            return lookup()
        return two_levels_down()

    pydrakes = cpp_template._get_module_from_stack
    assert pydrakes is not systems._caller_module
    with systems.fast_frame_walk():
        assert cpp_template._get_module_from_stack is systems._caller_module
        assert ask(cpp_template._get_module_from_stack) is ask(original)
    assert cpp_template._get_module_from_stack is pydrakes

