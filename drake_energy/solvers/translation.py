"""A Drake ``MathematicalProgram``, translated binding by binding into the pieces of a CasADi
NLP with exact second derivatives.

Drake's ``IpoptSolver`` build has no exact Hessian (limited-memory quasi-Newton only).  This
backend translates the program that ``DirectCollocation`` / ``DirectTranscription`` built
into a CasADi NLP and solves it with the IPOPT (MUMPS) bundled in the ``casadi`` wheel,
exact Hessian of the Lagrangian included:

* bounding boxes -> variable bounds; linear (in)equalities, linear and quadratic costs and
  quadratic constraints -> sparse vectorised rows;
* expression costs and constraints -> Drake's ``Expression`` tree walked with ``Unapply()``;
  bindings of one shape share one CasADi function, ``map``-ped over them;
* the dynamic constraints, rebuilt from the plant's own symbolic dynamics (``ToSymbolic()``)
  with Drake's formulas: the Hermite-Simpson defect of ``DirectCollocationConstraint``
  (direct_collocation.cc), its rows times ``Dynamics.row_scale`` (values and multipliers
  given back in Drake's units), and the explicit-Euler defect of ``DirectTranscription``'s
  constraint, one function ``map``-ped over the intervals.

Any other binding type is refused with its name (:class:`UnsupportedBinding`); nothing is
dropped.  Every numeric constant (bounds, matrix entries, the constants inside expressions
and the dynamics: mass, inertia, c1..c9, goal, budget, time step) is a *parameter* of the
CasADi graph, so programs of the same structure (vehicle model, knots, problem type) reuse
one built solver: a sweep pays the build once per process.
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np
from pydrake.solvers import MathematicalProgram

from .blocks import _Group, _Rows, assemble_nlp
from ..models.symbolic import Walker
from .expressions import Dynamics, _symbolic, defect_function, template_function
from .result import UnsupportedBinding


class _Key:
    """A group's key (a walked structure: a long tuple) with its hash computed once: a
    program looks its groups up once per binding."""

    __slots__ = ("key", "_hash")

    def __init__(self, key: tuple):
        self.key, self._hash = key, hash(key)

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other) -> bool:
        return self is other or (isinstance(other, _Key) and self._hash == other._hash
                                 and self.key == other.key)


class _DrakeUnits:
    """A translation's rows and multipliers back in Drake's units (its dynamic rows are
    scaled by ``Dynamics.row_scale``; ``_dyn``, ``_dyn_factors``, ``con_rows``,
    ``con_groups`` and the box owners are the translation's)."""

    def row_factors(self) -> np.ndarray:
        """Each row of g over the same row of Drake's constraints: 1, except the dynamic
        rows scaled by ``Dynamics.row_scale``."""
        offsets = self.g_offsets()
        factors = np.ones(self.con_rows.m + sum(
            len(g.indices) * g.n_out for g in self.con_groups.values()))
        if self._dyn_factors is not None and self._dyn[0] in self.con_groups:
            key = self._dyn[0]
            members = len(self.con_groups[key].indices)
            start = offsets[key]
            factors[start:start + members * len(self._dyn_factors)] = np.tile(
                self._dyn_factors, members)
        return factors

    def unscaled_rows(self, g) -> np.ndarray:
        """Values of g (or its bounds) in Drake's units: the scaled dynamic rows undone."""
        g = np.asarray(g, float).ravel()
        return g if self._dyn_factors is None else g / self.row_factors()

    def duals(self, lam_g, lam_x):
        """GetDualSolution(binding) from IPOPT's multipliers: Drake's dual is
        d(cost)/d(bound) = -lambda for CasADi's Lagrangian f + lambda' g (a row scaled by
        s has the multiplier lambda / s: multiplied back)."""
        offsets = self.g_offsets()
        lam_g, lam_x = np.asarray(lam_g).ravel(), np.asarray(lam_x).ravel()
        if self._dyn_factors is not None:
            lam_g = lam_g * self.row_factors()

        def lookup(binding):
            rows = self.rows(binding, offsets)
            if rows is not None:
                return -lam_g[rows]
            # A variable bounded by several boxes: the tightest bound owns the multiplier.
            idx, lb, ub = self.box_owner[self.key_of(binding)]
            owns = np.where(lam_x[idx] < 0, lb >= self.lbx[idx], ub <= self.ubx[idx])
            return np.where(owns, -lam_x[idx], 0.0)

        return lookup


class _Kept:
    """A translation kept for the next solve of its program (``ipopt.solve(kept=...)``):
    its parameters, row bounds and structure computed once, and its variable bounds read
    again from the program's bounding boxes (the only numbers ``Transcription.restart``
    changes)."""

    def parameters(self) -> np.ndarray:
        if getattr(self, "_parameters", None) is None:
            self._parameters = self._gather_parameters()
        return self._parameters

    def g_bounds(self):
        if getattr(self, "_g_bounds", None) is None:
            self._g_bounds = self._gather_g_bounds()
        return self._g_bounds

    def structure_key(self) -> tuple:
        if getattr(self, "_structure", None) is None:
            self._structure = self._structure_key()
        return self._structure

    def reread_boxes(self) -> None:
        """The variable bounds read again from the program's bounding boxes (set again in
        Drake since the translation: ``Transcription.restart``); every other number of the
        program must be the one translated."""
        lbs = [np.asarray(e.lower_bound(), float) for _, e, _ in self._boxes]
        ubs = [np.asarray(e.upper_bound(), float) for _, e, _ in self._boxes]
        self.lbx = np.full(self.n, -np.inf)
        self.ubx = np.full(self.n, np.inf)
        if self._boxes:
            idx = np.concatenate([i for _, _, i in self._boxes])
            np.maximum.at(self.lbx, idx, np.concatenate(lbs))
            np.minimum.at(self.ubx, idx, np.concatenate(ubs))
        for (key, _, idx), lb, ub in zip(self._boxes, lbs, ubs):
            self.box_owner[key] = (idx, lb, ub)


class _Translation(_Kept, _DrakeUnits):
    """One program, translated: the structure key and the numbers of this instance."""

    def __init__(self, prog: MathematicalProgram, dynamics: Dynamics | None,
                 templates=(), compiled: bool = False):
        self.prog = prog
        self.compiled = bool(compiled)  # every group's blocks compiled (solvers.compiled)
        self.n = prog.num_vars()
        self.lbx = np.full(self.n, -np.inf)
        self.ubx = np.full(self.n, np.inf)
        self.box_owner: dict = {}  # binding key -> (indices, lb, ub)
        self._boxes: list = []  # (binding key, evaluator, indices) of the bounding boxes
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
        self._dyn = None  # (group key, _Group) of the dynamic constraints
        self._dyn_factors = None  # their rows' factors (Dynamics.row_scale), per interval
        self._templates = {i: (t, inst) for t in templates for i, inst in t.instances.items()}
        self._template_functions: dict = {}  # id(template) -> its group's key
        for b in prog.GetAllCosts():
            self._cost(b)
        for b in prog.GetAllConstraints():
            self._constraint(b)
        self.cost_rows.finish()
        self.con_rows.finish()

    # keys --------------------------------------------------------------------------------
    def key_of(self, b, idx=None) -> tuple:
        """A binding's key: its evaluator's identity and its variables' indices."""
        idx = self._indices(b) if idx is None else idx
        return (id(b.evaluator()), tuple(np.asarray(idx).tolist()))

    def _binding_key(self, b, idx):
        self.keep.append(b.evaluator())
        return self.key_of(b, idx)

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
                raise _no_symbolic_form(name, "cost", e)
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
            key = self._binding_key(b, idx)
            self.box_owner[key] = (idx, lb, ub)
            self._boxes.append((key, e, idx))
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
                  and not self.dynamics.collocation):
                self._dynamic(b, idx, "DirectTranscription dynamic constraint", lb, ub)
            elif (name == "PyFunctionConstraint" and self.dynamics is not None
                  and self.dynamics.rk4):
                self._dynamic(b, idx, "RK4 step constraint", lb, ub)
            else:
                raise _no_symbolic_form(name, "constraint", e)
            return
        self.con_row_lb.append(lb)
        self.con_row_ub.append(ub)
        self.where[self._binding_key(b, idx)] = ("rows", first, len(lb))

    def _new_group(self, groups, key, group: _Group):
        group.compiled = group.compiled or self.compiled
        groups[key] = group
        if groups is self.con_groups:
            self.con_group_lb[key], self.con_group_ub[key] = [], []

    def _add_member(self, groups, key, idx, values, b, lb=None, ub=None, where_idx=None):
        """Binding ``b`` as the next member of group ``key`` (a constraint if ``lb``)."""
        group = groups[key]
        member = len(group.indices)
        group.indices.append(idx)
        group.values.append(values)
        if lb is not None:
            self.con_group_lb[key].append(lb)
            self.con_group_ub[key].append(ub)
            where_idx = idx if where_idx is None else where_idx
            self.where[self._binding_key(b, where_idx)] = ("group", key, member, len(lb))

    def _expression_group(self, groups, idx, variables, expressions, lb, ub, b):
        import casadi as ca
        local = [ca.SX.sym(f"v{i}") for i in range(len(variables))]
        walker = Walker({v.get_id(): s for v, s in zip(variables, local)})
        outs = [walker(ex) for ex in expressions]
        # The structure: the expression shape with variables by position in the binding.
        slots = {v.get_id(): ("v", i) for i, v in enumerate(variables)}
        key = (len(variables), len(outs), walker.structure(slots))
        if key not in groups:
            F = ca.Function("expr", [ca.vertcat(*local), walker.constants], [ca.vertcat(*outs)])
            self._new_group(groups, key, _Group(F, len(outs)))
        self._add_member(groups, key, idx, walker.values, b, lb, ub)

    def _template_instance(self, b, lb, ub):
        """A binding made from a :class:`Template`: its function is built once."""
        template, (kind, slots, values) = self._templates[id(b.evaluator())]
        bound = self._indices(b)
        if kind == "shared":  # an evaluator shared by instances of the same numbers
            idx = bound[list(slots)]
        else:
            idx = np.asarray(self.prog.FindDecisionVariableIndices(list(slots)), int)
        key = self._template_functions.get(id(template))
        if key is None:  # a group per template: its own constants shared by the members
            walked, F, own = template_function(template)
            key = _Key(("template", walked, sum(
                k.key[1] == walked for k in self._template_functions.values())))
            self._template_functions[id(template)] = key
            self._new_group(self.con_groups, key,
                            _Group(F, len(template.expressions), shared=own, cse=True))
        self._add_member(self.con_groups, key, idx, list(values), b, lb, ub,
                         where_idx=bound)

    def _dynamic(self, b, idx, name, lb, ub):
        d = self.dynamics
        if d is None:
            raise UnsupportedBinding(
                f"the program has a {name} binding; the exact-Hessian backend needs the "
                "plant to rebuild it (pass dynamics=Dynamics.of(...))")
        if name == "DirectCollocationConstraint" and not d.collocation:
            raise UnsupportedBinding("DirectCollocationConstraint with euler dynamics")
        if self._dyn is None:  # the plant's constants, shared by every interval
            key, F, values = defect_function(d)
            self._dyn = (_Key(key + (d.compiled,)),
                         _Group(F, F.size1_out(0), shared=values, compiled=d.compiled))
            if d.collocation:
                self._dyn_factors = d.row_factors(F.size1_out(0))
        key, group = self._dyn
        expected = group.function.size1_in(0)
        if len(idx) != expected:
            raise UnsupportedBinding(
                f"a {name} binding over {len(idx)} variables does not match the plant's "
                f"dynamic constraint ({expected} variables)")
        if key not in self.con_groups:
            self._new_group(self.con_groups, key, group)
        self._add_member(self.con_groups, key, idx, [], b, lb, ub)

    # assembling --------------------------------------------------------------------------
    def _gather_parameters(self) -> np.ndarray:
        parts = [self.cost_rows.values, self.con_rows.values]
        for g in list(self.cost_groups.values()) + list(self.con_groups.values()):
            parts.append(np.asarray(g.shared, float))
            parts.append(np.asarray(g.values, float).ravel())
        return np.concatenate(parts) if parts else np.zeros(0)

    def _gather_g_bounds(self):
        lb = self.con_row_lb + [np.concatenate(self.con_group_lb[k]) for k in self.con_groups]
        ub = self.con_row_ub + [np.concatenate(self.con_group_ub[k]) for k in self.con_groups]
        def cat(parts):
            return np.concatenate(parts) if parts else np.zeros(0)

        if self._dyn_factors is None:
            return cat(lb), cat(ub)
        factors = self.row_factors()  # the scaled rows' bounds (Drake's are 0) scale too
        return cat(lb) * factors, cat(ub) * factors

    def _structure_key(self) -> tuple:
        groups = tuple((k, len(g.indices), np.asarray(g.indices, int).tobytes())
                       for k, g in self.cost_groups.items())
        cgroups = tuple((k, len(g.indices), np.asarray(g.indices, int).tobytes())
                        for k, g in self.con_groups.items())
        return (self.n, self.cost_rows.key, self.con_rows.key, groups, cgroups, self.compiled)

    def build_nlp(self):
        """The CasADi NLP (x, p, f, g) and its exact derivatives (:func:`assemble_nlp`)."""
        return assemble_nlp(self.n, len(self.parameters()), self.cost_rows, self.con_rows,
                            self.cost_groups, self.con_groups)

    def g_offsets(self) -> dict:
        offsets, at = {}, self.con_rows.m
        for k, g in self.con_groups.items():
            offsets[k] = at
            at += len(g.indices) * g.n_out
        return offsets

    def rows(self, binding, offsets: dict | None = None) -> slice | None:
        """The rows of g holding ``binding``'s values; None for a bounding box (variable
        bounds).  ``offsets``: :meth:`g_offsets`, if already at hand."""
        key = self.key_of(binding)
        if key in self.box_owner:
            return None
        w = self.where.get(key)
        if w is None:
            raise KeyError(f"binding {binding} is not part of the solved program")
        if w[0] == "rows":
            return slice(w[1], w[1] + w[2])
        _, gkey, member, k = w
        start = (self.g_offsets() if offsets is None else offsets)[gkey] + member * k
        return slice(start, start + k)


def _no_symbolic_form(name: str, what: str, evaluator) -> UnsupportedBinding:
    return UnsupportedBinding(
        f"the exact-Hessian backend cannot translate a {name} {what} "
        f"({evaluator.get_description() or 'no description'}): it has no symbolic form; "
        "use --solver drake-ipopt")
