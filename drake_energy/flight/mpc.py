"""The receding-horizon controller: re-plan the rest of the flight every ``period`` s from the
measured state (:mod:`.replan`), and track the latest plan with the TVLQR between re-plans.

:class:`Mpc` is a Drake ``LeafSystem`` sampled at the tracking controller's 200 Hz, with the
same ports as :class:`~drake_energy.flight.tracking.Tvlqr` (input ``state``, output
``rotor_accel_command``), so it flies in the same Diagram (:func:`~.harness.fly`): flown
vehicle, disturbances, rotor limits, motors and energy meter.  At every re-plan time it
solves (in zero simulated time: the solve's wall time is reported, and a solve over its
time budget is not adopted), then tracks u = u0(t) - K(t) (x~ - x0(t)) about the newest
plan (x0, u0 its interpolants), with the gains K(t) of the TVLQR along the original plan
(the Riccati equation is not solved again per re-plan; the re-plans stay close to it) and
the same integral action on the position.

With ``estimate_wind`` the constant wind is estimated from the last period's acceleration
residual: the measured change of velocity against the planning model's (with its drag and
the current estimate), a residual r [m/s^2] updating the estimate by R diag(drag)^-1 R' r.
A mass error shows as such a residual too (as a vertical wind); the planning model then
carries the force it needs.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from ..progress import stage
from ..results import Result
from .replan import Replan, Replanner, ReplanSettings


class Mpc(LeafSystem):
    """Re-plan every ``settings.period`` s and track the latest plan (module docstring).
    ``gains``: the TVLQR along ``result`` (:func:`~.tracking.tvlqr_gains`); ``vehicle``:
    the planned vehicle.  ``replans`` lists every attempt (:class:`~.replan.Replan`)."""

    def __init__(self, result: Result, vehicle, model, gains, k_i: float,
                 settings: ReplanSettings = ReplanSettings(), period: float = 5e-3):
        super().__init__()
        self.result, self.vehicle, self.model = result, vehicle, model
        self.gains, self.k_i, self.period = gains, float(k_i), float(period)
        self.settings = settings
        self.replanner = Replanner(result, vehicle, settings)
        self.pos, self.vel = list(model.position), list(model.velocity)
        self.n_z = len(self.pos)
        self.replans: list[Replan] = []
        with stage("building the re-plan solver (a first re-plan from the start)"):
            first = self.replanner.replan(0.0, result.x[0, :model.n_x], result, 0.0)
        self.build_seconds = first.seconds
        self.reset()
        self.DeclareVectorInputPort("state", model.n_x)
        u0 = result.u[0]
        index = self.DeclareDiscreteState(np.concatenate([np.zeros(self.n_z), u0]))
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._update)
        self.DeclareStateOutputPort("controller_state", index)
        self.DeclareVectorOutputPort("rotor_accel_command", model.n_u, self._calc,
                                     prerequisites_of_calc={self.xd_ticket()})

    def reset(self):
        """Back to the original plan, no re-plans, no wind estimate (before a flight)."""
        self.plan, self.plan_t0 = self.result, 0.0
        self.X, self.U = self.result.state_trajectory(), self.result.input_trajectory()
        self.replans = []
        self.next_replan = self.settings.period
        self.wind = np.zeros(3)
        self.samples: list = []  # (t, x) since the last re-plan, for the wind estimate

    def end_time(self) -> float:
        """The latest plan's end time [s] (a free end time moves with the re-plans)."""
        return self.plan_t0 + float(self.plan.t[-1])

    def latest_end(self) -> float:
        """The latest end time a re-plan may choose [s]."""
        r = self.replanner
        return max(r.tf, r.tf_bounds[1]) if r.free else r.tf

    # -- the wind estimate ----------------------------------------------------------------
    def _air_vehicle(self):
        v = self.vehicle
        drag = v.drag if any(v.drag) else v.reference_drag
        return v.in_air(drag=drag, wind=tuple(self.wind))

    def _update_wind(self):
        """The estimate, updated from the samples of the last period (see the module)."""
        if len(self.samples) < 3 or self.model.dimension != 3:
            return
        v = self._air_vehicle()
        ts = np.array([s[0] for s in self.samples])
        xs = np.array([s[1] for s in self.samples])
        model_acc = np.array([np.asarray(self.model.rhs(x, np.zeros(self.model.n_u), v),
                                         float)[self.vel] for x in xs])
        measured = (xs[-1, self.vel] - xs[0, self.vel]) / (ts[-1] - ts[0])
        predicted = np.trapezoid(model_acc, ts, axis=0) / (ts[-1] - ts[0])
        r = measured - predicted
        from .. import dynamics as dyn
        x = xs[-1]
        R = np.array(dyn.body_axes(x[6], x[8], x[10]), float).T  # columns: body axes
        d = np.asarray(v.drag, float)
        self.wind = self.wind + R @ ((R.T @ r) / d)

    # -- the discrete update --------------------------------------------------------------
    def _replan(self, t: float, x: np.ndarray):
        s = self.settings
        if s.estimate_wind:
            self._update_wind()
        out = self.replanner.replan(t, x, self.plan, self.plan_t0,
                                    self.wind if s.estimate_wind else None)
        self.replans.append(out)
        if out.ok:
            self.plan, self.plan_t0 = out.plan, t
            self.X, self.U = out.plan.state_trajectory(), out.plan.input_trajectory()
        self.samples = []

    def _update(self, context, discrete_state):
        t, g, s = context.get_time(), self.gains, self.settings
        x = self.get_input_port(0).Eval(context).copy()
        if s.estimate_wind:
            self.samples.append((t, x.copy()))
        if t >= self.next_replan - 1e-9:
            if self.end_time() - t >= s.min_horizon_s:
                self._replan(t, x)
            self.next_replan += s.period
        local = float(np.clip(t - self.plan_t0, 0.0, self.plan.t[-1]))
        x0 = self.X.value(local).ravel()[:self.model.n_x]
        u0 = self.U.value(local).ravel()
        K, k0 = g.at(t)
        if self.plan is not self.result:
            k0 = 0.0  # the affine term belongs to the original plan's interpolant
        z = context.get_discrete_state_vector().CopyToVector()[:self.n_z]
        if self.k_i > 0:
            z = z + self.period * (x[self.pos] - x0[self.pos])
            x[self.pos] += self.k_i * z
        u = u0 - K @ (x - x0) - k0
        discrete_state.get_mutable_vector().SetFromVector(np.concatenate([z, u]))

    def _calc(self, context, output):
        output.SetFromVector(context.get_discrete_state_vector().CopyToVector()[self.n_z:])

    # -- the report -----------------------------------------------------------------------
    def report(self) -> dict:
        """The re-plans of the last flight: counts, wall times [s], iterations, the wind
        estimate [m/s] and each adopted plan's knot positions (the replay's ghosts)."""
        times = np.array([r.seconds for r in self.replans]) if self.replans else np.zeros(0)
        iters = [r.iterations for r in self.replans if r.iterations is not None]
        adopted = [r for r in self.replans if r.ok]
        return dict(
            controller="mpc", replan_period_s=self.settings.period,
            replan_knots=self.settings.knots, replans=len(self.replans),
            replan_failures=len(self.replans) - len(adopted),
            replan_solve_time_median_s=float(np.median(times)) if len(times) else 0.0,
            replan_solve_time_max_s=float(times.max()) if len(times) else 0.0,
            replan_iterations_median=float(np.median(iters)) if iters else 0.0,
            replan_build_s=float(self.build_seconds),
            replan_failure_reasons=sorted({r.why for r in self.replans if not r.ok}),
            wind_estimate_m_s=[float(c) for c in self.wind],
            replanned_paths=[dict(t0=r.t, t=(r.t + r.plan.t).tolist(),
                                  position=r.plan.x[:, self.pos].tolist(),
                                  energy_J=float(r.plan.energy_J)) for r in adopted])
