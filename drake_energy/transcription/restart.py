"""A transcription kept for another problem: :class:`Restart`, the re-plans' cached program.

The re-plans of one flight differ in their start state and in what remains of their end
time (a fixed one, or a free one's bounds); the studio's slider moves in their goal and
end time; everything else (vehicle, world, terms, mesh, units) is the flight's.  A
program whose time steps stay variables in its rows (``Transcription(variable_steps=True)``:
pinned by their bounds, not constants) holds all three as bounding boxes only: the start's
and the goal's (the ``BoundaryStates`` term's, placed through ``subject_to(...,
grid="initial")`` and ``grid="final"``) and the time steps' (Drake's own, made with the
collocation, and a fixed end time's per interval on an uneven mesh; a free end time on an
even mesh bounds nothing else).
:meth:`Restart.restart` sets those boxes for the next problem in Drake's program, and the
exact-Hessian backend, which keeps its translation with the program
(``solve_program(kept=...)``), re-reads the boxes and calls the solver built for the
structure: no transcription, no translation, no new nlpsol.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..problems import FixedTime, FreeTime

# the problem's fields a restart may change: the start, and the time mode's bounds
RESTART_FIELDS = ("initial", "start", "start_yaw", "time")
# and the goal, where its box is the only row that reads it (Restart._goal_for)
GOAL_FIELDS = ("goal", "goal_yaw")
# the time modes whose rows and objective read no goal (MaxRange's rows do)
GOAL_FREE_MODES = (FixedTime, FreeTime)


class Restart:
    """``Transcription``'s restart (see the module)."""

    def _restartable(self, variable_steps: bool) -> None:
        """The rows' time steps: ``fixed_steps`` the pinned steps as constants, or None with
        ``variable_steps`` (the collocation's only); and what a restart sets again,
        recorded while the program is made: the time steps' boxes (Drake's own, the only
        boxes when this is called) and the start's (recorded by
        ``placement.knot_constraint``); and, for a program meant to be restarted, the dict
        its solver keeps its translation in (change it only through :meth:`restart`)."""
        self.variable_steps = bool(variable_steps) and self.options.direct.collocation
        self.fixed_steps = None if self.variable_steps else self.pinned_steps
        self._step_boxes = list(self.prog.bounding_box_constraints())
        self._start_boxes: list = []
        self._final_boxes: list = []
        self._kept = {} if self.variable_steps else None

    def restart(self, problem) -> bool:
        """This program made ``problem``'s, where that differs from the transcribed problem
        only in its start state (``x_start``), its goal (``x_goal``: :meth:`_goal_for`) and
        its time bounds (a fixed end time, with ``variable_steps``, or a free end time's
        bounds: :meth:`_steps_for`): the start's, the goal's and the time steps' bounding
        boxes set again (every other row, cost, parameter and the units stay).  False, the
        program unchanged, where anything else differs (the vehicle, the world, the terms,
        another time mode, waypoints, a term of the user's, which may read the start or
        the end time): transcribe that problem anew."""
        old = self.problem
        ok = (type(problem) is type(old) and len(self._start_boxes) == 1
              and not problem.extra_terms and not problem.via
              and all(_same(getattr(problem, f.name), getattr(old, f.name))
                      for f in dataclasses.fields(old)
                      if f.name not in RESTART_FIELDS + GOAL_FIELDS))
        steps = self._steps_for(problem.time, old.time) if ok else False
        moved = not all(_same(getattr(problem, f, None), getattr(old, f, None))
                        for f in GOAL_FIELDS)
        goal = (self._goal_for(problem.x_goal, tuple(problem.terminal_indices)) if ok and moved
                else None)
        ok = ok and steps is not False and goal is not False
        if ok:
            self._set_boxes(problem.x_start, problem.time.fixed_tf is not None, steps, goal)
            self.problem = problem
        return ok

    def _set_boxes(self, x_start, fixed_time: bool, steps, goal) -> None:
        """The start's (``x_start``: SI, n_x), the time steps' (``steps``: (lo, hi) [s], or
        None; ``fixed_time``: pinned) and the goal's (``goal``: (box, scaled bounds), or
        None) boxes set again."""
        n = len(self.state_names)
        box, idx = self._start_boxes[0]
        x0 = self.scaled_values(idx, np.append(x_start[:n], 0.0)[idx])
        if steps is not None:
            lo, hi = steps
            index = {self.mt.time_step(k)[0].get_id(): k for k in range(len(lo))}
            for b in self._step_boxes:
                at = [index[v.get_id()] for v in b.variables()]
                b.evaluator().set_bounds(lo[at], hi[at])
            if fixed_time:
                self.pinned_steps = lo
        box.evaluator().set_bounds(x0, x0)
        if goal is not None:
            goal[0].evaluator().set_bounds(goal[1], goal[1])

    def _goal_for(self, x_goal, terminal_indices: tuple):
        """The goal's box and its new (scaled) bounds for another goal state ``x_goal``
        (SI, n_x) imposed on ``terminal_indices``; False where a restart cannot take it: a
        soft end (a terminal penalty), other imposed end states, a time mode whose rows
        read the goal, or another box at the end (the sign of a unit sphere's component,
        which follows the goal)."""
        old = self.problem
        fixed = [i for i in old.terminal_indices if i < len(self.state_names)]
        if (old.terminal_weight is not None or type(old.time) not in GOAL_FREE_MODES
                or len(self._final_boxes) != 1 or self._final_boxes[0][1] != fixed
                or terminal_indices != tuple(old.terminal_indices)):
            return False
        box, idx = self._final_boxes[0]
        return box, self.scaled_values(idx, np.asarray(x_goal)[idx])


    def _steps_for(self, t, t0):
        """The time steps' new bounds (lo, hi) [s] for the time mode ``t`` (the program's:
        ``t0``): None where the mode is the same, False where a restart cannot take it.  A
        fixed end time's steps, pinned, where they are variables in the rows
        (``variable_steps``), on any mesh (each step its own box); a free end time's
        bounds, which on an even mesh bound the steps alone (``steps.collocation``; an
        uneven one's total is a linear row).  Other modes and meshes are transcribed
        anew."""
        if t == t0:
            return None
        if type(t) is not type(t0) or _but_time(t) != _but_time(t0):
            return False
        fr = np.asarray(self.fractions, float)
        if isinstance(t, FixedTime) and self.variable_steps:
            return t.fixed_tf * fr, t.fixed_tf * fr
        if isinstance(t, FreeTime) and self.pinned_steps is None and not self.options.mesh:
            return np.full(fr.shape, t.tf_min * fr.min()), np.full(fr.shape, t.tf_max * fr.max())
        return False


def _same(a, b) -> bool:
    """Whether two fields of a problem are equal (the same object, or equal by value; a
    value whose equality is not one truth, e.g. holding arrays, is not taken as equal)."""
    if a is b:
        return True
    try:
        return bool(a == b)
    except ValueError:
        return False


# the time modes' fields a restart sets as the time steps' bounds (Restart._steps_for)
TIME_FIELDS = ("tf", "tf_min", "tf_max")


def _but_time(mode) -> dict:
    """A time mode's description without its time bounds."""
    return {k: v for k, v in mode.describe().items() if k not in TIME_FIELDS}
