"""The studio's solves, in its own planning session (:class:`~drake_energy.pipeline.Planner`):
a slider move is solved warm from the flight shown, on that flight's mesh with its rotor
bounds between knots and IPOPT's multipliers (one IPOPT solve of the program it had, no
mesh ladder), then verified, and its mesh refined where a check a finer mesh can mend
failed; any of them stops at the next iteration when a newer request comes."""

from __future__ import annotations

import dataclasses

import numpy as np

from ...core.session import CancelToken
from ...outputs.results import Result
from ...pipeline import Planner
from ...problems import Problem
from ...problems.world import clearance_of
from ...transcription import SolveOptions
from .controls import Controls, studio_problem

# A slider solve keeps the shown flight's mesh (refined where it had to be) while it has at
# most this many times the studio's knots; beyond, it is solved on the studio's even mesh.
MESH_GROWTH = 2.0
# Where the world's terms hold inside every interval too (fractions of it), and how much
# more than the problem's clearance the knots and those points keep (a share of it, so that
# the margin scales with the vehicle), so that a slider solve's path does not cut through a
# wall between its knots and the verification that follows finds the clearance kept
# without a finer mesh (DESIGN.md, "The studio").
INTERIOR_POINTS = (1 / 3, 2 / 3)
WORLD_MARGIN = 0.125


class Stopped(Exception):
    """A newer request stopped the work (the next round solves it)."""


class Work:
    """The solves of a studio planning ``base``'s flights with ``options`` (its slider solves'
    knots); ``news()`` says whether a newer request waits (then the running solve stops after
    its iteration)."""

    def __init__(self, base: Problem, options: SolveOptions, news):
        self.base, self.options, self.news = base, options, news
        self.planner = Planner(base, options)
        self.planner.between_knots = {}  # carried from one solve to the next, same mesh
        self.planner.interior_points = INTERIOR_POINTS
        self.planner.progress = self._progress
        self._stopped = False
        # (a result, its program's multipliers, its units): a slider solve warm from that
        # result holds its units too, so that the plant's numbers (the energy unit follows a
        # free end time's guess, which follows the goal) and their walked dynamics are kept
        self._multipliers = (None, None, None)
        self._vehicles = {base.vehicle.name: base.vehicle}

    def problem(self, request: Controls) -> Problem:
        """The problem ``request`` asks for (InputError naming what is wrong)."""
        name = request.vehicle
        if name not in self._vehicles:
            from ...vehicles.files import get_vehicle
            self._vehicles[name] = get_vehicle(name)
        return studio_problem(self.base, request, self._vehicles[name])

    def _progress(self, stats) -> bool:
        if self.news():  # a newer request: this session's solves stop (their loops too)
            self._stopped = True
            self.planner.cancel()
        return self._stopped

    def _run(self, what):
        """``what()`` in the session; Stopped when a newer request stopped it."""
        self._stopped = False
        try:
            return what()
        finally:
            if self._stopped:
                self.planner.token = CancelToken()  # the next request's session goes on
                raise Stopped()  # the result of a stopped solve is dropped

    def mesh_of(self, warm: Result | None) -> SolveOptions:
        """The options of a slider solve warm from ``warm``: on its mesh (see
        :data:`MESH_GROWTH`), else the studio's."""
        o = self.options
        if warm is None or warm.knots is None or len(warm.t) > MESH_GROWTH * o.knots:
            return o
        fractions = np.diff(warm.t) / (warm.t[-1] - warm.t[0])
        if len(warm.t) == o.knots and np.allclose(fractions, 1.0 / (o.knots - 1), rtol=0,
                                                  atol=1e-9):
            return o  # the even mesh (the program of the flight shown, kept: steps._kept_program)
        return dataclasses.replace(o, knots=len(warm.t),
                                   mesh=tuple(float(f) for f in fractions))

    def solve(self, problem: Problem, warm: Result | None, *, full: bool = False) -> Result:
        """``problem`` solved warm from ``warm`` (None: the pipeline's guess): a slider solve
        (``full`` False: not verified, on ``warm``'s mesh) or the full solve (verified, mesh
        refined, from the studio's knots).  A warm solve that does not converge (an obstacle
        moved across the path) is solved again from the pipeline's own guess."""
        planner = self.planner
        planner.world_margin = WORLD_MARGIN * clearance_of(problem)  # [m]
        planner.options = self.options if full else self.mesh_of(warm)
        # a slider move restarts the program it had where only its goal, end time or
        # start moved (steps._kept_program); the solve button transcribes as solve() does
        planner.keep_program = not full
        planner.warm = warm
        mine, multipliers, units = self._multipliers
        ours = mine is warm and warm is not None
        planner.multipliers = multipliers if ours else None
        planner.scaling = units if ours and not full else None
        r = self._run(lambda: planner.solve(problem, verify=full))
        if not r.solver_converged and warm is not None:
            planner.warm, planner.multipliers, planner.scaling = None, None, None
            planner.options = self.options
            r = self._run(lambda: planner.solve(problem, verify=full))
        planner.scaling = None
        if r.solver_converged and planner.solved is not None:
            self._multipliers = (r, planner.solved.multipliers, planner.solved_scaling)
        return r

    def verify(self, result: Result, problem: Problem) -> dict:
        """Verify ``result`` (fills ``result.verification`` and ``result.success``)."""
        from ...pipeline.steps import verify_with_certificate
        return verify_with_certificate(result, problem, self.planner.tolerances)

    def can_mend(self, result: Result) -> bool:
        """Whether a finer mesh can mend what ``result``'s verification found (the Hermite
        path between knots cutting an obstacle's clearance, the interval defects)."""
        report = result.verification or {}
        failed = {k for k, ok in (report.get("checks") or {}).items() if not ok}
        return (bool(failed) and bool(result.solver_converged)
                and failed <= set(report.get("refined_by", ()))
                and (result.knots or 0) < self.options.max_knots)

    def refine(self, result: Result, problem: Problem) -> Result:
        """``result``'s mesh refined (Planner.refine) until its verification passes."""
        self.planner.options = self.options
        self.planner.world_margin = WORLD_MARGIN * clearance_of(problem)
        self.planner.keep_program = True  # the refined mesh's, for the moves after it
        out = self._run(lambda: self.planner.refine(result, problem))
        if out is not result and out.solver_converged and self.planner.solved is not None:
            self._multipliers = (out, self.planner.solved.multipliers,
                                 self.planner.solved_scaling)
        return out

