"""Solve a Drake ``MathematicalProgram`` with IPOPT and exact second derivatives (CasADi).

Drake's ``IpoptSolver`` build has no exact Hessian (limited-memory quasi-Newton only).  This
backend translates the program that ``DirectCollocation`` / ``DirectTranscription`` built,
binding by binding, into a CasADi NLP and solves it with the IPOPT (MUMPS) bundled in the
``casadi`` wheel, exact Hessian of the Lagrangian included:

* bounding boxes -> variable bounds; linear (in)equalities, linear and quadratic costs and
  quadratic constraints -> sparse vectorised rows;
* expression costs and constraints -> Drake's ``Expression`` tree walked with ``Unapply()``;
  bindings of one shape share one CasADi function, ``map``-ped over them;
* the dynamic constraints, rebuilt from the plant's own symbolic dynamics (``ToSymbolic()``)
  with Drake's formulas: the Hermite-Simpson defect of ``DirectCollocationConstraint``
  (direct_collocation.cc) and the explicit-Euler defect of ``DirectTranscription``'s
  constraint, one function ``map``-ped over the intervals.

Any other binding type is refused with its name (:class:`UnsupportedBinding`); nothing is
dropped.  Every numeric constant (bounds, matrix entries, the constants inside expressions
and the dynamics: mass, inertia, c1..c9, goal, budget, time step) is a *parameter* of the
CasADi graph, so programs of the same structure (vehicle model, knots, problem type) reuse
one built solver: a sweep pays the build once per process.

:func:`solve_program` returns a :class:`ProgramResult`: Drake's ``MathematicalProgramResult``
(solution, status, cost) plus what pydrake cannot set on it (solver name, status text,
iterations, the multipliers as ``GetDualSolution`` gives them: d(optimal cost)/d(bound)).
"""

from __future__ import annotations

import math
import threading
import time
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np
from pydrake.solvers import (IpoptSolver, MathematicalProgram, SnoptSolver, SolutionResult,
                             Solve, SolverId, SolverOptions)
from pydrake.symbolic import Expression, ExpressionKind, MakeVectorContinuousVariable

from .errors import InputError

SOLVERS = ("ipopt", "drake-ipopt", "snopt")
SOLVER_NAMES = {"ipopt": "IPOPT (CasADi, exact Hessian)",
                "drake-ipopt": "IPOPT (Drake, limited-memory Hessian)",
                "snopt": "SNOPT (Drake)"}


class UnsupportedBinding(InputError):
    """The program holds a binding the exact-Hessian backend cannot translate."""


# -- options and result ---------------------------------------------------------------------
@dataclass(frozen=True)
class SolverSettings:
    """How to run a solver on a program.

    ``tol`` is IPOPT's overall tolerance on the (scaled) KKT conditions, ``constr_viol_tol``
    its absolute constraint tolerance; ``acceptable`` allows IPOPT's acceptable-point stop
    (off by default: a solve either converges to ``tol`` or says it did not).
    ``time_limit_s`` caps the wall time; ``callback(stats: dict)`` is called every iteration
    of the exact-Hessian backend with ``iteration``, ``objective`` (scaled), ``constraint_
    violation`` and ``elapsed_s``, and stops the solve when it returns True.
    """

    solver: str = "ipopt"
    tol: float = 1e-8
    constr_viol_tol: float = 1e-8
    max_iterations: int = 3000
    mu_init: float | None = None  # None: IPOPT's default (0.1)
    mu_strategy: str = "adaptive"
    acceptable: bool = False
    time_limit_s: float | None = None
    print_level: int = 0
    options: tuple = ()  # extra (name, value) pairs for the solver
    callback: object = field(default=None, compare=False, hash=False)

    def __post_init__(self):
        if self.solver not in SOLVERS:
            raise InputError(f"--solver must be one of {', '.join(SOLVERS)}, got "
                             f"'{self.solver}'")


class ProgramResult:
    """Drake's ``MathematicalProgramResult`` with the solver's name, status text, iteration
    count, wall time and multipliers (pydrake has no setters for those).

    Reads like a ``MathematicalProgramResult`` (``GetSolution``, ``is_success``,
    ``get_solution_result``, ``get_optimal_cost``, ``GetDualSolution``); pass ``.drake`` to
    Drake functions that need the C++ type (``GetSampleTimes``, ``Reconstruct...``).
    """

    def __init__(self, drake_result, *, solver: str, status: str, iterations: int | None,
                 seconds: float, cost: float | None = None, duals=None,
                 build_seconds: float = 0.0, cached: bool = False):
        self.drake = drake_result
        self.solver = solver
        self.status = status
        self.iterations = iterations
        self.seconds = seconds
        self.build_seconds = build_seconds
        self.cached = cached
        self._cost = cost
        self._duals = duals

    def GetSolution(self, v):
        return self.drake.GetSolution(v)

    def get_x_val(self):
        return self.drake.get_x_val()

    def is_success(self) -> bool:
        return self.drake.is_success()

    def get_solution_result(self):
        return self.drake.get_solution_result()

    def get_optimal_cost(self) -> float:
        return self.drake.get_optimal_cost() if self._cost is None else self._cost

    def get_solver_id(self) -> SolverId:
        return SolverId(self.solver)

    def GetDualSolution(self, binding) -> np.ndarray:
        if self._duals is None:
            return self.drake.GetDualSolution(binding)
        return self._duals(binding)


