"""Explicit controllers in slugs' ``--explicitStrategy --jsonOutput`` format.

That format lists bits, not values: ``variables`` names every bit (inputs
first, then outputs, with slugs' ``x@0.low.high`` names for finite domains)
and each node gives its goal ``rank``, its bit vector ``state`` (0/1 in the
order of ``variables``) and its successors ``trans``.
"""

from __future__ import annotations

from semplan.logic.bitblast import bitblast
from semplan.synthesis.controller import ExplicitController


def to_slugs_json(controller: ExplicitController) -> dict:
    """The slugs JSON document of ``controller`` (bits from the bit-blasting of its spec)."""
    spec = controller.spec
    _, encoding = bitblast(spec)
    names = [b for v in spec.inputs for b in encoding.bits(v.name)] + [b for v in spec.outputs for b in encoding.bits(v.name)]
    nodes = {}
    for s in controller.states:
        bits = encoding.encode(s.values)
        nodes[str(s.id)] = {
            "rank": s.goal,
            "state": [1 if bits[n] else 0 for n in names],
            "trans": list(controller.successors.get(s.id, [])),
        }
    return {"version": 0, "slugs": "semplan", "variables": names, "nodes": nodes}
