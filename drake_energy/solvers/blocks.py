"""The pieces a translated program is assembled from, each with its exact derivatives:
sparse polynomial rows of degree <= 2 (:class:`_Rows`), groups of bindings of one shape
sharing one CasADi function (:class:`_Group`), and :func:`assemble_nlp`, which puts them
together into the NLP and the ``grad_f`` / ``jac_g`` / ``hess_lag`` functions nlpsol takes."""

from __future__ import annotations

import numpy as np


class _Rows:
    """Sparse polynomial rows of degree <= 2 in x, vectorised:
    g_r = c_r + sum b_k x[l_k] + sum q_k x[i_k] x[j_k] over the row's terms."""

    def __init__(self):
        self.m = 0
        self.lin_rows, self.lin_cols, self.lin_vals = [], [], []
        self.quad_rows, self.quad_i, self.quad_j, self.quad_vals = [], [], [], []
        self.const_vals: list = []

    def add(self, cols, A, const=None, Q=None):
        """Rows A x (+ 0.5 x'Qx for a single row) (+ const) over variables ``cols``."""
        A = np.atleast_2d(np.asarray(A, float))
        rows, cs = np.nonzero(A)
        self.lin_rows.append(rows + self.m)
        self.lin_cols.append(np.asarray(cols)[cs])
        self.lin_vals.append(A[rows, cs])
        if Q is not None:
            Q = np.asarray(Q, float)
            i, j = np.nonzero(Q)
            self.quad_rows.append(np.full(len(i), self.m))
            self.quad_i.append(np.asarray(cols)[i])
            self.quad_j.append(np.asarray(cols)[j])
            self.quad_vals.append(0.5 * Q[i, j])
        k = A.shape[0]
        self.const_vals.append(np.zeros(k) if const is None else
                               np.broadcast_to(np.asarray(const, float), (k,)).copy())
        first = self.m
        self.m += k
        return first

    def finish(self):
        def cat(parts, dtype=float):
            return np.concatenate(parts).astype(dtype) if parts else np.zeros(0, dtype)

        self.lin_rows, self.lin_cols = cat(self.lin_rows, int), cat(self.lin_cols, int)
        self.quad_rows, self.quad_i = cat(self.quad_rows, int), cat(self.quad_i, int)
        self.quad_j = cat(self.quad_j, int)
        self.values = np.concatenate([cat(self.lin_vals), cat(self.quad_vals),
                                      cat(self.const_vals)])
        self.key = (self.m, self.lin_rows.tobytes(), self.lin_cols.tobytes(),
                    self.quad_rows.tobytes(), self.quad_i.tobytes(), self.quad_j.tobytes())
        del self.lin_vals, self.quad_vals, self.const_vals

    def build(self, X, P):
        """The rows as an MX column (m) from decision variables X and their parameter slice P,
        with the exact derivative entries: ``jac`` (rows, cols, values) of the rows and
        ``hess(lam)`` (rows, cols, values) of lam' g, upper triangle."""
        import casadi as ca
        nl, nq = len(self.lin_rows), len(self.quad_rows)
        b_lin, q = P[:nl], P[nl:nl + nq]
        out = P[nl + nq:nl + nq + self.m]
        xi, xj = _take(X, self.quad_i), _take(X, self.quad_j)
        if nl:
            out = out + _sum_rows(self.m, self.lin_rows, b_lin * _take(X, self.lin_cols))
        if nq:
            out = out + _sum_rows(self.m, self.quad_rows, q * xi * xj)
        jac = (np.concatenate([self.lin_rows, self.quad_rows, self.quad_rows]),
               np.concatenate([self.lin_cols, self.quad_i, self.quad_j]),
               ca.vertcat(b_lin, q * xj, q * xi))
        lo = np.minimum(self.quad_i, self.quad_j)
        hi = np.maximum(self.quad_i, self.quad_j)
        diagonal = ca.DM(np.where(self.quad_i == self.quad_j, 2.0, 1.0))

        def hess(lam):
            """lam: MX column (m) of row multipliers."""
            return lo, hi, _take(lam, self.quad_rows) * q * diagonal

        return out, jac, hess