# -- Drake Expression -> CasADi ------------------------------------------------------------
class _Walker:
    """Drake ``Expression`` -> CasADi SX in local symbols.

    ``variables`` maps a Drake variable id to an SX scalar.  Every float constant becomes the
    next entry of the SX vector ``self.constants`` (its value in ``self.values``), except
    exponents of ``pow`` (part of the structure); ``self.key`` records the structure.
    """

    _UNARY = {ExpressionKind.Sin: "sin", ExpressionKind.Cos: "cos", ExpressionKind.Tan: "tan",
              ExpressionKind.Asin: "asin", ExpressionKind.Acos: "acos",
              ExpressionKind.Atan: "atan", ExpressionKind.Sinh: "sinh",
              ExpressionKind.Cosh: "cosh", ExpressionKind.Tanh: "tanh",
              ExpressionKind.Exp: "exp", ExpressionKind.Log: "log",
              ExpressionKind.Sqrt: "sqrt", ExpressionKind.Abs: "fabs",
              ExpressionKind.Ceil: "ceil", ExpressionKind.Floor: "floor"}
    _BINARY = {ExpressionKind.Atan2: "atan2", ExpressionKind.Min: "fmin",
               ExpressionKind.Max: "fmax"}

    def __init__(self, variables: dict):
        import casadi as ca
        self.ca = ca
        self.variables = variables
        self.values: list[float] = []
        self._symbols: list = []
        self.key: list = []

    @property
    def constants(self):
        return self.ca.vertcat(*self._symbols) if self._symbols else self.ca.SX(0, 1)

    def constant(self, value: float):
        s = self.ca.SX.sym(f"c{len(self._symbols)}")
        self._symbols.append(s)
        self.values.append(float(value))
        self.key.append("c")
        return s

    def __call__(self, e):
        if not isinstance(e, Expression):
            return self.constant(float(e))
        return self._walk(e)

    def _walk(self, e: Expression):
        ca = self.ca
        kind = e.get_kind()
        _, args = e.Unapply()
        key = self.key
        if kind == ExpressionKind.Constant:
            return self.constant(args[0])
        if kind == ExpressionKind.Var:
            key.append(("v", args[0].get_id()))
            try:
                return self.variables[args[0].get_id()]
            except KeyError:
                raise UnsupportedBinding(f"expression uses variable {args[0]} that is not a "
                                         "decision variable of the program") from None
        key.append((kind.name, len(args)))
        if kind == ExpressionKind.Add:
            out = self(args[0])
            for a in args[1:]:
                out = out + self(a)
            return out
        if kind == ExpressionKind.Mul:
            out = self(args[0])
            for a in args[1:]:
                out = out * self(a)
            return out
        if kind == ExpressionKind.Div:
            return self(args[0]) / self(args[1])
        if kind == ExpressionKind.Pow:
            base, exponent = args
            if exponent.get_kind() == ExpressionKind.Constant:
                p = float(exponent.Evaluate())
                key.append(("exp", p))
                b = self(base)
                if p == 2.0:
                    return b * b
                if p == int(p):
                    return ca.constpow(b, int(p))
                return ca.power(b, p)
            return ca.power(self(base), self(exponent))
        if kind in self._UNARY:
            return getattr(ca, self._UNARY[kind])(self(args[0]))
        if kind in self._BINARY:
            return getattr(ca, self._BINARY[kind])(self(args[0]), self(args[1]))
        raise UnsupportedBinding(f"expression node {kind.name} is not supported by the "
                                 f"exact-Hessian backend (in {str(e)[:80]})")


def _symbolic(binding):
    """The binding's evaluator evaluated on its symbolic variables (Expressions), or None
    where the evaluator has no symbolic form (Drake's dynamic constraints, for one)."""
    try:
        out = binding.evaluator().Eval(binding.variables())
    except (RuntimeError, TypeError):
        return None
    return [e if isinstance(e, Expression) else Expression(e) for e in np.atleast_1d(out)]


def symbolic_dynamics(system, context):
    """The plant's xdot = f(x, u) traced to Drake Expressions (``ToSymbolic()``), with the
    context's time and parameters, like Drake's dynamic constraints.

    Returns ``(x_vars, u_vars, xdot_expressions)``.
    """
    sym = system.ToSymbolic()
    ctx = sym.CreateDefaultContext()
    ctx.SetTimeStateAndParametersFrom(context)
    n = context.num_continuous_states()
    x = MakeVectorContinuousVariable(n, "x")
    ctx.SetContinuousState([Expression(v) for v in x])
    u = MakeVectorContinuousVariable(0, "u")
    if sym.num_input_ports() > 0:
        port = sym.get_input_port(0)
        u = MakeVectorContinuousVariable(port.size(), "u")
        port.FixValue(ctx, [Expression(v) for v in u])
    xdot = sym.EvalTimeDerivatives(ctx).CopyToVector()
    return x, u, xdot


@dataclass(frozen=True)
class Dynamics:
    """How a transcription's dynamic constraints are rebuilt: ``kind`` is "collocation"
    (DirectCollocation) or "euler" (DirectTranscription of a continuous plant with a fixed
    ``time_step`` [s]); ``system`` and ``context`` are what the transcription was given."""

    kind: str
    system: object
    context: object
    time_step: float | None = None

    @staticmethod
    def of(trajectory_program, system, context) -> "Dynamics":
        """The dynamics of a ``DirectCollocation`` or ``DirectTranscription``."""
        from pydrake.planning import DirectCollocation
        if isinstance(trajectory_program, DirectCollocation):
            return Dynamics("collocation", system, context)
        return Dynamics("euler", system, context,
                        float(trajectory_program.fixed_time_step()))


