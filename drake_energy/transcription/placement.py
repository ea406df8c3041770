"""Where a transcription's rows go: at knots, inside the intervals (the interior points on
the collocation's cubic), between knots (the first-order hold's rows) and on the time.  The
functions behind ``Transcription.subject_to`` (and its older verbs), each given the
transcription ``tr``; the values they take are SI, scaled here."""

from __future__ import annotations

import numpy as np
from pydrake.solvers import QuadraticConstraint
from pydrake.symbolic import Expression, Variable

from ..core.errors import InputError
from ..solvers import Template


def knot_constraint(tr, what, lb, ub=np.inf, *, knots="all", states=None,
                    key="g") -> None:
    """lb <= what <= ub at each knot of ``knots`` (``Transcription.knots``; default all).

    ``what`` is either state indices (index n is the energy [J]): a bounding box with
    SI bounds ``lb``, ``ub`` (scalars or one per index; the transcription scales them);
    or names of a term's own states (``Transcription.add_states``, unscaled); or a
    function ``g(x)`` of the SI states ``states`` (default: all; Expressions, in that order)
    returning a list of expressions, one per entry of ``lb`` / ``ub``,
    placed as one template (the exact-Hessian backend walks it once).
    """
    ks, prog = tr.knots(knots), tr.prog
    if not callable(what):
        idx = list(what)
        if idx and all(isinstance(i, str) for i in idx):
            z = [own_states(tr, name) for name in idx]
            for k in ks:
                prog.AddBoundingBoxConstraint(lb, ub, np.array([v[k] for v in z]))
            return
        lo, hi = tr.scaled_values(idx, lb), tr.scaled_values(idx, ub)
        boxes = [prog.AddBoundingBoxConstraint(lo, hi, tr.knot_state(k)[idx]) for k in ks]
        if knots == "initial":  # the start's box, set again by Transcription.restart
            tr._start_boxes += [(b, idx) for b in boxes]
        elif knots == "final":  # the goal's (and any other end) box: restart's too
            tr._final_boxes += [(b, idx) for b in boxes]
        return
    n = len(tr.state_names)
    states = list(range(n) if states is None else states)
    scale = tr.state_scale()
    P = [Variable(f"{key}_p{i}") for i in range(len(states))]
    x = [Expression(v) if scale[s] == 1.0 else Expression(v) / scale[s]
         for v, s in zip(P, states)]
    lb = np.atleast_1d(np.asarray(lb, float))
    ub = np.broadcast_to(np.asarray(ub, float), lb.shape)
    template = Template(tuple(P), (), expressions(what(x)))
    tr.templates.append(template)
    for k in ks:
        z = tr.knot_state(k)
        template.add(prog, [z[i] for i in states], [], lb, ub)


def own_states(tr, name: str):
    """The N variables of the state ``name`` a term added (``Transcription.add_states``)."""
    try:
        return tr.extra_states[name]
    except KeyError:
        raise InputError(f"the program has no state called {name!r} (its terms added "
                         f"{sorted(tr.extra_states) or 'none'})") from None


def interior_constraint(tr, what, lb, ub=np.inf, *, key="g",
                        linear: bool = False) -> None:
    """lb <= what(p(s)) <= ub at the fractions s of :attr:`interior_points` inside
    every interval but the first (whose start is given), ``p(s)`` the position on the
    collocation's own interpolant: a cubic Hermite of the knots' positions and
    velocities (the positions' derivatives are the velocity states), so
    p(s) = H00 p_k + H10 h_k v_k + H01 p_k+1 + H11 h_k v_k+1, exact.  Each interior
    point is a position variable tied to its knots by these rows (linear for fixed
    time steps, bilinear in h_k and the velocities otherwise), shared by every term,
    and ``what`` is placed on it as one template, as at the knots (the same small
    expression, cheaper to build than the knots' expanded cubic).
    ``what(p)`` returns a list of expressions of the SI position, one per entry of
    ``lb`` / ``ub``.  ``linear``: ``what`` is linear in p (a floor, a geofence): with
    fixed time steps it is placed on the knots' states directly, as linear rows, with
    no interior variables (scenario 1's floor alone had added 270 variables and rows
    to a 31-knot re-plan)."""
    if linear and tr.fixed_steps is not None:
        interior_linear(tr, what, lb, ub)
        return
    if linear and tr.variable_steps and tr.pinned_steps is not None:
        interior_bilinear(tr, what, lb, ub)  # (a free end time's: as before, below)
        return
    points = interior_positions(tr)
    if not points:
        return
    d = len(tr.model.position)
    P = [Variable(f"{key}_q{i}") for i in range(d)]
    lb = np.atleast_1d(np.asarray(lb, float))
    ub = np.broadcast_to(np.asarray(ub, float), lb.shape)
    template = Template(tuple(P), (), expressions(what([Expression(v) for v in P])))
    tr.templates.append(template)
    for _, _, q in points:
        template.add(tr.prog, list(q), [], lb, ub)


