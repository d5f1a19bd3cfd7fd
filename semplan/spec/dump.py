"""A compiled spec as plain JSON: variables, the six parts, and where every clause came from.

This is what ``semplan compile --to json`` prints; it is meant for reading and
for other tools, not for loading back (slugsin is the interchange format).
"""

from __future__ import annotations

from semplan.logic.expr import And, Compare, Const, Expr, Iff, Implies, Not, Or, Var, Xor
from semplan.logic.gr1 import PARTS, BoolDomain, EnumDomain, GR1Spec, IntDomain, Variable

FORMAT = "semplan-gr1"
VERSION = 1

_BINARY = {Implies: "implies", Iff: "iff", Xor: "xor"}


def expr_to_json(e: Expr) -> dict:
    """A formula as nested objects: leaves carry ``next`` when they read the next state."""
    if isinstance(e, Const):
        return {"const": e.value}
    if isinstance(e, Var):
        return {"var": e.name, "next": e.primed}
    if isinstance(e, Compare):
        return {"compare": e.var, "op": e.op, "value": e.value, "next": e.primed}
    if isinstance(e, Not):
        return {"op": "not", "args": [expr_to_json(e.arg)]}
    if isinstance(e, (And, Or)):
        return {"op": "and" if isinstance(e, And) else "or", "args": [expr_to_json(a) for a in e.args]}
    return {"op": _BINARY[type(e)], "args": [expr_to_json(e.left), expr_to_json(e.right)]}


def _domain_json(domain) -> dict:
    if isinstance(domain, BoolDomain):
        return {"kind": "bool"}
    if isinstance(domain, EnumDomain):
        return {"kind": "enum", "values": list(domain.values)}
    assert isinstance(domain, IntDomain)
    return {"kind": "int", "low": domain.low, "high": domain.high}


def _variable_json(v: Variable) -> dict:
    return {
        "name": v.name,
        "owner": v.owner,
        "role": v.role,
        "domain": _domain_json(v.domain),
        "verb": v.verb,
        "target": v.target,
        "origin": v.origin.to_json() if v.origin else None,
    }


def spec_to_json(spec: GR1Spec) -> dict:
    return {
        "format": FORMAT,
        "version": VERSION,
        "name": spec.name,
        "metadata": spec.metadata,
        "variables": [_variable_json(v) for v in spec.variables],
        "parts": {
            part: [
                {
                    "text": c.text,
                    "origin": c.origin.to_json() if c.origin else None,
                    "formula": expr_to_json(c.formula),
                }
                for c in spec.part(part)
            ]
            for part in PARTS
        },
    }