@dataclass
class Template:
    """Expression constraints made from one template: the same ``expressions`` in other
    decision variables (for ``variables``) and other numbers (for ``parameters``).  The
    exact-Hessian backend walks the template once instead of every binding (a 101-knot
    program of such constraints built in 22 s, walked one by one); Drake's solvers see
    ordinary ExpressionConstraints."""

    variables: tuple  # Drake Variables: the decision-variable slots
    parameters: tuple  # Drake Variables standing for each instance's numbers
    expressions: tuple  # Expressions in variables and parameters
    instances: dict = field(default_factory=dict)  # id(evaluator) -> (variables, values)
    bindings: list = field(default_factory=list)  # keeps the evaluators (and ids) alive

    def add(self, prog, variables, values, lb, ub):
        """Add the instance lb <= expressions(variables, values) <= ub to ``prog``."""
        from pydrake.solvers import ExpressionConstraint
        subs = {tv: Expression(iv) for tv, iv in zip(self.variables, variables)}
        subs.update({tp: Expression(float(val)) for tp, val in zip(self.parameters, values)})
        exprs = np.array([e.Substitute(subs) for e in self.expressions])
        constraint = ExpressionConstraint(exprs, np.atleast_1d(lb), np.atleast_1d(ub))
        binding = prog.AddConstraint(constraint, constraint.vars())
        self.instances[id(binding.evaluator())] = (tuple(variables), tuple(map(float, values)))
        self.bindings.append(binding)
        return binding


