"""A transcription's Drake program and its time steps, shaped by the time mode and the
waypoints."""

from __future__ import annotations

import numpy as np
from pydrake.planning import DirectCollocation, DirectTranscription

from ..core.errors import InputError


def program(tr, N: int, fr: np.ndarray):
    """The collocation (:func:`collocation`) or, by the options' method, Drake's explicit
    Euler transcription (a fixed end time and an even mesh only)."""
    if tr.options.direct.collocation:
        return collocation(tr, N, fr)
    problem, tf = tr.problem, tr.problem.time.fixed_tf
    if tf is None or tr.options.mesh is not None or problem.via:
        raise InputError("the Euler transcription (--method transcription) supports a "
                         "fixed end time (--tf) and an even mesh only; use "
                         "collocation for free time, a budget, waypoints or a "
                         "refined mesh")
    return DirectTranscription(tr.plant, tr.context, N,
                               DirectTranscription.TimeStep(tf / (N - 1)))


def collocation(tr, N: int, fr: np.ndarray):
    """DirectCollocation whose time steps the time mode and the waypoints shape: fixed
    steps for a fixed end time (each interval its own length on an uneven mesh); free
    steps in the mesh's proportions otherwise; with waypoints one phase per segment,
    each with its own free duration (the intervals of a segment keep the mesh's
    proportions), the total fixed or within bounds."""
    lo, hi = tr.problem.time.tf_bounds
    if tr.problem.via:
        mt = DirectCollocation(tr.plant, tr.context, N, 1e-3 * lo * fr.min(), hi)
        bounds = [0, *tr.junctions, N - 1]
    elif tr.pinned_steps is not None:  # (as constants in the rows, or variables: the same)
        h = tr.pinned_steps
        mt = DirectCollocation(tr.plant, tr.context, N, h.min(), h.max())
        if tr.options.mesh is not None:  # each interval its own length
            for k in range(N - 1):
                mt.prog().AddBoundingBoxConstraint(h[k], h[k], mt.time_step(k)[0])
        return mt
    else:
        mt = DirectCollocation(tr.plant, tr.context, N, lo * fr.min(), hi * fr.max())
        if tr.options.mesh is None:
            mt.AddEqualTimeIntervalsConstraints()
            return mt
        bounds = [0, N - 1]
    prog = mt.prog()
    h = [mt.time_step(k)[0] for k in range(N - 1)]
    for s in range(len(bounds) - 1):  # within a segment: h_k f_first = h_first f_k
        first = bounds[s]
        for k in range(first + 1, bounds[s + 1]):
            prog.AddLinearEqualityConstraint(np.array([[fr[first], -fr[k]]]), [0.0],
                                             np.array([h[k], h[first]]))
    # The total within the time mode's bounds (the per-interval bounds alone let an
    # uneven mesh exceed them: seen, 60.8 s on a 60 s bound after refinement).
    if lo == hi:
        prog.AddLinearEqualityConstraint(np.ones((1, N - 1)), [lo], np.array(h))
    else:
        prog.AddLinearConstraint(np.ones((1, N - 1)), [lo], [hi], np.array(h))
    return mt
