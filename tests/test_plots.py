"""Figures people read: no backend forced at import, equal path axes with start and goal,
a title saying vehicle, energy and end time, power and energy panels, units on every axis."""

import subprocess
import sys

import numpy as np
import pytest

from drake_energy import FixedTime, Problem, SolveOptions, phantom2, solve

pytestmark = pytest.mark.fast


@pytest.fixture(scope="module")
def flight():
    import matplotlib
    matplotlib.use("Agg")
    r = solve(Problem(phantom2(), (2.0, 0.0, 0.5), time=FixedTime(4.0)), SolveOptions(knots=21))
    assert r.success
    return r


def test_importing_the_plots_leaves_the_backend_alone():
    code = ("import matplotlib; matplotlib.use('svg'); import drake_energy.outputs.plots; "
            "print(matplotlib.get_backend())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "svg"


def test_the_path_has_equal_axes_start_goal_and_a_title(flight):
    from drake_energy.outputs.plots import plot_path
    fig = plot_path([flight])
    ax = fig.axes[0]
    spans = [np.ptp(lim) for lim in (ax.get_xlim(), ax.get_ylim(), ax.get_zlim())]
    np.testing.assert_allclose(spans, spans[0], rtol=1e-9)  # a 2 m flight, y and z ~ 0
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[0] == f"phantom2: {flight.energy_J:.0f} J, 4.00 s"
    assert "start" in labels and "goal" in labels
    title = ax.get_title()
    assert "phantom2" in title and f"{flight.energy_J:.1f} J" in title and "4.00 s" in title
    assert all("[m]" in a for a in (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()))


def test_histories_have_power_and_energy_and_units_everywhere(flight):
    from drake_energy.outputs.plots import plot_histories
    fig = plot_histories(flight)
    drawn = [ax for ax in fig.axes if ax.axison]
    assert len(drawn) == 8
    for ax in drawn:
        assert ax.get_xlabel() == "t [s]" and "[" in ax.get_ylabel(), ax.get_ylabel()
    ylabels = [ax.get_ylabel() for ax in drawn]
    assert "power [W]" in ylabels and "energy [kJ]" in ylabels
    energy = next(ax for ax in drawn if ax.get_ylabel() == "energy [kJ]").lines[0]
    assert energy.get_ydata()[-1] == pytest.approx(flight.energy_J / 1e3, rel=1e-9)
    power = next(ax for ax in drawn if ax.get_ylabel() == "power [W]").lines[0]
    # the power is the energy's derivative: its integral is the energy
    t, p = power.get_xdata(), power.get_ydata()
    assert np.trapezoid(p, t) == pytest.approx(flight.energy_J, rel=1e-4)
    assert "phantom2" in fig.get_suptitle()


def test_sweep_axes_have_units():
    from drake_energy.outputs.plots import plot_sweep
    rows = [dict(goal=(0, 0, 25), param="max-rotor-speed", value=v, energy_J=e, tf_s=t,
                 success=True) for v, e, t in ((950, 3000, 4.0), (1000, 2900, 3.8))]
    fig = plot_sweep(rows)
    assert fig.axes[0].get_xlabel() == "maximum rotor speed w_max [rad/s]"
    assert fig.axes[0].get_ylabel() == "optimal energy [J]"


@pytest.fixture(scope="module")
def loop():
    """The benchmark's loop (rehberg2023) as its result (apps.rehberg.as_result), flown
    straight from via to via: a closed path (start == goal) through four position vias."""
    from types import SimpleNamespace

    from drake_energy.apps.rehberg import as_result
    from drake_energy.problems.benchmark import PROBLEMS
    p = PROBLEMS["loop"]
    knots = [0] + [v.knot for v in p.vias] + [p.steps - 1]
    corners = np.array([p.x0[:3]] + [v.values for v in p.vias] + [p.xf[:3]])
    x = np.tile(np.asarray(p.x0, float), (p.steps, 1))
    for i in range(3):
        x[:, i] = np.interp(np.arange(p.steps), knots, corners[:, i])
    u = np.full((p.steps - 1, 4), 0.09)
    s = SimpleNamespace(problem=p, t=p.times, x=x, u=u, checks={"success": True},
                        status="Solve_Succeeded", iterations=1, solve_seconds=0.0,
                        converged=True, cost=3.06, guess="hover", starts=(),
                        blocks="compiled")
    return as_result(s), p


def test_the_benchmarks_inputs_have_their_unit(loop):
    # the loop's rotor forces were drawn on an axis reading "inputs"
    from drake_energy.outputs.plots import plot_histories
    r, _ = loop
    fig = plot_histories(r)
    forces = [ax for ax in fig.axes if ax.axison and any(
        line.get_label() == "f1" for line in ax.lines)]
    assert len(forces) == 1 and forces[0].get_ylabel() == "rotor forces [N]"
    assert all("[" in ax.get_ylabel() for ax in fig.axes if ax.axison)


def test_a_closed_loop_shows_its_vias_its_start_and_its_goal(loop, flight):
    # the loop's four via positions were not marked, and the goal's star covered the start's
    # dot (start == goal): the vias are squares at their positions with their times, the
    # start a ring larger than the star around it
    from drake_energy.outputs.plots import plot_path
    r, p = loop
    ax = plot_path([r]).axes[0]
    by_label = {c.get_label(): c for c in ax.collections}
    vias = [c for c in ax.collections if c.get_label() not in ("start", "goal")]
    drawn = sorted(tuple(np.round(np.ravel(c._offsets3d), 9)) for c in vias)
    assert drawn == sorted(tuple(map(float, v.values)) for v in p.vias)
    texts = [t.get_text().strip() for t in ax.texts]
    for v in p.vias:
        assert f"t = {p.times[v.knot]:.2f} s" in texts
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels.count("via (position at a step)") == 1
    start, goal = by_label["start"], by_label["goal"]
    np.testing.assert_allclose(np.ravel(start._offsets3d), np.ravel(goal._offsets3d))
    assert start.get_sizes()[0] > 2 * goal.get_sizes()[0]  # the ring around the star
    assert start.get_facecolor().size == 0 or start.get_facecolor()[0][3] == 0.0
    assert start.get_zorder() > goal.get_zorder()
    # an open path keeps its filled start dot, and no via to mark
    ax = plot_path([flight]).axes[0]
    start = next(c for c in ax.collections if c.get_label() == "start")
    assert start.get_sizes()[0] == 40 and start.get_facecolor()[0][3] == 1.0
    assert "via (position at a step)" not in [t.get_text() for t in ax.get_legend().get_texts()]