# -- the translation ------------------------------------------------------------------------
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
    mapped over the group; each member has its own variable indices and constants."""

    def __init__(self, function, n_out: int):
        self.function = function
        self.n_out = n_out
        self.indices: list = []
        self.values: list = []

    def build(self, X, P):
        """Values (binding by binding, ``n_out`` rows each) and exact derivative entries:
        ``jac`` (local rows, cols, values) and ``hess(lam)`` (rows, cols, values) of
        sum_k lam_k' F_k, upper triangle; derivatives of one member are taken symbolically
        once and ``map``-ped over the group."""
        import casadi as ca
        K, F = len(self.indices), self.function
        idx = np.array(self.indices, int)  # (K, n_vars)
        nv, nc = idx.shape[1], len(self.values[0])
        W = ca.reshape(_take(X, idx.ravel()), nv, K)
        C = ca.reshape(P, nc, K) if nc else ca.MX(0, K)
        w, c, lam = ca.SX.sym("w", nv), ca.SX.sym("c", nc), ca.SX.sym("lam", self.n_out)
        y = F(w, c)
        Jf = ca.Function("block_jac", [w, c], [ca.jacobian(y, w)])
        Hf = ca.Function("block_hess", [w, c, lam], [ca.hessian(ca.dot(lam, y), w)[0]])

        def mapped(f):
            return f.map(K) if K > 1 else f

        values = ca.vec(mapped(F)(W, C))
        sj = Jf.sparsity_out(0)
        jr, jc = np.array(sj.get_triplet(), dtype=int).reshape(2, -1)
        jac = ((np.arange(K)[:, None] * self.n_out + jr[None, :]).ravel(),
               idx[:, jc].ravel(), _take(mapped(Jf)(W, C), np.arange(len(jr) * K)))
        sh = Hf.sparsity_out(0)
        hr, hc = np.array(sh.get_triplet(), dtype=int).reshape(2, -1)
        gr, gc = idx[:, hr].ravel(), idx[:, hc].ravel()
        keep = np.nonzero(gr <= gc)[0]

        def hess(lam_values):
            """lam_values: MX (n_out x K) of multipliers."""
            return gr[keep], gc[keep], _take(mapped(Hf)(W, C, lam_values), keep)

        return values, jac, hess


class _Translation:
    """One program, translated: the structure key and the numbers of this instance."""

    def __init__(self, prog: MathematicalProgram, dynamics: Dynamics | None,
                 templates=()):
        self.prog = prog
        self.n = prog.num_vars()
        self.lbx = np.full(self.n, -np.inf)
        self.ubx = np.full(self.n, np.inf)
        self.box_owner: dict = {}  # binding key -> (indices, lb, ub)
        self.cost_rows = _Rows()
        self.con_rows = _Rows()
        self.con_row_lb, self.con_row_ub = [], []
        self.cost_groups: "OrderedDict[tuple, _Group]" = OrderedDict()
        self.con_groups: "OrderedDict[tuple, _Group]" = OrderedDict()
        self.con_group_lb: dict = {}
        self.con_group_ub: dict = {}
        self.where: dict = {}  # binding key -> ("rows", first, k) | ("group", key, member, k)
        self.keep = []  # evaluators referenced by key (their Python identity must live)
        self.dynamics = dynamics
        self._dyn_group_key = None
        self._templates = {i: (t, inst) for t in templates for i, inst in t.instances.items()}
        self._template_functions: dict = {}  # id(template) -> group key
        self._template_values: dict = {}  # group key -> the template's own constants
        for b in prog.GetAllCosts():
            self._cost(b)
        for b in prog.GetAllConstraints():
            self._constraint(b)
        self.cost_rows.finish()
        self.con_rows.finish()

    # keys --------------------------------------------------------------------------------
    def _binding_key(self, b, idx):
        e = b.evaluator()
        self.keep.append(e)
        return (id(e), tuple(int(i) for i in idx))

    def _indices(self, b):
        return np.asarray(self.prog.FindDecisionVariableIndices(b.variables()), int)

    # costs -------------------------------------------------------------------------------
    def _cost(self, b):
        e = b.evaluator()
        name = type(e).__name__
        idx = self._indices(b)
        if name == "LinearCost":
            self.cost_rows.add(idx, e.a()[None, :], const=e.b())
        elif name == "QuadraticCost":
            self.cost_rows.add(idx, e.b()[None, :], const=e.c(), Q=e.Q())
        elif name == "ExpressionCost":
            self._expression_group(self.cost_groups, idx, b.variables(), [e.expression()],
                                   None, None, b)
        else:  # e.g. Drake's PolynomialCost (a running cost of degree > 2): if it can
            expressions = _symbolic(b)  # evaluate itself symbolically, walk that
            if expressions is None:
                raise UnsupportedBinding(
                    f"the exact-Hessian backend cannot translate a {name} cost "
                    f"({e.get_description() or 'no description'}): it has no symbolic form; "
                    "use --solver drake-ipopt")
            self._expression_group(self.cost_groups, idx, b.variables(), expressions,
                                   None, None, b)

    # constraints -------------------------------------------------------------------------
    def _constraint(self, b):
        e = b.evaluator()
        name = type(e).__name__
        idx = self._indices(b)
        lb, ub = np.asarray(e.lower_bound(), float), np.asarray(e.upper_bound(), float)
        if name == "BoundingBoxConstraint":
            np.maximum.at(self.lbx, idx, lb)
            np.minimum.at(self.ubx, idx, ub)
            self.box_owner[self._binding_key(b, idx)] = (idx, lb, ub)
            return
        if name in ("LinearConstraint", "LinearEqualityConstraint"):
            first = self.con_rows.add(idx, e.GetDenseA())
        elif name == "QuadraticConstraint":
            first = self.con_rows.add(idx, e.b()[None, :], Q=e.Q())
        elif name == "ExpressionConstraint" and id(e) in self._templates:
            self._template_instance(b, lb, ub)
            return
        elif name == "ExpressionConstraint":
            self._expression_group(self.con_groups, idx, b.variables(), e.expressions(),
                                   lb, ub, b)
            return
        elif name == "DirectCollocationConstraint":
            self._dynamic(b, idx, name, lb, ub)
            return
        else:
            expressions = _symbolic(b)
            if expressions is not None:
                self._expression_group(self.con_groups, idx, b.variables(), expressions,
                                       lb, ub, b)
            elif (name == "Constraint" and self.dynamics is not None
                  and self.dynamics.kind == "euler"):
                self._dynamic(b, idx, "DirectTranscription dynamic constraint", lb, ub)
            else:
                raise UnsupportedBinding(
                    f"the exact-Hessian backend cannot translate a {name} constraint "
                    f"({e.get_description() or 'no description'}): it has no symbolic form; "
                    "use --solver drake-ipopt")
            return
        self.con_row_lb.append(lb)
        self.con_row_ub.append(ub)
        self.where[self._binding_key(b, idx)] = ("rows", first, len(lb))

    def _expression_group(self, groups, idx, variables, expressions, lb, ub, b):
        import casadi as ca
        local = [ca.SX.sym(f"v{i}") for i in range(len(variables))]
        walker = _Walker({v.get_id(): s for v, s in zip(variables, local)})
        outs = [walker(ex) for ex in expressions]
        # The structure: the expression shape with variables by position in the binding.
        pos = {v.get_id(): i for i, v in enumerate(variables)}
        key = (len(variables), len(outs),
               tuple(("v", pos[t[1]]) if isinstance(t, tuple) and t[0] == "v" else t
                     for t in walker.key))
        group = groups.get(key)
        if group is None:
            F = ca.Function("expr", [ca.vertcat(*local), walker.constants], [ca.vertcat(*outs)])
            group = groups[key] = _Group(F, len(outs))
            if lb is not None:
                self.con_group_lb[key], self.con_group_ub[key] = [], []
        member = len(group.indices)
        group.indices.append(idx)
        group.values.append(walker.values)
        if lb is not None:
            self.con_group_lb[key].append(lb)
            self.con_group_ub[key].append(ub)
            self.where[self._binding_key(b, idx)] = ("group", key, member, len(outs))

    def _template_instance(self, b, lb, ub):
        """A binding made from a :class:`Template`: its function is built once."""
        import casadi as ca
        template, (variables, values) = self._templates[id(b.evaluator())]
        key = self._template_functions.get(id(template))
        if key is None:
            local = [ca.SX.sym(f"v{i}") for i in range(len(template.variables))]
            params = [ca.SX.sym(f"q{i}") for i in range(len(template.parameters))]
            walker = _Walker({v.get_id(): s for v, s in zip(template.variables, local)}
                             | {v.get_id(): s for v, s in zip(template.parameters, params)})
            outs = [walker(ex) for ex in template.expressions]
            F = ca.Function("template", [ca.vertcat(*local),
                                         ca.vertcat(walker.constants, *params)],
                            [ca.vertcat(*outs)])
            pos = {v.get_id(): ("v", i) for i, v in enumerate(template.variables)}
            pos.update({v.get_id(): ("q", i) for i, v in enumerate(template.parameters)})
            key = ("template", tuple(pos.get(t[1], t) if isinstance(t, tuple) and t[0] == "v"
                                     else t for t in walker.key))
            self._template_functions[id(template)] = key
            self._template_values[key] = walker.values
            self.con_groups[key] = _Group(F, len(outs))
            self.con_group_lb[key], self.con_group_ub[key] = [], []
        group = self.con_groups[key]
        idx = np.asarray(self.prog.FindDecisionVariableIndices(list(variables)), int)
        member = len(group.indices)
        group.indices.append(idx)
        group.values.append(list(self._template_values[key]) + list(values))
        self.con_group_lb[key].append(lb)
        self.con_group_ub[key].append(ub)
        self.where[self._binding_key(b, self._indices(b))] = ("group", key, member, len(lb))

    def _dynamic(self, b, idx, name, lb, ub):
        d = self.dynamics
        if d is None:
            raise UnsupportedBinding(
                f"the program has a {name} binding; the exact-Hessian backend needs the "
                "plant to rebuild it (pass dynamics=Dynamics.of(...))")
        if name == "DirectCollocationConstraint" and d.kind != "collocation":
            raise UnsupportedBinding("DirectCollocationConstraint with euler dynamics")
        if self._dyn_group_key is None:
            self._dyn_group_key, self._dyn_group, self._dyn_values = self._defect_function(d)
        expected = self._dyn_group.function.size1_in(0)
        if len(idx) != expected:
            raise UnsupportedBinding(
                f"a {name} binding over {len(idx)} variables does not match the plant's "
                f"dynamic constraint ({expected} variables)")
        key = self._dyn_group_key
        group = self.con_groups.setdefault(key, self._dyn_group)
        if key not in self.con_group_lb:
            self.con_group_lb[key], self.con_group_ub[key] = [], []
        member = len(group.indices)
        group.indices.append(idx)
        group.values.append(self._dyn_values)
        self.con_group_lb[key].append(lb)
        self.con_group_ub[key].append(ub)
        self.where[self._binding_key(b, idx)] = ("group", key, member, len(lb))

    def _defect_function(self, d: Dynamics):
        """One interval's defect as an SX function of the binding's variables, exactly
        Drake's formula (see the module docstring)."""
        import casadi as ca
        xv, uv, xdot = symbolic_dynamics(d.system, d.context)
        n, m = len(xv), len(uv)
        xs, us = ca.SX.sym("x", n), ca.SX.sym("u", m)
        walker = _Walker({v.get_id(): xs[i] for i, v in enumerate(xv)}
                         | {v.get_id(): us[i] for i, v in enumerate(uv)})
        fx = ca.vertcat(*[walker(ex) for ex in xdot])
        pos = {v.get_id(): ("x", i) for i, v in enumerate(xv)}
        pos.update({v.get_id(): ("u", i) for i, v in enumerate(uv)})
        key_f = tuple(("v", pos[t[1]]) if isinstance(t, tuple) and t[0] == "v" else t
                      for t in walker.key)
        values = list(walker.values)
        if d.kind == "collocation":
            f = ca.Function("f", [xs, us, walker.constants], [fx])
            h = ca.SX.sym("h")
            x0, x1 = ca.SX.sym("x0", n), ca.SX.sym("x1", n)
            u0, u1 = ca.SX.sym("u0", m), ca.SX.sym("u1", m)
            c = walker.constants
            xdot0, xdot1 = f(x0, u0, c), f(x1, u1, c)
            xcol = 0.5 * (x0 + x1) + h / 8 * (xdot0 - xdot1)
            xdotcol = -1.5 * (x0 - x1) / h - 0.25 * (xdot0 + xdot1)
            defect = xdotcol - f(xcol, 0.5 * (u0 + u1), c)
            args = ca.vertcat(h, x0, x1, u0, u1)  # Drake's binding order
        else:
            # DirectTranscription, continuous plant: next - (x + h f(x, u)), h fixed.
            step = walker.constant(d.time_step)
            values = list(walker.values)
            c = walker.constants
            u, x0, x1 = ca.SX.sym("u", m), ca.SX.sym("x0", n), ca.SX.sym("x1", n)
            f = ca.Function("f", [xs, us, c], [fx])
            defect = x1 - (x0 + step * f(x0, u, c))
            args = ca.vertcat(u, x0, x1)  # Drake's binding order
        F = ca.Function("defect", [args, c], [defect])
        return ("dynamics", d.kind, n, m, key_f), _Group(F, n), values

    # assembling --------------------------------------------------------------------------
    def parameters(self) -> np.ndarray:
        parts = [self.cost_rows.values, self.con_rows.values]
        for g in list(self.cost_groups.values()) + list(self.con_groups.values()):
            parts.append(np.asarray(g.values, float).ravel())
        return np.concatenate(parts) if parts else np.zeros(0)

    def g_bounds(self):
        lb = self.con_row_lb + [np.concatenate(self.con_group_lb[k]) for k in self.con_groups]
        ub = self.con_row_ub + [np.concatenate(self.con_group_ub[k]) for k in self.con_groups]
        def cat(parts):
            return np.concatenate(parts) if parts else np.zeros(0)

        return cat(lb), cat(ub)

    def structure_key(self) -> tuple:
        groups = tuple((k, len(g.indices), np.asarray(g.indices, int).tobytes())
                       for k, g in self.cost_groups.items())
        cgroups = tuple((k, len(g.indices), np.asarray(g.indices, int).tobytes())
                        for k, g in self.con_groups.items())
        return (self.n, self.cost_rows.key, self.con_rows.key, groups, cgroups)

    def build_nlp(self):
        """The CasADi NLP (x, p, f, g) of this structure and its exact derivatives as the
        functions ``grad_f``, ``jac_g`` and ``hess_lag`` that nlpsol takes (built block by
        block, so their size does not grow with the number of intervals)."""
        import casadi as ca
        n = self.n
        X = ca.MX.sym("x", n)
        P = ca.MX.sym("p", int(len(self.parameters())))
        lam_f = ca.MX.sym("lam_f")
        offset = 0

        def take(k):
            nonlocal offset
            part = P[offset:offset + k]
            offset += k
            return part

        def rows_params(r):
            return len(r.lin_rows) + len(r.quad_rows) + r.m

        # The objective: cost rows and cost groups, each summed.
        # Parameters in the order of parameters(): cost rows, constraint rows, groups.
        f_rows, f_jac, f_hess = self.cost_rows.build(X, take(rows_params(self.cost_rows)))
        g_rows, g_jac, g_hess = self.con_rows.build(X, take(rows_params(self.con_rows)))
        f = ca.sum1(f_rows)
        grad = [(f_jac[1], np.zeros(len(f_jac[1]), int), f_jac[2])]
        hess = [f_hess(ca.repmat(lam_f, max(self.cost_rows.m, 1), 1))]
        cost_blocks = []
        for g in self.cost_groups.values():
            values, jac, h = g.build(X, take(len(g.indices) * len(g.values[0])))
            f = f + ca.sum1(values)
            grad.append((jac[1], np.zeros(len(jac[1]), int), jac[2]))
            hess.append(h(ca.repmat(lam_f, g.n_out, len(g.indices))))
            cost_blocks.append(g)
        # The constraints: rows first, then the groups (expressions, dynamics).
        g_parts, jac_parts = [g_rows], [g_jac]
        at = self.con_rows.m
        ng = at + sum(len(g.indices) * g.n_out for g in self.con_groups.values())
        lam_g = ca.MX.sym("lam_g", ng)
        hess.append(g_hess(lam_g[:at]))
        for g in self.con_groups.values():
            values, jac, h = g.build(X, take(len(g.indices) * len(g.values[0])))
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

    def g_offsets(self) -> dict:
        offsets, at = {}, self.con_rows.m
        for k, g in self.con_groups.items():
            offsets[k] = at
            at += len(g.indices) * g.n_out
        return offsets

    def duals(self, lam_g, lam_x):
        """GetDualSolution(binding) from IPOPT's multipliers: Drake's dual is
        d(cost)/d(bound) = -lambda for CasADi's Lagrangian f + lambda' g."""
        offsets = self.g_offsets()
        lam_g, lam_x = np.asarray(lam_g).ravel(), np.asarray(lam_x).ravel()

        def lookup(binding):
            idx = self._indices(binding)
            key = (id(binding.evaluator()), tuple(int(i) for i in idx))
            if key in self.box_owner:
                # A variable bounded by several boxes: the tightest bound owns the multiplier.
                _, lb, ub = self.box_owner[key]
                owns = np.where(lam_x[idx] < 0, lb >= self.lbx[idx], ub <= self.ubx[idx])
                return np.where(owns, -lam_x[idx], 0.0)
            w = self.where.get(key)
            if w is None:
                raise KeyError(f"binding {binding} is not part of the solved program")
            if w[0] == "rows":
                return -lam_g[w[1]:w[1] + w[2]]
            _, gkey, member, k = w
            start = offsets[gkey] + member * k
            return -lam_g[start:start + k]

        return lookup