def interior_linear(tr, what, lb, ub) -> None:
    """``interior_constraint`` of a linear ``what`` with fixed time steps: one
    sparse block of linear rows, in the knots' positions and velocities."""
    rows = interior_linear_rows(tr, what, lb, ub)
    if rows is None:
        return
    pos, vel, C, f0, lb, ub = rows
    N = tr.options.knots
    block = SparseRows()
    for k in range(1, N - 1):
        z0, z1, hk = tr.knot_state(k), tr.knot_state(k + 1), float(tr.fixed_steps[k])
        knots = ([z0[i] for i in pos], [z0[i] for i in vel], [z1[i] for i in pos],
                 [z1[i] for i in vel])
        for s in tr.interior_points:
            h00, h10, h01, h11 = hermite(s)
            weights = (h00, h10 * hk, h01, h11 * hk)
            for r in range(len(f0)):  # row r of C at p(s), over the four groups
                block.row([v for group in knots for v, c in zip(group, C[r]) if c],
                          [w * c for w in weights for c in C[r] if c],
                          lb[r] - f0[r], ub[r] - f0[r])
    block.add_to(tr.prog)


def interior_bilinear(tr, what, lb, ub) -> None:
    """``interior_constraint`` of a linear ``what`` with a fixed end time's steps as
    variables (``Transcription.variable_steps``): C p(s) + f0 on the knots' positions and
    velocities and the step h_k, bilinear in h_k and the velocities, one quadratic row
    each, with no interior variables (as :func:`interior_linear` for constant steps).  A
    free end time's keep their interior variables, as without ``variable_steps``: the
    courtyard's MPC flight took another way with these rows (9 re-plans adopted for 8,
    3.5 % more energy: IPOPT's path at the rotor limits)."""
    rows = interior_linear_rows(tr, what, lb, ub)
    if rows is None:
        return
    pos, vel, C, f0, lb, ub = rows
    N, d = tr.options.knots, len(pos)
    for k in range(1, N - 1):
        z0, z1, h = tr.knot_state(k), tr.knot_state(k + 1), tr.mt.time_step(k)[0]
        for s in tr.interior_points:
            h00, h10, h01, h11 = hermite(s)
            for r in range(len(f0)):  # over (h, p0, p1, v0, v1) of the row's axes
                axes_r = [i for i in range(d) if C[r, i]]
                c = C[r, axes_r]
                m = len(axes_r)
                b = np.concatenate([[0.0], h00 * c, h01 * c, np.zeros(2 * m)])
                Q = np.zeros((1 + 4 * m, 1 + 4 * m))
                Q[0, 1 + 2 * m:1 + 3 * m] = Q[1 + 2 * m:1 + 3 * m, 0] = h10 * c
                Q[0, 1 + 3 * m:] = Q[1 + 3 * m:, 0] = h11 * c
                variables = np.array([h] + [z0[pos[i]] for i in axes_r]
                                     + [z1[pos[i]] for i in axes_r]
                                     + [z0[vel[i]] for i in axes_r]
                                     + [z1[vel[i]] for i in axes_r])
                tr.prog.AddConstraint(QuadraticConstraint(Q, b, lb[r] - f0[r],
                                                          ub[r] - f0[r]), variables)


def interior_linear_rows(tr, what, lb, ub):
    """The interior points' axes and a linear ``what`` read as ``C p + f0`` on them:
    (positions, velocities, C, f0, lb, ub), or None where there are no interior points
    (:func:`interior_axes`)."""
    axes = interior_axes(tr)
    if axes is None:
        return None
    return (*axes, *linear_map(what, len(axes[0]), lb, ub))


def linear_map(what, d: int, lb, ub) -> tuple:
    """A linear ``what`` of a d-vector as ``what(p) = C p + f0``, read off at the origin and
    the unit points, with its bounds as arrays: (C, f0, lb, ub)."""
    lb = np.atleast_1d(np.asarray(lb, float))
    ub = np.broadcast_to(np.asarray(ub, float), lb.shape)
    f0 = np.array(what([0.0] * d), float)
    C = np.column_stack([np.array(what(list(np.eye(d)[i])), float) - f0
                         for i in range(d)])
    return C, f0, lb, ub


def interior_axes(tr):
    """The (positions, velocities) state indices the interior points are made of, or
    None where there are none (no interior points, or not the collocation's cubic);
    refused where they are scaled (the Hermite is written in SI states)."""
    if not tr.interior_points or not tr.interpolation.linear:
        return None
    pos, vel = list(tr.model.position), list(tr.model.velocity)
    scale = tr.state_scale()
    if any(scale[i] != 1.0 for i in pos + vel):
        raise InputError("interior path constraints need unscaled positions and "
                         "velocities")
    return pos, vel


