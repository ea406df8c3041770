"""Glauert's inflow of a rotor (:func:`glauert_inflow`, the model of :mod:`.aero`), and its
opaque form in Drake's Expressions (:func:`inflow_node`), which the CasADi walk of
:mod:`.symbolic` unrolls.  A module of its own so that the walker reads it without
importing :mod:`.aero` (which imports the models' registry, which imports the walker)."""

from __future__ import annotations

import numpy as np
from pydrake.symbolic import Expression, uninterpreted_function

from . import dynamics as dyn

INFLOW_NODE = "aero_inflow"  # the name of Glauert's inflow as an opaque Drake node
NEWTON_STEPS = 8  # unrolled Newton steps of Glauert's inflow: residual < 2e-9 for Z >= -1.5


def sqrt(v):
    """sqrt for float, numpy, AutoDiffXd, Expression and CasADi alike."""
    return dyn._elementary("sqrt", v)


def glauert_inflow(Z, X2, steps: int = NEWTON_STEPS):
    """w = v_i / v_h, the positive root of w^2 (X^2 + (Z + w)^2) = 1 [-] for the axial
    inflow Z = V_z / v_h and the squared edgewise inflow X2 = (V_xy / v_h)^2.

    With a Drake ``Expression`` argument (the transcription's traced plant) the result is
    one opaque node, ``INFLOW_NODE(Z, X2)`` (:func:`inflow_node`): the unrolled steps as a
    Drake expression repeat their subtrees, and Drake's factories copy them (seconds to
    evaluate, more to differentiate, per knot).  The CasADi walk of the plant
    (``models.symbolic``) turns the node back into this function on SX arguments."""
    if steps == NEWTON_STEPS and (isinstance(Z, Expression) or isinstance(X2, Expression)):
        return inflow_node(Z, X2)
    w = -0.5 * Z + sqrt(0.25 * Z * Z + 1.0)
    for _ in range(steps):
        u = Z + w
        q = X2 + u * u
        w = w - (w * w * q - 1.0) / (2.0 * w * q + 2.0 * w * w * u)
    return w


def inflow_node(Z, X2) -> Expression:
    """Glauert's inflow as Drake's uninterpreted function ``INFLOW_NODE(Z, X2)``: no Drake
    evaluator can evaluate or differentiate it (``Evaluate``, ``Jacobian``, a
    ``SymbolicVectorSystem``'s AutoDiff, an ``ExpressionConstraint``): only the CasADi walk,
    which unrolls :func:`glauert_inflow` in its own graph (exact derivatives)."""
    return uninterpreted_function(INFLOW_NODE, [e if isinstance(e, Expression)
                                                else Expression(float(e)) for e in (Z, X2)])


def has_inflow_node(expressions) -> bool:
    """Whether any of ``expressions`` (Drake Expressions or numbers) holds an
    :func:`inflow_node`: one that only the CasADi walk can evaluate."""
    return any(isinstance(e, Expression) and INFLOW_NODE + "(" in str(e)
               for e in np.ravel(np.asarray(expressions, dtype=object)))