# -- solving --------------------------------------------------------------------------------
_CACHE: "OrderedDict[tuple, object]" = OrderedDict()
_CACHE_SIZE = 16

_STATUS = {
    "Solve_Succeeded": SolutionResult.kSolutionFound,
    "Solved_To_Acceptable_Level": SolutionResult.kSolutionFound,
    "Infeasible_Problem_Detected": SolutionResult.kInfeasibleConstraints,
    "Maximum_Iterations_Exceeded": SolutionResult.kIterationLimit,
    "Maximum_WallTime_Exceeded": SolutionResult.kIterationLimit,
    "Maximum_CpuTime_Exceeded": SolutionResult.kIterationLimit,
    "Diverging_Iterates": SolutionResult.kUnbounded,
}


def _ipopt_options(s: SolverSettings) -> dict:
    o = {"ipopt.tol": s.tol, "ipopt.constr_viol_tol": s.constr_viol_tol,
         "ipopt.max_iter": int(s.max_iterations), "ipopt.print_level": int(s.print_level),
         "ipopt.mu_strategy": s.mu_strategy, "ipopt.linear_solver": "mumps",
         "ipopt.sb": "yes", "print_time": False}
    if not s.acceptable:
        o["ipopt.acceptable_iter"] = 0
    if s.mu_init is not None:
        o["ipopt.mu_init"] = s.mu_init
    if s.time_limit_s is not None:
        o["ipopt.max_wall_time"] = float(s.time_limit_s)
    for k, v in s.options:
        o[k if "." in k else "ipopt." + k] = v
    return o


