"""Explicit controllers in slugs' ``--explicitStrategy --jsonOutput`` format.

That format lists bits, not values: ``variables`` names every bit (inputs
first, then outputs, with slugs' ``x@0.low.high`` names for finite domains)
and each node gives its goal ``rank``, its bit vector ``state`` (0/1 in the
order of ``variables``) and its successors ``trans``.
"""

from __future__ import annotations

from semplan.errors import SemplanError
from semplan.logic.bitblast import bitblast
from semplan.logic.gr1 import GR1Spec
from semplan.synthesis.controller import ControllerState, ExplicitController


def to_slugs_json(controller: ExplicitController, max_states: int | None = None) -> dict:
    """The slugs JSON document of ``controller`` (bits from the bit-blasting of its spec).

    Slugs' nodes hold every bit: a state per input valuation a grouped state
    stands for (:meth:`ExplicitController.concrete`, at most ``max_states``).
    """
    controller = controller.concrete(max_states)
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


def looks_like_slugs(data: object) -> bool:
    return isinstance(data, dict) and isinstance(data.get("nodes"), dict) and isinstance(data.get("variables"), list)


def from_slugs_json(data: dict, spec: GR1Spec, source: str = "<slugs json>") -> ExplicitController:
    """The explicit controller of a slugs JSON document, decoded into ``spec``'s variables.

    The file marks no start: a reader picks the nodes that satisfy the initial
    conditions, so the verifier treats every such node as a start (see
    :func:`semplan.synthesis.symbolic_verifier.verify_explicit`). ``rank`` is
    the goal the node pursues.
    """
    _, encoding = bitblast(spec)
    names = [str(n) for n in data["variables"]]
    known = {b for v in spec.variables for b in encoding.bits(v.name)}
    unknown = [n for n in names if n not in known]
    missing = sorted(known - set(names))
    if unknown or missing:
        problems = ([f"names bits the spec does not have: {', '.join(unknown[:5])}"] if unknown else []) + (
            [f"lacks the bits {', '.join(missing[:5])}"] if missing else [])
        raise SemplanError(f"{source}: the slugs controller does not fit the spec: it {'; it '.join(problems)}")
    states, successors = [], {}
    try:
        for key, node in data["nodes"].items():
            bits = node["state"]
            if len(bits) != len(names) or any(b not in (0, 1) for b in bits):
                raise ValueError(f"node {key}: 'state' must hold one 0 or 1 per variable")
            try:
                values = encoding.decode({n: bool(b) for n, b in zip(names, bits)})
            except ValueError as exc:
                raise ValueError(f"node {key}: {exc}") from None
            states.append(ControllerState(int(key), values, int(node.get("rank", 0))))
            successors[int(key)] = [int(t) for t in node["trans"]]
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise SemplanError(f"{source}: malformed slugs controller ({exc.__class__.__name__}: {exc})") from None
    known_ids = {s.id for s in states}
    dangling = [t for ts in successors.values() for t in ts if t not in known_ids]
    if dangling:
        raise SemplanError(f"{source}: node {dangling[0]} is named as a successor but not defined")
    return ExplicitController(spec, states, [], successors, "default")
