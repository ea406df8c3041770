"""The receding-horizon controller: re-plan the rest of the flight every ``period`` s from the
measured state (:mod:`.replan`), and track the latest plan with the TVLQR between re-plans.

:class:`Mpc` is the tracking controller :class:`~drake_energy.flight.lqr.Tvlqr` (a Drake
``LeafSystem`` at 200 Hz: input ``state``, output ``rotor_accel_command``, the same tracking
law) whose reference is its latest plan, so it flies in the same Diagram
(:func:`~.harness.fly`): flown vehicle, disturbances, rotor limits, motors and energy
meter.  It tracks u = u0(t) - K(t) (x~ - x0(t)) about the plan in force (x0, u0 its
interpolants), with the gains K(t) of the TVLQR along the original plan (the Riccati
equation is not solved again per re-plan; the re-plans stay close to it) and the same
integral action on the position.

The adoption rule (:func:`adopted`).  At every re-plan time t (t = period, 2 period, ...,
while at least ``min_horizon_s`` of the plan in force remains) the controller solves the
rest of the flight from the state measured at t.  The solve takes a delay d
(:meth:`~.replan.ReplanSettings.delay_s`: by default simulated, ``latency_s + iterations x
iteration_cost_s``, so the same input gives the same flight on any machine; with
``clock="wall"`` the measured wall time).  The re-plan is adopted if and only if IPOPT
converged (with real-time iterations, ``rti_iterations``: or its last iterate keeps every
constraint row to :data:`~.replan.RTI_FEASIBILITY`), d <= the budget (``time_budget_s``,
default the period) and its path keeps the plan's world (floor, geofence, obstacles'
clearance, to 1 mm) between its knots too, on the collocation's interpolant
(:func:`cuts_world`: a re-plan keeps the world at its knots and interior points, with
``world_margin_m`` more, and is checked everywhere against the plan's own) and, for a time
mode whose optima are many (``replans_in_tube``: an energy budget, whose scenario 3 has
loops 15 m apart, one of which a 31-knot re-plan converged to), its path stays within the
flight's tube round the original plan's path (:func:`leaves_tube`); it is then flown
from the first control step (200 Hz) at or after t + d, in its own time from t (the
vehicle flew the old plan meanwhile).  Otherwise it is discarded and the plan in force is
kept.  The budget is at most the period, so a re-plan is adopted before the next starts.

With ``estimate_wind`` the constant wind is estimated from the last period's acceleration
residual: the measured change of velocity against the planning model's (with its drag and
the current estimate), a residual r [m/s^2] updating the estimate by R diag(drag)^-1 R' r.
A mass error shows as such a residual too (as a vertical wind); the planning model then
carries the force it needs.
"""

from __future__ import annotations

import time
from contextlib import contextmanager

import numpy as np

from ..models import dynamics as dyn
from ..core.errors import Interrupted
from ..core.progress import stage
from ..outputs.results import Result
from .clearance import TUBE_M
from .replan import Replan, Replanner, ReplanSettings, in_wind
from .lqr import Tvlqr


def cuts_world(plan: Result, problem, vehicle, model, per_interval: int = 20) -> str:
    """Why the path of ``plan`` (a re-plan) breaks the world of ``problem`` (the original
    plan's problem dict, or that problem read back) on its interpolant, sampled
    ``per_interval`` points per interval, or "" where it keeps it
    (:func:`~.clearance.flown_clearance`, its 1 mm tolerance)."""
    from .clearance import flown_clearance
    if isinstance(problem, dict) and not problem.get("world"):
        return ""
    t = np.asarray(plan.t, float)
    ts = np.unique(np.concatenate([np.linspace(a, b, per_interval + 1)
                                   for a, b in zip(t[:-1], t[1:])]))
    X = np.asarray(plan.state_trajectory().vector_values(ts)).T
    report = flown_clearance(problem, vehicle, model, ts, X)
    breach = report.get("flown_world_breach")
    return f"cuts the world between its knots: {breach[len('the flown path is '):]}" \
        if breach else ""


def _positions(plan: Result, model, per_interval: int = 20) -> np.ndarray:
    """The positions (M, dim) [m] of ``plan``'s interpolant, ``per_interval`` points per
    interval."""
    t = np.asarray(plan.t, float)
    ts = np.unique(np.concatenate([np.linspace(a, b, per_interval + 1)
                                   for a, b in zip(t[:-1], t[1:])]))
    return np.asarray(plan.state_trajectory().vector_values(ts)).T[:, list(model.position)]


def leaves_tube(plan: Result, path: np.ndarray, radius: float, model) -> str:
    """Why the path of ``plan`` (a re-plan) leaves the tube of ``radius`` [m] round
    ``path`` (the original plan's positions, (M, dim)), or "" where it stays inside."""
    from .clearance import tube_distance
    d = float(np.max(tube_distance(path, _positions(plan, model))))
    return (f"out of the {radius:g} m tube round the plan: {d:.3g} m from its path"
            if d > radius else "")