def _drake_result(prog, x: np.ndarray, status, cost: float):
    """A real MathematicalProgramResult for ``prog`` holding ``x``: pydrake cannot register
    the decision variables of a fresh result, so a trivial program over the same variables
    (with the optimal cost as its constant) is solved and then given ``x``."""
    q = MathematicalProgram()
    variables = prog.decision_variables()
    q.AddDecisionVariables(variables)
    if len(variables):
        q.AddLinearCost(np.zeros(1), float(cost) if math.isfinite(cost) else 0.0,
                        variables[:1])
    r = Solve(q)
    r.set_x_val(np.asarray(x, float))
    r.set_solution_result(status)
    return r


STOP = threading.Event()  # set (e.g. by Ctrl-C in the CLI): running solves stop soon


def request_stop() -> None:
    """Ask every running exact-Hessian solve to stop after its current iteration (it keeps
    its last iterate and reports ``interrupted``)."""
    STOP.set()


def _iteration_callback(nx: int, ng: int, np_: int, box: list):
    """A CasADi iteration callback calling ``box[0](x, f, g)`` every IPOPT iteration; a
    True return stops the solve (IPOPT's User_Requested_Stop)."""
    import casadi as ca

    class Callback(ca.Callback):
        def __init__(self):
            ca.Callback.__init__(self)
            self.construct("drake_energy_iteration", {})

        def get_n_in(self):
            return ca.nlpsol_n_out()

        def get_n_out(self):
            return 1

        def get_name_in(self, i):
            return ca.nlpsol_out(i)

        def get_name_out(self, i):
            return "ret"

        def get_sparsity_in(self, i):
            name = ca.nlpsol_out(i)
            sizes = dict(f=1, x=nx, lam_x=nx, g=ng, lam_g=ng, lam_p=np_)
            return ca.Sparsity.dense(sizes[name]) if name in sizes else ca.Sparsity(0, 0)

        def eval(self, arg):
            stop = box[0](arg[0], float(arg[1]), arg[2]) if box[0] else False
            return [1 if stop else 0]

    return Callback()


