"""Drake ``Expression`` -> CasADi for the solvers: the plant's symbolic dynamics and
their defects (:class:`Dynamics`), and expression constraints made from one
:class:`Template`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.solvers import ExpressionConstraint
from pydrake.symbolic import Expression, MakeVectorContinuousVariable

from ..core.errors import InputError
from ..core.lru import LRU
from ..models.inflow import INFLOW_NODE
from ..models.symbolic import Walker, walk_dynamics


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
    """How a transcription's dynamic constraints are rebuilt: ``collocation`` for
    DirectCollocation's Hermite-Simpson defects, else one step of ``time_step`` [s] per
    interval, the input held: explicit Euler (DirectTranscription of a continuous plant) or,
    with ``rk4``, one classic RK4 step (:mod:`drake_energy.transcription.rk4`), with
    ``lifted`` its four stage increments k_i = h K_i as variables after the binding's
    (u, x0, x1), the rows those of the stages then the step's; ``system`` and ``context``
    are what the transcription was given.

    ``row_scale`` (collocation only; one factor per state, None: all 1): the solver's
    defect rows are Drake's times these factors.  Drake's Hermite-Simpson defect is a rate
    (state units per second); the transcription passes its mean interval [s], which makes
    each row the state's mismatch over one interval, in the state's own (scaled) units, as
    the Euler and RK4 rows already are.  The same equations, rows in other units: values
    and multipliers are reported in Drake's (:meth:`unscaled_rows`)."""

    collocation: bool
    system: object
    context: object
    time_step: float | None = None
    rk4: bool = False  # (not collocation) one RK4 step per interval, not explicit Euler
    lifted: bool = False  # (rk4) the step's four stages as variables with their own rows
    row_scale: tuple | None = None  # collocation: the defect rows' factors, one per state
    compiled: bool = False  # the interval's functions as machine code (solvers.compiled)

    @staticmethod
    def of(trajectory_program, system, context, row_scale=None) -> "Dynamics":
        """The dynamics of a ``DirectCollocation`` (its defect rows scaled by
        ``row_scale``, one factor per state) or ``DirectTranscription``."""
        from pydrake.planning import DirectCollocation
        if isinstance(trajectory_program, DirectCollocation):
            return Dynamics(True, system, context,
                            row_scale=None if row_scale is None
                            else tuple(float(s) for s in row_scale))
        return Dynamics(False, system, context,
                        float(trajectory_program.fixed_time_step()))

    def row_factors(self, n: int) -> np.ndarray:
        """The factors of one interval's ``n`` defect rows (all 1 when unscaled)."""
        if self.row_scale is None:
            return np.ones(n)
        if len(self.row_scale) != n:
            raise ValueError(f"row_scale has {len(self.row_scale)} factors for {n} states")
        return np.asarray(self.row_scale, float)


_WALKED = LRU(256)  # printed expressions -> walked (a pure function of the key)


def _printed(expressions, *slots) -> tuple | None:
    """An exact key of ``expressions`` in the named ``slots`` (lists of Variables): Drake
    prints every constant with 17 significant digits (round-trip exact) and each variable by
    its name, so equal keys are equal expressions; None where two slots share a name."""
    names = [v.get_name() for group in slots for v in group]
    if len(set(names)) != len(names):
        return None
    return (tuple(names), tuple(str(e) for e in expressions))


def _walked(key, walk):
    """``walk()``'s (structure key, function, constants), once per exact ``key`` (a
    re-plan walks the same templates and dynamics again, in new Variables)."""
    if key is None:
        return walk()
    (skey, F, values), _ = _WALKED.get(key, walk)
    return skey, F, list(values)


def defect_function(d: Dynamics):
    """One interval's defect as an SX function ``F(binding variables, constants)``, exactly
    Drake's formula (see :mod:`.translation`), collocation rows times ``d.row_scale`` (the
    factors are the last constants, so programs that differ only in them share one built
    solver); returns ``(structure key, F, constants)``."""
    xv, uv, xdot = symbolic_dynamics(d.system, d.context)
    key = _printed(xdot, xv, uv)
    skey, F, values = _walked(key and (d.collocation, d.rk4, d.lifted, d.time_step) + key,
                              lambda: _defect_function(d, xv, uv, xdot))
    if d.collocation:
        values = list(values) + d.row_factors(len(xv)).tolist()
    return skey, F, values


