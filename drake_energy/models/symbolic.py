"""Drake ``Expression`` -> CasADi SX: the expression walker, the model's equations as CasADi
(:func:`walk_dynamics`).  Below the solvers, so that the verification, the TVLQR and the
exact-Hessian backend differentiate the same traced equations."""

from __future__ import annotations

from pydrake.symbolic import Expression, ExpressionKind

from ..core.errors import InputError
from . import inflow


class UnsupportedExpression(InputError):
    """A Drake expression node with no CasADi counterpart here."""


class Walker:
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

    def structure(self, slots: dict) -> tuple:
        """``key`` with each variable named by its slot (``slots``: variable id -> slot), so
        that expressions of one shape in other variables share one key."""
        return tuple(slots.get(t[1], t) if isinstance(t, tuple) and t[0] == "v" else t
                     for t in self.key)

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
                raise UnsupportedExpression(f"expression uses variable {args[0]} that is not a "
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
        if kind == ExpressionKind.UninterpretedFunction:
            name, arguments = args
            if name == inflow.INFLOW_NODE and len(arguments) == 2:
                # Glauert's inflow, opaque in Drake (inflow.inflow_node): its Newton steps
                # unrolled in CasADi's graph, which shares the repeated subtrees
                key.append(("uf", name))
                return inflow.glauert_inflow(self(arguments[0]), self(arguments[1]))
            raise UnsupportedExpression(f"uninterpreted function {name} has no CasADi "
                                        "counterpart here")
        raise UnsupportedExpression(f"expression node {kind.name} is not supported by the "
                                    f"exact-Hessian backend (in {str(e)[:80]})")


def walk_dynamics(xv, uv, xdot):
    """xdot (Drake Expressions, or floats, in the variables ``xv``, ``uv``) as CasADi SX:
    ``(x, u, f, walker)``, x and u the SX symbols, f the SX vector in them and the
    walker's constants (``walker.constants``, their values ``walker.values``)."""
    import casadi as ca
    xs, us = ca.SX.sym("x", len(xv)), ca.SX.sym("u", len(uv))
    walker = Walker({v.get_id(): xs[i] for i, v in enumerate(xv)}
                    | {v.get_id(): us[i] for i, v in enumerate(uv)})
    return xs, us, ca.vertcat(*[walker(ex) for ex in xdot]), walker


def numeric_dynamics(xv, uv, xdot):
    """:func:`walk_dynamics` with its constants' values put in: ``(x, u, f)``, for
    functions that take no parameters (the linearisation, the indirect method's sweeps)."""
    import casadi as ca
    x, u, f, walker = walk_dynamics(xv, uv, xdot)
    C = walker.constants
    return x, u, (ca.substitute(f, C, ca.DM(walker.values)) if C.numel() else f)