def solve_program(prog: MathematicalProgram, settings: SolverSettings | None = None, *,
                  dynamics: Dynamics | None = None, templates=(),
                  initial_guess: np.ndarray | None = None) -> ProgramResult:
    """Solve ``prog`` as ``settings`` say (default: IPOPT with an exact Hessian)."""
    s = settings or SolverSettings()
    x0 = prog.GetInitialGuess(prog.decision_variables()) if initial_guess is None \
        else np.asarray(initial_guess, float)
    x0 = np.where(np.isfinite(x0), x0, 0.0)
    if s.solver != "ipopt":
        return _solve_with_drake(prog, s, x0)
    import casadi as ca
    start = time.perf_counter()
    tr = _Translation(prog, dynamics, templates)
    key = (tr.structure_key(), tuple(sorted(_ipopt_options(s).items())))
    cached = key in _CACHE
    if cached:
        solver, box = _CACHE[key]
        _CACHE.move_to_end(key)
    else:
        nlp, derivatives = tr.build_nlp()
        opts = dict(_ipopt_options(s), **derivatives)
        box = [None]
        callback = _iteration_callback(tr.n, nlp["g"].size1(), nlp["p"].size1(), box)
        opts["iteration_callback"] = callback
        box.append(callback)  # keep it alive with the solver
        solver = ca.nlpsol("drake_program", "ipopt", nlp, opts)
        _CACHE[key] = (solver, box)
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
    lbg, ubg = tr.g_bounds()
    box[0] = _watcher(s.callback, lbg, ubg)
    p = tr.parameters()
    build_seconds = time.perf_counter() - start
    t0 = time.perf_counter()
    sol = solver(x0=np.clip(x0, tr.lbx, tr.ubx), p=p, lbx=tr.lbx, ubx=tr.ubx, lbg=lbg,
                 ubg=ubg)
    seconds = time.perf_counter() - t0
    stats = solver.stats()
    text = stats.get("return_status", "unknown")
    status = _STATUS.get(text, SolutionResult.kSolverSpecificError)
    if text == "Solved_To_Acceptable_Level" and not s.acceptable:
        status = SolutionResult.kSolverSpecificError
    if text == "User_Requested_Stop":
        text = "interrupted: " + text
    # IPOPT relaxes bounds by bound_relax_factor (1e-8 relative); what it returns is put
    # back inside the program's bounds, as Drake's bounding boxes state them.
    x = np.clip(np.asarray(sol["x"]).ravel(), tr.lbx, tr.ubx)
    cost = float(sol["f"])
    result = _drake_result(prog, x, status, cost)
    return ProgramResult(result, solver="ipopt", status=f"{status.name} ({text})",
                         iterations=int(stats.get("iter_count", 0)), seconds=seconds,
                         cost=cost, duals=tr.duals(sol["lam_g"], sol["lam_x"]),
                         build_seconds=build_seconds, cached=cached)


def _watcher(progress, lbg, ubg):
    """The per-iteration function: stop when asked (``STOP``), report progress (iteration,
    objective, largest constraint violation, elapsed time) to ``progress(stats)``, which may
    also return True to stop."""
    start = time.perf_counter()
    count = [0]
    lbg, ubg = np.asarray(lbg, float), np.asarray(ubg, float)

    def watch(x, f, g):
        count[0] += 1
        if STOP.is_set():
            return True
        if progress is None:
            return False
        g = np.asarray(g).ravel()
        violation = float(np.max(np.maximum(lbg - g, 0.0) + np.maximum(g - ubg, 0.0),
                                 initial=0.0))
        return bool(progress(dict(iteration=count[0], objective=f,
                                  constraint_violation=violation,
                                  elapsed_s=time.perf_counter() - start)))

    return watch