def hermite(s: float) -> tuple:
    """The cubic Hermite basis (H00, H10, H01, H11) at the fraction ``s``."""
    return (2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2,
            s**3 - s**2)


def interior_positions(tr) -> list:
    """The interior points' position variables, made (with their rows) on first use:
    a list of (interval, fraction, variables)."""
    if tr._interior is not None:
        return tr._interior
    tr._interior = []
    axes = interior_axes(tr)
    if axes is None:
        return tr._interior
    pos, vel = axes
    mt, prog, N = tr.mt, tr.prog, tr.options.knots
    fixed, d, S = tr.fixed_steps, len(pos), len(tr.interior_points)
    for k in range(1, N - 1):  # not in the first interval: its start is given (as
        # the knots' "path" leaves out the start), maybe already inside a clearance
        z0, z1 = tr.knot_state(k), tr.knot_state(k + 1)
        h = None if fixed is not None else mt.time_step(k)[0]
        qs = [prog.NewContinuousVariables(d, f"interior_{k}_{s:g}")
              for s in tr.interior_points]
        tr._interior += [(k, s, q) for s, q in zip(tr.interior_points, qs)]
        if fixed is not None:  # q - h00 p0 - h10 h v0 - h01 p1 - h11 h v1 = 0, linear:
            hk = float(fixed[k])  # one block of rows per interval
            A = np.zeros((S * d, S * d + 4 * d))
            for j, s in enumerate(tr.interior_points):
                h00, h10, h01, h11 = hermite(s)
                for i in range(d):
                    row = j * d + i
                    A[row, row] = 1.0
                    for c, coef in enumerate((-h00, -h10 * hk, -h01, -h11 * hk)):
                        A[row, S * d + c * d + i] = coef
            knots = [z0[i] for i in pos] + [z0[i] for i in vel] + [z1[i] for i in pos] + [
                z1[i] for i in vel]
            prog.AddLinearEqualityConstraint(A, np.zeros(S * d),
                                             np.concatenate([*qs, np.array(knots)]))
            continue
        for s, q in zip(tr.interior_points, qs):
            h00, h10, h01, h11 = hermite(s)
            for i, (ip, iv) in enumerate(zip(pos, vel)):
                # q - h00 p0 - h01 p1 - h (h10 v0 + h11 v1) = 0 over (q, p0, p1, h, v0, v1)
                Q = np.zeros((6, 6))
                Q[3, 4] = Q[4, 3] = -h10
                Q[3, 5] = Q[5, 3] = -h11
                b = np.array([1.0, -h00, -h01, 0.0, 0.0, 0.0])
                prog.AddConstraint(QuadraticConstraint(Q, b, 0.0, 0.0),
                                   np.array([q[i], z0[ip], z1[ip], h, z0[iv], z1[iv]]))
    return tr._interior


def guess_interior(tr) -> None:
    """The interior points' guess: the Hermite of the knots' guessed states (read and set
    in one call each: one per point cost a sphere's re-plan 4 ms)."""
    if not tr._interior:
        return
    m, mt, prog, N = tr.model, tr.mt, tr.prog, tr.options.knots
    pos, vel = list(m.position), list(m.velocity)
    Z = prog.GetInitialGuess(np.concatenate([tr.knot_state(k) for k in range(N)]))
    Z = Z.reshape(N, -1)
    h = (np.asarray(tr.fixed_steps, float) if tr.fixed_steps is not None
         else prog.GetInitialGuess(np.array([mt.time_step(k)[0] for k in range(N - 1)])))
    points, values = [], []
    for k, s, q in tr._interior:
        h00, h10, h01, h11 = hermite(s)
        points.append(q)
        values.append(h00 * Z[k, pos] + h10 * h[k] * Z[k, vel] + h01 * Z[k + 1, pos]
                      + h11 * h[k] * Z[k + 1, vel])
    prog.SetInitialGuess(np.concatenate(points), np.concatenate(values))