def _defect_function(d: Dynamics, xv, uv, xdot):
    import casadi as ca
    n, m = len(xv), len(uv)
    xs, us, fx, walker = walk_dynamics(xv, uv, xdot)
    slots = {v.get_id(): ("x", i) for i, v in enumerate(xv)}
    slots.update({v.get_id(): ("u", i) for i, v in enumerate(uv)})
    key_f = walker.structure(slots)
    values = list(walker.values)
    if d.collocation:
        f = ca.Function("f", [xs, us, walker.constants], [fx])
        h = ca.SX.sym("h")
        x0, x1 = ca.SX.sym("x0", n), ca.SX.sym("x1", n)
        u0, u1 = ca.SX.sym("u0", m), ca.SX.sym("u1", m)
        c = walker.constants
        xdot0, xdot1 = f(x0, u0, c), f(x1, u1, c)
        xcol = 0.5 * (x0 + x1) + h / 8 * (xdot0 - xdot1)
        xdotcol = -1.5 * (x0 - x1) / h - 0.25 * (xdot0 + xdot1)
        rows = ca.SX.sym("rows", n)  # the rows' factors (Dynamics.row_scale)
        defect = (xdotcol - f(xcol, 0.5 * (u0 + u1), c)) * rows
        c = ca.vertcat(c, rows)
        args = ca.vertcat(h, x0, x1, u0, u1)  # Drake's binding order
    elif d.rk4:
        # One classic RK4 step per interval, the input held: next - RK4(x, u, h), h fixed
        # (the Rehberg et al. 2023 benchmark's discretisation; drake_energy.transcription.rk4).
        step = walker.constant(d.time_step)
        values = list(walker.values)
        c = walker.constants
        u, x0, x1 = ca.SX.sym("u", m), ca.SX.sym("x0", n), ca.SX.sym("x1", n)
        f = ca.Function("f", [xs, us, c], [fx])
        if d.lifted:  # the stages' increments k_i = h K_i are variables: 4 n rows more
            ks = ca.SX.sym("k", 4 * n)
            k = [ks[i * n:(i + 1) * n] for i in range(4)]
            defect = ca.vertcat(k[0] - step * f(x0, u, c),
                                k[1] - step * f(x0 + k[0] / 2, u, c),
                                k[2] - step * f(x0 + k[1] / 2, u, c),
                                k[3] - step * f(x0 + k[2], u, c),
                                x1 - (x0 + (k[0] + 2 * k[1] + 2 * k[2] + k[3]) / 6))
            args = ca.vertcat(u, x0, x1, ks)  # the binding order of transcription.rk4
        else:
            k1 = f(x0, u, c)
            k2 = f(x0 + step / 2 * k1, u, c)
            k3 = f(x0 + step / 2 * k2, u, c)
            k4 = f(x0 + step * k3, u, c)
            defect = x1 - (x0 + step / 6 * (k1 + 2 * k2 + 2 * k3 + k4))
            args = ca.vertcat(u, x0, x1)  # the binding order of transcription.rk4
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
    return ("dynamics", d.collocation, d.rk4, d.lifted, n, m, key_f), F, values


def template_function(template: "Template"):
    """The template's expressions as one SX function ``F(variables, (constants,
    parameters))``, walked once; returns ``(structure key, F, constants)``."""
    key = _printed(template.expressions, template.variables, template.parameters)
    return _walked(key and ("template",) + key, lambda: _template_function(template))