def adopted(replan: Replan, settings: ReplanSettings) -> tuple[bool, str]:
    """The adoption rule (module docstring): whether ``replan`` is adopted, and why not."""
    budget = settings.budget_s
    if not replan.ok:
        if "WallTime" in replan.why:  # IPOPT stopped by the wall-clock budget
            return False, f"stopped by time: the wall-clock budget {budget:g} s ({replan.why})"
        return False, replan.why or "not converged"
    if replan.delay_s > budget:
        if settings.clock == "wall":
            return False, (f"stopped by time: a wall delay of {replan.delay_s:.3f} s, over "
                           f"the wall-clock budget {budget:g} s")
        return False, f"over the budget: a delay of {replan.delay_s:.3f} s > {budget:g} s"
    return True, ""


@contextmanager
def _interrupted(where: str):
    """A re-plan's Interrupted (its session cancelled), said with ``where`` in the flight;
    it goes out of the simulation (pybind11 re-raises it), so no flight is reported."""
    try:
        yield
    except Interrupted as e:
        raise Interrupted(f"{where}: {e.note}") from None


class Mpc(Tvlqr):
    """Re-plan every ``settings.period`` s and track the latest plan (module docstring).
    ``gains``: the TVLQR along ``result`` (:func:`~.tracking.tvlqr_gains`); ``vehicle``:
    the planned vehicle.  ``replans`` lists every attempt (:class:`~.replan.Replan`)."""

    def __init__(self, result: Result, vehicle, model, gains, k_i: float,
                 settings: ReplanSettings = ReplanSettings(), period: float = 5e-3,
                 tube: float = TUBE_M):
        super().__init__(gains, model, k_i, period)
        self.result, self.vehicle, self.model = result, vehicle, model
        self.settings = settings
        self.tube, self.path = float(tube), _positions(result, model)  # see leaves_tube
        self.replanner = Replanner(result, vehicle, settings)
        self.vel = list(model.velocity)
        with stage("building the re-plan solver (a first re-plan from the start)"), \
                _interrupted("during the MPC flight's first re-plan, before the flight"):
            first = self.replanner.replan(0.0, result.x[0, :model.n_x], result, 0.0)
        self.build_seconds = first.seconds
        # the flight: the plan flown (the original until a re-plan is adopted), from when
        self.plan, self.plan_t0 = result, 0.0
        self.X = self.U = None  # the adopted plan's interpolants
        self.replans: list[Replan] = []
        self.pending: Replan | None = None  # adopted, flown from t + its delay
        self.next_replan = settings.period
        self.wind = np.zeros(3)  # the estimate [m/s]
        self.samples: list = []  # (t, x) since the last re-plan, for the wind estimate

    def end_time(self) -> float:
        """The latest plan's end time [s] (a free end time moves with the re-plans)."""
        return self.plan_t0 + float(self.plan.t[-1])

    # -- the wind estimate ----------------------------------------------------------------
    def _update_wind(self):
        """The estimate, updated from the samples of the last period (see the module)."""
        if len(self.samples) < 3:
            return
        v = in_wind(self.vehicle, self.wind)
        ts = np.array([s[0] for s in self.samples])
        xs = np.array([s[1] for s in self.samples])
        model_acc = np.array([np.asarray(self.model.rhs(x, np.zeros(self.model.n_u), v),
                                         float)[self.vel] for x in xs])
        measured = (xs[-1, self.vel] - xs[0, self.vel]) / (ts[-1] - ts[0])
        predicted = np.trapezoid(model_acc, ts, axis=0) / (ts[-1] - ts[0])
        r = measured - predicted
        x = xs[-1]
        R = np.array(dyn.body_axes(x[6], x[8], x[10]), float).T  # columns: body axes
        d = np.asarray(v.drag, float)
        self.wind = self.wind + R @ ((R.T @ r) / d)

    # -- the discrete update --------------------------------------------------------------
    def _replan(self, t: float, x: np.ndarray):
        s = self.settings
        if s.estimate_wind:
            self._update_wind()
        k = len(self.replans) + 1
        with _interrupted(f"during re-plan {k} of the MPC flight, at t = {t:.2f} s of "
                          f"{self.end_time():.2f} s"):
            out = self.replanner.replan(t, x, self.plan, self.plan_t0,
                                        self.wind if s.estimate_wind else None)
        why = ""
        if out.ok:  # the adoption's checks are part of the re-plan (and of its time)
            start, cpu = time.perf_counter(), time.process_time()
            # the plan's problem as the re-planner read it back once, not read again
            why = cuts_world(out.plan, self.replanner.planned, self.vehicle, self.model)
            if not why and self.replanner.planned.time.replans_in_tube:
                why = leaves_tube(out.plan, self.path, self.tube, self.model)
            out.seconds += time.perf_counter() - start
            out.cpu_seconds += time.process_time() - cpu
        out.delay_s = s.delay_s(out.iterations, out.seconds)
        out.ok, out.why = adopted(out, s)
        if out.ok and why:
            out.ok, out.why = False, why
        self.replans.append(out)
        if out.ok:
            self.pending = out
        self.samples = []

    def _adopt_due(self, t: float):
        """Fly the pending re-plan from ``t`` [s] once its delay has passed."""
        p = self.pending
        if p is not None and t >= p.t + p.delay_s - 1e-9:
            self.plan, self.plan_t0, p.adopted_at = p.plan, p.t, t
            self.X, self.U = p.plan.state_trajectory(), p.plan.input_trajectory()
            self.pending = None

    def reference(self, t: float, x: np.ndarray):
        """Re-plan from ``x`` when it is time to; then the plan in force at ``t`` [s]."""
        s = self.settings
        if s.estimate_wind:
            self.samples.append((t, x.copy()))
        self._adopt_due(t)
        if t >= self.next_replan - 1e-9:
            if self.end_time() - t >= s.min_horizon_s:
                self._replan(t, x)
                self._adopt_due(t)  # a zero delay (latency_s = 0, no iteration)
            self.next_replan += s.period
        if self.plan is self.result:
            return super().reference(t, x)
        local = float(np.clip(t - self.plan_t0, 0.0, self.plan.t[-1]))
        K, _ = self.gains.at(t)
        # the affine term k0 belongs to the original plan's interpolant
        return (self.X.value(local).ravel()[:self.model.n_x], self.U.value(local).ravel(),
                K, 0.0)

    # -- the plan in force and the report -------------------------------------------------
    def plan_in_force(self, ts) -> np.ndarray:
        """The states (M, n_x) of the plan the controller tracked at each flight time
        ``ts`` [s]: the original plan until the first adoption, then each adopted re-plan
        from the step it was adopted at (its own time from its start)."""
        ts = np.asarray(ts, float)
        n = self.model.n_x
        out = self.result.sample(ts)[0][:, :n]
        for r in self.replans:
            if r.adopted_at is None:
                continue
            later = ts >= r.adopted_at - 1e-9
            if later.any():
                local = np.clip(ts[later] - r.t, 0.0, float(r.plan.t[-1]))
                out[later] = r.plan.sample(local)[0][:, :n]
        return out

    def report(self) -> dict:
        """The re-plans of the last flight: counts (adopted, discarded and why), the
        adoption rule's budget and delays [s], wall times [s], iterations, the wind
        estimate [m/s] and each adopted plan's knot positions (the replay's ghosts)."""
        s = self.settings
        times = np.array([r.seconds for r in self.replans]) if self.replans else np.zeros(0)
        cpus = np.array([r.cpu_seconds for r in self.replans]) if self.replans else np.zeros(0)
        delays = np.array([r.delay_s for r in self.replans]) if self.replans else np.zeros(0)
        iters = [r.iterations for r in self.replans if r.iterations is not None]
        adopted_ = [r for r in self.replans if r.adopted_at is not None]
        discarded = [r for r in self.replans if r.adopted_at is None]
        for r in discarded:
            if r.ok:  # adopted by the rule, but the flight ended within its delay
                r.ok, r.why = False, "not flown: the flight ended within its delay"
        reasons: dict = {}
        for r in discarded:
            key = r.why.split(":")[0]
            reasons[key] = reasons.get(key, 0) + 1
        return dict(
            controller="mpc", replan_period_s=s.period,
            replan_knots=s.knots, estimate_wind=s.estimate_wind,
            replan_clock=s.clock, replan_budget_s=s.budget_s,
            replan_delay_model=(f"{s.latency_s:g} s + {s.iteration_cost_s:g} s per IPOPT "
                                f"iteration (at most {s.iteration_cap})"
                                if s.clock == "simulated" else "the measured wall time"),
            replan_rti_iterations=s.rti_iterations,
            replan_world_margin_m=s.world_margin_m,
            replans=len(self.replans), replans_adopted=len(adopted_),
            replan_failures=len(discarded), replan_discarded_why=reasons,
            replan_adopted_at_s=[float(r.adopted_at) for r in adopted_],
            replan_iterations=[r.iterations for r in self.replans],
            replan_delay_median_s=float(np.median(delays)) if len(delays) else 0.0,
            replan_delay_max_s=float(delays.max()) if len(delays) else 0.0,
            replan_solve_time_median_s=float(np.median(times)) if len(times) else 0.0,
            replan_solve_time_max_s=float(times.max()) if len(times) else 0.0,
            replan_cpu_time_median_s=float(np.median(cpus)) if len(cpus) else 0.0,
            replan_iterations_median=float(np.median(iters)) if iters else 0.0,
            replan_build_s=float(self.build_seconds),
            replan_failure_reasons=sorted({r.why for r in discarded}),
            wind_estimate_m_s=[float(c) for c in self.wind],
            replanned_paths=[dict(t0=r.t, adopted_at=float(r.adopted_at),
                                  t=(r.t + r.plan.t).tolist(),
                                  position=r.plan.x[:, self.pos].tolist(),
                                  energy_J=float(r.plan.energy_J)) for r in adopted_])