def interval_bound(tr, rows, coefficients, lb, ub) -> None:
    """Rows between knots for a state driven by an input under the first-order hold:
    lb <= x_i(t_k) + h_k (p0 u_j(t_k) + p1 u_j(t_k+1)) <= ub for each (p0, p1) of
    ``coefficients`` and each (k, i, j) of ``rows`` (interval k, state i, input j with
    x_i' = u_j); ``lb``, ``ub`` one SI bound per row of ``rows``.  Linear where the
    time steps are fixed; otherwise quadratic in (h_k, x_i, u_j), as Drake's
    QuadraticConstraint (evaluated in C++)."""
    mt, prog, fixed_h, coef = tr.mt, tr.prog, tr.fixed_steps, list(coefficients)
    # SI -> scaled by ``state_scale`` (the rows repeat states, which scaled_values does
    # not take; its division and this product differ in the last bit, and scenario 3's
    # solve follows that bit: left as measured)
    n, scale = len(tr.state_names), tr.state_scale()
    per = [scale[i] if i < n else 1.0 / tr.energy_unit for _, i, _ in rows]
    lows = np.asarray(lb, float) * per
    highs = np.asarray(ub, float) * per
    if fixed_h is not None:  # linear: all rows as one sparse block (one binding, so
        # pydrake converts once, not once per interval)
        block = SparseRows()
        for (k, i, j), lo, hi in zip(rows, lows, highs):
            w0, a0, a1 = tr.knot_state(k)[i], tr.knot_input(k)[j], tr.knot_input(k + 1)[j]
            for p0, p1 in coef:
                block.row([w0, a0, a1], [1.0, fixed_h[k] * p0, fixed_h[k] * p1], lo, hi)
        block.add_to(prog)
        return
    for (k, i, j), lo, hi in zip(rows, lows, highs):
        w0, a0, a1 = tr.knot_state(k)[i], tr.knot_input(k)[j], tr.knot_input(k + 1)[j]
        h = mt.time_step(k)[0]
        b = np.array([0.0, 1.0, 0.0, 0.0])
        for p0, p1 in coef:
            Q = np.zeros((4, 4))
            Q[0, 2] = Q[2, 0] = p0
            Q[0, 3] = Q[3, 0] = p1
            prog.AddConstraint(QuadraticConstraint(Q, b, lo, hi), np.array([h, w0, a0, a1]))


def time_constraint(tr, knot: int, lb: float, ub: float) -> None:
    """lb <= the time at ``knot`` [s] <= ub."""
    h = np.array([tr.mt.time_step(k)[0] for k in range(knot)])
    if lb == ub:
        tr.prog.AddLinearEqualityConstraint(np.ones((1, knot)), [lb], h)
    else:
        tr.prog.AddLinearConstraint(np.ones((1, knot)), [lb], [ub], h)


class SparseRows:
    """Linear rows lb <= sum coef * variable <= ub gathered into one sparse
    LinearConstraint (each variable one column, however many rows use it): one binding
    where one per row or per interval cost a 31-knot re-plan milliseconds in pydrake's
    conversions."""

    def __init__(self):
        self.columns: dict = {}  # variable id -> column
        self.variables, self.data, self.rows, self.cols = [], [], [], []
        self.lb, self.ub = [], []

    def row(self, variables, coefficients, lb: float, ub: float) -> None:
        r = len(self.lb)
        for v, c in zip(variables, coefficients):
            col = self.columns.setdefault(v.get_id(), len(self.variables))
            if col == len(self.variables):
                self.variables.append(v)
            self.rows.append(r)
            self.cols.append(col)
            self.data.append(float(c))
        self.lb.append(float(lb))
        self.ub.append(float(ub))

    def add_to(self, prog) -> None:
        if not self.lb:
            return
        from scipy.sparse import csc_matrix
        A = csc_matrix((self.data, (self.rows, self.cols)),
                       shape=(len(self.lb), len(self.variables)))
        prog.AddLinearConstraint(A, np.array(self.lb), np.array(self.ub),
                                 np.array(self.variables))


def expressions(values) -> tuple:
    return tuple(e if isinstance(e, Expression) else Expression(e) for e in values)


class OlderVerbs:
    """``Transcription``'s placement verbs from before ``subject_to``: each one grid of it
    (kept for the terms written against them, ``tests/test_new_term.py`` among them)."""

    def add_knot_constraint(self, what, lb, ub=np.inf, *, knots="all", states=None,
                            key="g") -> None:
        self.subject_to(what, lb, ub, grid=knots, states=states, key=key)

    def add_interior_constraint(self, what, lb, ub=np.inf, *, key="g",
                                linear: bool = False) -> None:
        self.subject_to(what, lb, ub, grid="interior", key=key, linear=linear)

    def add_final_constraint(self, what, lb, ub) -> None:
        self.subject_to(what, lb, ub, grid="final")

    def add_interval_bound(self, rows, coefficients, lb, ub) -> None:
        self.subject_to(rows, lb, ub, grid="intervals", coefficients=coefficients)

    def add_time_constraint(self, knot: int, lb: float, ub: float) -> None:
        self.subject_to("time", lb, ub, grid=knot)

    def add_on_path(self, key: str, expressions) -> None:
        """lb <= g(p) at the "path" knots for the position p [m], ``expressions(p)``
        returning (g, lb)."""
        dim = len(self.model.position)
        lb = expressions([0.0] * dim)[1]
        self.subject_to(lambda p: expressions(p)[0], lb, np.inf, grid="path",
                        states=self.model.position, key=key)

    # -- costs (:mod:`.costs`) ----------------------------------------------------------