def _template_function(template: "Template"):
    import casadi as ca
    local = [ca.SX.sym(f"v{i}") for i in range(len(template.variables))]
    params = [ca.SX.sym(f"q{i}") for i in range(len(template.parameters))]
    walker = Walker({v.get_id(): s for v, s in zip(template.variables, local)}
                     | {v.get_id(): s for v, s in zip(template.parameters, params)})
    outs = [walker(ex) for ex in template.expressions]
    F = ca.Function("template", [ca.vertcat(*local), ca.vertcat(walker.constants, *params)],
                    [ca.vertcat(*outs)])
    slots = {v.get_id(): ("v", i) for i, v in enumerate(template.variables)}
    slots.update({v.get_id(): ("q", i) for i, v in enumerate(template.parameters)})
    return ("template", walker.structure(slots)), F, walker.values


def _expression_constraint(expressions, lb, ub):
    """Drake's ExpressionConstraint, which differentiates its expressions when made: one
    holding the forward-flight inflow's opaque node (``models.inflow.inflow_node``), which
    only the CasADi walk can differentiate, is refused in one line."""
    try:
        return ExpressionConstraint(expressions, lb, ub)
    except RuntimeError as e:
        if INFLOW_NODE not in str(e):
            raise
        raise InputError("a constraint holds the forward-flight power's inflow (an opaque node "
                         "that Drake cannot differentiate): constrain the energy state "
                         "instead, as the battery's rows do") from None


@dataclass
class Template:
    """Expression constraints made from one template: the same ``expressions`` in other
    decision variables (for ``variables``) and other numbers (for ``parameters``).  The
    exact-Hessian backend walks the template once, not every binding; Drake's solvers see
    ordinary ExpressionConstraints.  Instances with the same numbers (and bounds) share one
    ExpressionConstraint, bound to each instance's variables, as Drake allows: Drake
    differentiates every ExpressionConstraint's expressions when it is made, so a template
    of a few distinct numbers (an even mesh's time step, the Gauss nodes) makes a few.
    Where substituting the numbers drops a variable from the expressions, that instance has
    a constraint of its own."""

    variables: tuple  # Drake Variables: the decision-variable slots
    parameters: tuple  # Drake Variables standing for each instance's numbers
    expressions: tuple  # Expressions in variables and parameters
    instances: dict = field(default_factory=dict)  # id(evaluator) -> ("shared", where,
    # values): slot i is the binding's variable where[i]; or ("own", variables, values)
    bindings: list = field(default_factory=list)  # keeps the evaluators (and ids) alive
    _shared: dict = field(default_factory=dict)  # (values, lb, ub) -> (constraint, order)

    def add(self, prog, variables, values, lb, ub):
        """Add the instance lb <= expressions(variables, values) <= ub to ``prog``."""
        lb, ub = np.atleast_1d(np.asarray(lb, float)), np.atleast_1d(np.asarray(ub, float))
        values = tuple(map(float, values))
        key = (values, lb.tobytes(), ub.tobytes())
        shared = self._shared.get(key)
        if shared is None:
            constraint = _expression_constraint(np.array(self._substituted(values)), lb, ub)
            slot = {v.get_id(): i for i, v in enumerate(self.variables)}
            order = [slot[v.get_id()] for v in constraint.vars()]  # slot of each evaluator var
            if sorted(order) == list(range(len(self.variables))):
                where = [0] * len(order)
                for j, i in enumerate(order):
                    where[i] = j
                shared = self._shared[key] = (constraint, order)
                self.instances[id(constraint)] = ("shared", tuple(where), values)
                self.bindings.append(constraint)
            else:  # a variable dropped: this instance's own constraint, its variables kept
                exprs = [e.Substitute(dict(zip(self.variables, map(Expression, variables))))
                         for e in constraint.expressions()]
                own = _expression_constraint(np.array(exprs), lb, ub)
                binding = prog.AddConstraint(own, own.vars())
                self.instances[id(own)] = ("own", tuple(variables), values)
                self.bindings.append(own)
                return binding
        constraint, order = shared
        return prog.AddConstraint(constraint, np.array([variables[i] for i in order]))

    def _substituted(self, values) -> list:
        if not self.parameters:
            return list(self.expressions)
        subs = {tp: Expression(val) for tp, val in zip(self.parameters, values)}
        return [e.Substitute(subs) for e in self.expressions]