def _take(v, idx):
    """v[idx] as an MX column, also for an empty ``idx``."""
    import casadi as ca
    if not len(idx):
        return ca.MX(0, 1)
    return ca.reshape(v.nz[np.asarray(idx, int).tolist()], len(idx), 1)


def _sum_rows(m: int, rows: np.ndarray, values):
    """sum of ``values`` (MX column) into ``m`` rows by ``rows``."""
    import casadi as ca
    k = len(rows)
    S = ca.DM(ca.Sparsity.triplet(m, k, rows.tolist(), list(range(k))), 1.0)
    return ca.mtimes(S, values)


def _assemble(nr: int, nc: int, parts):
    """A sparse MX (nr x nc) from (rows, cols, values) parts; repeated entries add up."""
    import casadi as ca
    parts = [p for p in parts if len(p[0])]
    if not parts:
        return ca.MX(nr, nc)
    R = np.concatenate([p[0] for p in parts]).astype(np.int64)
    C = np.concatenate([p[1] for p in parts]).astype(np.int64)
    V = ca.vertcat(*[p[2] for p in parts])
    key = C * nr + R  # column-major, the order of CasADi's nonzeros
    unique, inverse = np.unique(key, return_inverse=True)
    S = ca.DM(ca.Sparsity.triplet(len(unique), len(key), inverse.tolist(),
                                  list(range(len(key)))), 1.0)
    sp = ca.Sparsity.triplet(nr, nc, (unique % nr).tolist(), (unique // nr).tolist())
    return ca.MX(sp, ca.mtimes(S, V))


class _Group:
    """Bindings of one shape sharing one SX function ``F(local vars, local constants)``,
    mapped over the group; each member has its own variable indices and constants.  The
    constants are ``shared`` (the first ones, the same for every member: a template's or
    the dynamics' own, passed once and broadcast by the map) then each member's
    ``values`` (a template instance's numbers, a walked binding's constants)."""

    def __init__(self, function, n_out: int, shared=(), cse: bool = False,
                 compiled: bool = False):
        self.function = function
        self.n_out = n_out
        self.cse = cse  # CasADi's common subexpressions (a template's repeated ones)
        self.compiled = compiled  # the block functions as machine code (.compiled)
        self.shared = list(shared)
        self.indices: list = []
        self.values: list = []

    @property
    def n_params(self) -> int:
        """The group's share of the parameter vector: the shared constants, then each
        member's."""
        return len(self.shared) + sum(len(v) for v in self.values)

    def build(self, X, P):
        """Values (binding by binding, ``n_out`` rows each) and exact derivative entries:
        ``jac`` (local rows, cols, values) and ``hess(lam)`` (rows, cols, values) of
        sum_k lam_k' F_k, upper triangle; derivatives of one member are taken symbolically
        once and ``map``-ped over the group."""
        import casadi as ca
        K, F = len(self.indices), self.function
        idx = np.array(self.indices, int)  # (K, n_vars)
        nv, ns = idx.shape[1], len(self.shared)
        nm = len(self.values[0]) if self.values else 0
        W = ca.reshape(_take(X, idx.ravel()), nv, K)
        Cs = P[:ns] if ns else ca.MX(0, 1)
        Cm = ca.reshape(P[ns:ns + nm * K], nm, K) if nm else ca.MX(0, K)
        w, cm, cs = ca.SX.sym("w", nv), ca.SX.sym("cm", nm), ca.SX.sym("cs", ns)
        lam = ca.SX.sym("lam", self.n_out)
        y = F(w, ca.vertcat(cs, cm))
        cse = {"cse": self.cse}
        Ff = ca.Function("block", [w, cm, cs], [y], cse)
        Jf = ca.Function("block_jac", [w, cm, cs], [ca.jacobian(y, w)], cse)
        Hf = ca.Function("block_hess", [w, cm, cs, lam], [ca.hessian(ca.dot(lam, y), w)[0]],
                         cse)
        if self.compiled:  # the values with their Jacobian: nlpsol differentiates their graph
            from . import compiled
            Ff, Jf, Hf = compiled.load([Ff, Jf, Hf], differentiable=(0,))

        def mapped(f):  # the shared constants (input 2) broadcast, not repeated
            return f.map(f.name() + "_map", "serial", K, [2], []) if K > 1 else f

        values = ca.vec(mapped(Ff)(W, Cm, Cs))
        sj = Jf.sparsity_out(0)
        jr, jc = np.array(sj.get_triplet(), dtype=int).reshape(2, -1)
        jac = ((np.arange(K)[:, None] * self.n_out + jr[None, :]).ravel(),
               idx[:, jc].ravel(), _take(mapped(Jf)(W, Cm, Cs), np.arange(len(jr) * K)))
        sh = Hf.sparsity_out(0)
        hr, hc = np.array(sh.get_triplet(), dtype=int).reshape(2, -1)
        gr, gc = idx[:, hr].ravel(), idx[:, hc].ravel()
        keep = np.nonzero(gr <= gc)[0]

        def hess(lam_values):
            """lam_values: MX (n_out x K) of multipliers."""
            return gr[keep], gc[keep], _take(mapped(Hf)(W, Cm, Cs, lam_values), keep)

        return values, jac, hess


def assemble_nlp(n: int, n_params: int, cost_rows: _Rows, con_rows: _Rows, cost_groups: dict,
                 con_groups: dict):
    """The CasADi NLP (x, p, f, g) over ``n`` variables and ``n_params`` parameters, and its
    exact derivatives as the functions ``grad_f``, ``jac_g`` and ``hess_lag`` that nlpsol
    takes (built block by block, so their size does not grow with the number of intervals).

    ``n_params``: the length of the translation's ``parameters()``.
    """
    import casadi as ca
    X = ca.MX.sym("x", n)
    P = ca.MX.sym("p", int(n_params))
    lam_f = ca.MX.sym("lam_f")
    offset = 0

    def take(k):
        nonlocal offset
        part = P[offset:offset + k]
        offset += k
        return part

    def group_params(g):
        return take(g.n_params)

    # The objective: cost rows and cost groups, each summed.
    # Parameters in the order of parameters(): cost rows, constraint rows, groups.
    f_rows, f_jac, f_hess = cost_rows.build(X, take(len(cost_rows.values)))
    g_rows, g_jac, g_hess = con_rows.build(X, take(len(con_rows.values)))
    f = ca.sum1(f_rows)
    grad = [(f_jac[1], np.zeros(len(f_jac[1]), int), f_jac[2])]
    hess = [f_hess(ca.repmat(lam_f, max(cost_rows.m, 1), 1))]
    for g in cost_groups.values():
        values, jac, h = g.build(X, group_params(g))
        f = f + ca.sum1(values)
        grad.append((jac[1], np.zeros(len(jac[1]), int), jac[2]))
        hess.append(h(ca.repmat(lam_f, g.n_out, len(g.indices))))
    # The constraints: rows first, then the groups (expressions, dynamics).
    g_parts, jac_parts = [g_rows], [g_jac]
    at = con_rows.m
    ng = at + sum(len(g.indices) * g.n_out for g in con_groups.values())
    lam_g = ca.MX.sym("lam_g", ng)
    hess.append(g_hess(lam_g[:at]))
    for g in con_groups.values():
        values, jac, h = g.build(X, group_params(g))
        k = len(g.indices) * g.n_out
        g_parts.append(values)
        jac_parts.append((jac[0] + at, jac[1], jac[2]))
        hess.append(h(ca.reshape(lam_g[at:at + k], g.n_out, len(g.indices))))
        at += k
    gvec = ca.vertcat(*g_parts)
    grad_f = ca.densify(_assemble(n, 1, grad))
    jac_g = _assemble(ng, n, jac_parts)
    hess_l = _assemble(n, n, hess)
    functions = dict(
        grad_f=ca.Function("nlp_grad_f", [X, P], [f, grad_f], ["x", "p"],
                           ["f", "grad_f_x"]),
        jac_g=ca.Function("nlp_jac_g", [X, P], [gvec, jac_g], ["x", "p"],
                          ["g", "jac_g_x"]),
        hess_lag=ca.Function("nlp_hess_l", [X, P, lam_f, lam_g], [hess_l],
                             ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"]))
    return dict(x=X, p=P, f=f, g=gvec), functions