def _solve_with_drake(prog, s: SolverSettings, x0) -> ProgramResult:
    """Drake's own IpoptSolver (limited-memory Hessian, SPRAL) or SnoptSolver."""
    import os
    import re
    import tempfile
    opts = SolverOptions()
    log = None
    if s.solver == "drake-ipopt":
        solver = IpoptSolver()
        sid = solver.solver_id()
        # The limited-memory tuning this package used before it had exact second
        # derivatives (measured then: without it Drake's IPOPT needed thousands of
        # iterations): 50 pairs, a monotone barrier from a small mu for the near-feasible
        # flatness guess, and an acceptable-point stop on a stalled objective.
        pairs = [("tol", max(s.tol, 1e-6)), ("constr_viol_tol", s.constr_viol_tol),
                 ("max_iter", int(s.max_iterations)), ("print_level", int(s.print_level)),
                 ("limited_memory_max_history", 50), ("mu_strategy", "monotone"),
                 ("mu_init", 1e-8 if s.mu_init is None else s.mu_init),
                 ("acceptable_tol", 1e-2), ("acceptable_iter", 5),
                 ("acceptable_constr_viol_tol", s.constr_viol_tol * 100),
                 ("acceptable_obj_change_tol", 1e-7)]
        if s.time_limit_s is not None:
            pairs.append(("max_wall_time", float(s.time_limit_s)))
        for k, val in pairs:
            opts.SetOption(sid, k, val)
        fd, log = tempfile.mkstemp(suffix=".ipopt.txt")
        os.close(fd)
        opts.SetOption(sid, "output_file", log)
        opts.SetOption(sid, "file_print_level", 3)
    else:
        solver = SnoptSolver()
        sid = solver.solver_id()
        if not solver.available() or not solver.enabled():
            raise InputError("SNOPT is not available in this Drake build; use --solver ipopt")
        opts.SetOption(sid, "Major iterations limit", int(s.max_iterations))
        opts.SetOption(sid, "Major optimality tolerance", max(s.tol, 1e-10))
    for k, val in s.options:
        opts.SetOption(sid, k, val)
    start = time.perf_counter()
    result = solver.Solve(prog, x0, opts)
    seconds = time.perf_counter() - start
    iterations = None
    if log is not None:
        text = open(log).read()
        os.unlink(log)
        found = re.findall(r"Number of Iterations\.+:\s*(\d+)", text)
        iterations = int(found[-1]) if found else None
    return ProgramResult(result, solver=s.solver, status=_drake_status(result),
                         iterations=iterations, seconds=seconds)


def _drake_status(result) -> str:
    name = result.get_solution_result().name
    try:
        details = result.get_solver_details()
        if hasattr(details, "ConvertStatusToString"):
            return f"{name} ({details.ConvertStatusToString()})"
        if hasattr(details, "info"):
            return f"{name} (SNOPT info {details.info})"
    except Exception:  # noqa: BLE001 - details are informative only
        pass
    return name


def translated_values(prog: MathematicalProgram, x: np.ndarray, *,
                      dynamics: Dynamics | None = None, templates=()) -> list:
    """Each constraint binding's value at ``x`` as the exact-Hessian backend computes it,
    beside Drake's own ``Eval`` of the binding: a list of (binding, ours, drake's).

    Bounding boxes are variable bounds in the backend (their value is x itself).  For tests
    and debugging: every rebuilt constraint must equal Drake's to round-off.
    """
    import casadi as ca
    tr = _Translation(prog, dynamics, templates)
    nlp, _ = tr.build_nlp()
    g = ca.Function("g", [nlp["x"], nlp["p"]], [nlp["g"]])
    values = np.asarray(g(np.asarray(x, float), tr.parameters())).ravel()
    offsets = tr.g_offsets()
    out = []
    for b in prog.GetAllConstraints():
        idx = tr._indices(b)
        key = (id(b.evaluator()), tuple(int(i) for i in idx))
        if key in tr.box_owner:
            continue
        w = tr.where[key]
        if w[0] == "rows":
            ours = values[w[1]:w[1] + w[2]]
        else:
            _, gkey, member, k = w
            start = offsets[gkey] + member * k
            ours = values[start:start + k]
        out.append((b, ours, np.asarray(b.evaluator().Eval(np.asarray(x)[idx]), float)))
    return out


def translated_cost(prog: MathematicalProgram, x: np.ndarray, *,
                    dynamics: Dynamics | None = None, templates=()) -> tuple[float, float]:
    """The objective at ``x`` as the backend computes it, and as Drake's costs sum it."""
    import casadi as ca
    tr = _Translation(prog, dynamics, templates)
    nlp, _ = tr.build_nlp()
    f = ca.Function("f", [nlp["x"], nlp["p"]], [nlp["f"]])
    drakes = sum(float(np.sum(prog.EvalBinding(b, np.asarray(x, float))))
                 for b in prog.GetAllCosts())
    return float(f(np.asarray(x, float), tr.parameters())), drakes


def clear_cache() -> None:
    """Forget the built solvers (the next solve of every structure builds again)."""
    _CACHE.clear()
