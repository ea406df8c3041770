"""The model extension point: a new vehicle model is one module (here: this test) plus its
vehicle, and the rest of the package -- problems, Drake systems, transcription, the
exact-Hessian solver, verification, replay and figures -- takes it without a change."""

import dataclasses

import numpy as np
import pytest

from drake_energy import FixedTime, PlanarProblem, SolveOptions, solve
from drake_energy.models import get_model, model_of, planar, register, registered
from drake_energy.params import PlanarVehicle
from drake_energy.vehicle_files import planar_morbidi2021

pytestmark = pytest.mark.fast


def _no_drag_rhs(x, a, vehicle):
    """The planar model without its body-frame drag (a model of our own)."""
    return planar.rhs(x, a, dataclasses.replace(vehicle, beta_x=0.0, beta_z=0.0))


NO_DRAG = register(dataclasses.replace(planar.MODEL, name="planar-no-drag", rhs=_no_drag_rhs,
                                       doc="planar quadrotor without drag (a test model)"))


class NoDragVehicle(PlanarVehicle):
    model_name = "planar-no-drag"


def _vehicle():
    v = planar_morbidi2021()
    return NoDragVehicle(**{f.name: getattr(v, f.name) for f in dataclasses.fields(v)})


def test_a_new_model_runs_through_the_whole_package(tmp_path):
    from drake_energy.plots import plot_histories, plot_path
    from drake_energy.replay import pose_trajectory
    vehicle = _vehicle()
    assert model_of(vehicle) is NO_DRAG and "planar-no-drag" in registered()
    problem = PlanarProblem(vehicle, (0.0, 10.0), FixedTime(2.2))
    r = solve(problem, SolveOptions(knots=31))
    assert r.success, r.verification.get("checks")
    assert r.problem["model"] == "planar-no-drag"
    # Without drag the climb costs less than with it (same flight, the paper's model).
    with_drag = solve(PlanarProblem(planar_morbidi2021(), (0.0, 10.0), FixedTime(2.2)),
                      SolveOptions(knots=31))
    assert r.energy_J < with_drag.energy_J
    poses = pose_trajectory(r).vector_values(r.t)
    np.testing.assert_allclose(poses[2], r.state("z"), atol=5e-3)
    plot_histories(r).savefig(tmp_path / "h.png")
    plot_path([r]).savefig(tmp_path / "p.png")


def test_unknown_models_are_named():
    from drake_energy.errors import InputError
    with pytest.raises(InputError, match="unknown vehicle model 'hexacopter'; known: "):
        get_model("hexacopter")
