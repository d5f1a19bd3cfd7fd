"""Symbolic controller files (``.ctrl``): the strategy as BDDs, loadable without solving again.

A ``.ctrl`` file is one JSON document (the layout is documented in
docs/synthesis.md): the header every machine file has (format, version,
spec name, semantics, variables, goals), the spec's digest, the bit groups of
each variable, and under ``bdd`` the BDDs in dd's own JSON dump format
(``level_of_var``, ``roots``, one entry per node), renumbered so that the same
spec gives the same bytes (:func:`canonical`). dd's public ``dump``/``load``
keep a ``shelve`` in a ``__shelve__`` folder of the working directory, which
concurrent runs would share; the same dump and load routines are called here
with an in-memory cache instead. The nodes are checked before dd sees them, so
a damaged file is an error message, not a crash.

The strategy's stepping rule is part of the format: in state ``s`` pursuing
goal ``j``, on next inputs ``x'`` the controller moves to an ``s'`` with
``relation/j(s, s')`` (there is exactly one when the synthesizer wrote the
file), then pursues the first goal ``k`` from ``j`` on (cyclically) whose
transition set ``goal/k`` the step ``(s, s')`` is not in.
"""

from __future__ import annotations

import hashlib
import io
import json
import sys

from semplan.errors import SemplanError
from semplan.logic.bitblast import BitField, Encoding, bit_names, bitblast
from semplan.logic.gr1 import BoolDomain, GR1Spec
from semplan.logic.slugsin import prefix_formula
from semplan.synthesis.controller import check_same_variables, machine_header, read_json_document, variable_from_json
from semplan.synthesis.encoding import _bdd_module, primed

FORMAT = "semplan-symbolic-controller"
#: 2 added the winning region, which a run needs to re-enter the strategy after a failed move;
#: 3 has the eager relations, per goal and assumption the (state, input) pairs that wait on it, and the safe moves
VERSION = 3
#: the BDDs a controller file holds besides the per-goal relations and goals
SINGLE_ROOTS = ("env_allows", "env_init", "initial", "lazy_initial", "safe", "winning")
#: CUDD keeps each bit next to its copy under reordering when they are grouped
BACKEND_GROUPS = hasattr(_bdd_module.BDD, "group")
#: the smallest node id in a file: dd's loader reads 1 and -1 as the constants true and false
FIRST_NODE = 2


class BitLayout:
    """The bits of a spec in one manager, current and next: what stepping a strategy needs of a game."""

    def __init__(self, bdd, inputs: list[str], outputs: list[str]):
        self.bdd = bdd
        self.inputs, self.outputs = list(inputs), list(outputs)
        self.inputs_next = [primed(n) for n in self.inputs]
        self.outputs_next = [primed(n) for n in self.outputs]
        self.prime_map = {n: primed(n) for n in self.inputs + self.outputs}
        self.unprime_map = {p: n for n, p in self.prime_map.items()}
        self.reordering = False

    def prime(self, u):
        return self.bdd.let(self.prime_map, u)

    def unprime(self, u):
        return self.bdd.let(self.unprime_map, u)

    def set_reordering(self, on: bool) -> None:
        if hasattr(self.bdd, "configure"):
            self.bdd.configure(reordering=bool(on))
        self.reordering = bool(on)


def spec_digest(spec: GR1Spec) -> str:
    """SHA-256 of what a controller depends on: the variables and every clause's bit-level formula."""
    blasted, _ = bitblast(spec)
    digest = hashlib.sha256()
    for v in spec.variables:
        digest.update(f"var {v.name} {v.owner} {v.domain!r}\n".encode())
    for part in ("env_init", "sys_init", "env_safety", "sys_safety", "env_liveness", "sys_liveness"):
        for clause in blasted.part(part):
            digest.update(f"{part} {prefix_formula(clause.formula)}\n".encode())
    return digest.hexdigest()


def _roots(strategy) -> dict[str, object]:
    roots = {f"relation/{j}": u for j, u in enumerate(strategy.relations)}
    roots.update({f"goal/{k}": u for k, u in enumerate(strategy.goals)})
    roots.update({f"wait/{j}/{i}": u for j, waits in enumerate(strategy.waits) for i, u in enumerate(waits)})
    roots.update(env_allows=strategy.env_allows, env_init=strategy.env_init, initial=strategy.initial_states,
                 lazy_initial=strategy.lazy_initial_states, safe=strategy.safe, winning=strategy.winning)
    return roots


def controller_document(strategy, digest: str | None = None) -> dict:
    """The ``.ctrl`` document of a :class:`~semplan.synthesis.strategy.SymbolicStrategy`, in canonical form."""
    from dd import _copy

    spec, bdd = strategy.spec, strategy.bdd
    roots = _roots(strategy)
    constants = {name: u == bdd.true for name, u in roots.items() if u in (bdd.true, bdd.false)}
    nodes = {name: u for name, u in roots.items() if name not in constants}
    document = {
        **machine_header(FORMAT, VERSION, spec, strategy.semantics),
        "spec_sha256": digest or spec_digest(spec),
        "bits": {"inputs": list(strategy.game.inputs), "outputs": list(strategy.game.outputs),
                 "groups": {name: list(f.bits) for name, f in strategy.encoding.fields.items()},
                 "next": "a bit's next-state copy is its name followed by '"},
        "goal_count": len(strategy.relations),
        "assumption_count": len(strategy.waits[0]) if strategy.waits else 0,
        "constants": constants,
        "bdd": None,
    }
    if not nodes:
        return document
    dumped = io.StringIO()
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 4 * len(bdd.vars) + 1000))  # dd's dump recurses once per level
    try:
        _copy._dump_json(nodes, dumped, {})
    finally:
        sys.setrecursionlimit(limit)
    return canonical({**document, "bdd": json.loads(dumped.getvalue())})


def canonical(document: dict) -> dict:
    """A ``.ctrl`` document with its nodes numbered 2, 3, ... in dump order and its levels sorted by name.

    dd numbers the nodes it dumps by their memory addresses, which differ
    from one solve to the next; it writes them children first from the roots
    in a fixed order, so equal BDDs under the same variable order give equal
    documents once renumbered: ``synth -o`` writes the same bytes for the
    same spec, and a campaign's key (what ``--resume`` trusts) does not
    change. The sign of a reference (a complemented edge) is kept.
    Numbering starts at 2: dd's loader reads 1 and -1 as the constants.
    """
    dump = document.get("bdd")
    if dump is None:
        return document
    numbers: dict[int, int] = {}

    def ref(x):
        return x if x in ("T", "F") else (numbers[abs(x)] if x > 0 else -numbers[abs(x)])

    nodes = {}
    for key, (level, low, high) in ((k, v) for k, v in dump.items() if k not in ("level_of_var", "roots")):
        numbers[int(key)] = len(numbers) + FIRST_NODE
        nodes[str(numbers[int(key)])] = [level, ref(low), ref(high)]
    renumbered = {"level_of_var": dict(sorted(dump["level_of_var"].items())),
                  "roots": {name: ref(u) for name, u in dump["roots"].items()}, **nodes}
    return {**document, "bdd": renumbered}


def document_text(document: dict) -> str:
    """The text of a ``.ctrl`` file: the header indented, then the BDDs one entry a line, as dd writes them."""
    header = {key: value for key, value in document.items() if key != "bdd"}
    text = json.dumps(header, indent=1)[:-2]  # reopen the object to append the BDDs
    dump = document.get("bdd")
    if dump is None:
        return text + ',\n "bdd": null\n}\n'
    entries = ",\n".join(f"{json.dumps(key)}: {json.dumps(value)}" for key, value in dump.items())
    return text + ',\n "bdd": {\n' + entries + "\n}\n}\n"


def controller_text(strategy, digest: str | None = None) -> str:
    """The ``.ctrl`` file of a :class:`~semplan.synthesis.strategy.SymbolicStrategy`: the same bytes for the same spec."""
    return document_text(controller_document(strategy, digest))


def looks_symbolic(data: object) -> bool:
    return isinstance(data, dict) and data.get("format") == FORMAT


def _malformed(source: str, why: str) -> SemplanError:
    return SemplanError(f"{source}: malformed symbolic controller file ({why})")


def _checked_lines(dump: object, names: list[str], source: str) -> list[str]:
    """dd's dump as the lines dd's loader reads, after checking it is a reduced ordered BDD as dd writes one.

    Every node has an id from 2 on, a level, and children defined before it
    at lower levels (further down), its high child not complemented and
    unlike its low child: the form both of dd's backends keep. dd's loader
    checks none of this; CUDD crashes on a complemented high child, and dd
    reads a node numbered 1 as the constant true.
    """
    if not isinstance(dump, dict) or not isinstance(dump.get("level_of_var"), dict) or not isinstance(dump.get("roots"), dict):
        raise _malformed(source, "'bdd' needs 'level_of_var' and 'roots'")
    levels = dump["level_of_var"]
    if set(levels) != set(names) or sorted(levels.values()) != list(range(len(names))):
        raise _malformed(source, "'level_of_var' must give each bit and its next copy one distinct level")
    level_of: dict[int, int] = {}  # the nodes defined so far

    def ref(x, what: str) -> int:
        """The level of the node ``x`` refers to (the constants lie below every bit)."""
        if x in ("T", "F"):
            return len(names)
        if not isinstance(x, int) or isinstance(x, bool) or abs(x) not in level_of:
            raise _malformed(source, f"{what} refers to node {x!r}, which is not defined before it")
        return level_of[abs(x)]

    lines = [f'"level_of_var": {json.dumps(levels)}', f'"roots": {json.dumps(dump["roots"])}']
    for key, node in dump.items():
        if key in ("level_of_var", "roots"):
            continue
        if not (key.isascii() and key.isdigit()) or not isinstance(node, list) or len(node) != 3 \
                or not isinstance(node[0], int) or isinstance(node[0], bool) or not 0 <= node[0] < len(names):
            raise _malformed(source, f"node {key!r} is not [level, low, high]")
        if key != str(int(key)) or int(key) < FIRST_NODE:  # dd would read "01" as node 1, and node 1 as true
            raise _malformed(source, f"node id {key!r} is not a number from {FIRST_NODE} on without leading zeros "
                                     "(1 and -1 stand for the constants true and false)")
        level, low, high = node
        if min(ref(low, f"node {key}"), ref(high, f"node {key}")) <= level:
            raise _malformed(source, f"node {key} at level {level} has a child at its level or above it")
        if high == "F" or (isinstance(high, int) and high < 0) or low == high:
            raise _malformed(source, f"node {key} is not reduced (its high child is complemented, or equals its low one)")
        level_of[int(key)] = level
        lines.append(f'"{key}": {json.dumps(node)}')
    for name, root in dump["roots"].items():
        ref(root, f"root {name}")
    return lines


def _header(data: dict, source: str, spec: GR1Spec | None = None) -> dict:
    """The fields of a ``.ctrl`` document besides the BDDs, each checked: against ``spec`` when given (the spec's
    digest covers its rules, not this header), against one another, and against the BDDs the file holds, so
    that no count of a damaged header builds more names than the file has BDDs."""
    if data.get("version") != VERSION:
        raise SemplanError(f"{source}: symbolic controller format version {data.get('version')!r} is not supported "
                           f"(this semplan reads version {VERSION}); synthesize it again with 'semplan synth'")
    try:
        variables = tuple(variable_from_json(v) for v in data["variables"])
        bits = data["bits"]
        header = {
            "variables": variables,
            "inputs": [str(b) for b in bits["inputs"]],
            "outputs": [str(b) for b in bits["outputs"]],
            "groups": {str(k): tuple(str(b) for b in v) for k, v in bits["groups"].items()},
            "goals": [_checked(goal, str, "a goal") for goal in data["goals"]],
            "count": _checked(data["goal_count"], int, "goal_count"),
            "assumptions": _checked(data["assumption_count"], int, "assumption_count"),
            "constants": {str(k): _checked(v, bool, f"constant {k}") for k, v in data.get("constants", {}).items()},
            "semantics": str(data.get("semantics", "default")),
        }
        bdd_roots = data["bdd"]["roots"] if data.get("bdd") is not None else {}
        held = len(header["constants"]) + len(bdd_roots)
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise _malformed(source, f"{exc.__class__.__name__}: {exc}") from None
    if spec is not None:
        check_same_variables(spec, variables, source)
    if len({v.name for v in variables}) != len(variables):
        raise _malformed(source, "a variable is declared twice")
    widths = {v.name: bit_names(v.name, v.domain) for v in variables if not isinstance(v.domain, BoolDomain)}
    if header["groups"] != widths:
        raise _malformed(source, "the bit groups are not those of the variables' domains")
    encoding = Encoding(variables, {v.name: BitField(v, widths[v.name]) for v in variables if v.name in widths})
    expected = [b for v in variables if v.owner == "env" for b in encoding.bits(v.name)]
    expected_out = [b for v in variables if v.owner == "sys" for b in encoding.bits(v.name)]
    if expected != header["inputs"] or expected_out != header["outputs"]:
        raise _malformed(source, "the input and output bits do not match the variables' bit groups")
    header["encoding"] = encoding
    goals = len(spec.sys_liveness) if spec is not None else len(header["goals"])
    if header["count"] != max(1, goals):  # GR(1) with no goal pursues "GF true"
        raise _malformed(source, f"goal_count is {header['count']}, but {'the spec' if spec else 'the file'} has "
                                 f"{goals} goal{'s' * (goals != 1)}")
    if spec is not None and header["assumptions"] != max(1, len(spec.env_liveness)):
        raise _malformed(source, f"assumption_count is {header['assumptions']}, but the spec has "
                                 f"{len(spec.env_liveness)} liveness assumptions")
    if not 1 <= header["assumptions"] <= held // header["count"]:  # each goal has a BDD per assumption
        raise _malformed(source, f"assumption_count is {header['assumptions']}: the file holds {held} BDDs")
    return header


def _checked(value, kind: type, what: str):
    """``value`` if it is a ``kind`` (true is no count), else a ValueError naming ``what``."""
    if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
        raise ValueError(f"{what} is {json.dumps(value)[:40]}, not {'a count' if kind is int else kind.__name__}")
    return value


def load_roots(data: dict, spec: GR1Spec | None, bdd, source: str) -> tuple[dict[str, object], int]:
    """The named BDDs of a ``.ctrl`` document, loaded into ``bdd`` (a fresh manager), and the goal count."""
    from dd import _copy

    header = _header(data, source, spec)
    count, constants = header["count"], header["constants"]
    names = [n for b in header["inputs"] + header["outputs"] for n in (b, primed(b))]
    wanted = [f"relation/{j}" for j in range(count)] + [f"goal/{k}" for k in range(count)] + list(SINGLE_ROOTS)
    wanted += [f"wait/{j}/{i}" for j in range(count) for i in range(header["assumptions"])]
    loaded: dict[str, object] = {}
    if data.get("bdd") is not None:
        lines = _checked_lines(data["bdd"], names, source)
        try:
            loaded = _copy._load_json(lines, bdd, True, {})
        except Exception as exc:  # dd's loader asserts on what the checks above cannot see
            raise _malformed(source, f"dd could not load the BDDs: {exc.__class__.__name__}: {exc}") from None
    else:
        bdd.declare(*names)
    roots: dict[str, object] = {}
    for name in wanted:
        if name in constants:
            roots[name] = bdd.true if constants[name] else bdd.false
        elif name in loaded:
            roots[name] = loaded[name]
        else:
            raise _malformed(source, f"BDD {name!r} is missing")
    return roots, count


def parse_controller(data: dict, spec: GR1Spec | None = None, source: str = "<controller>", digest: str | None = None,
                     require_same_spec: bool = True):
    """A :class:`~semplan.synthesis.strategy.SymbolicStrategy` from a parsed ``.ctrl`` document.

    With ``spec``, the file must name the same variables; with
    ``require_same_spec`` it must also carry the spec's digest (simulation of a
    controller made for other rules is refused; the verifier checks any).
    """
    from semplan.synthesis.strategy import SymbolicStrategy

    header = _header(data, source, spec)
    if spec is None:
        spec = GR1Spec(variables=header["variables"], name=str(data.get("spec", "")))
    elif require_same_spec:
        if data.get("spec_sha256") != (digest or spec_digest(spec)):
            raise SemplanError(f"{source}: the controller was synthesized for other rules than those of {spec.name or 'the spec'} "
                               "(the spec's digest differs); synthesize it again, or check it with 'semplan check controller'")
    bdd = _bdd_module.BDD()
    roots, count = load_roots(data, spec, bdd, source)
    inputs, outputs = header["inputs"], header["outputs"]
    if BACKEND_GROUPS:
        for b in inputs + outputs:
            try:
                bdd.group({b: 2})
            except Exception:  # noqa: BLE001 - the pair may already be grouped
                pass
    parts = {
        "relations": [roots[f"relation/{j}"] for j in range(count)],
        "goals": [roots[f"goal/{k}"] for k in range(count)],
        "waits": [[roots[f"wait/{j}/{i}"] for i in range(header["assumptions"])] for j in range(count)],
        **{name: roots[name] for name in SINGLE_ROOTS},
    }
    return SymbolicStrategy.from_parts(spec, header["semantics"], header["encoding"], BitLayout(bdd, inputs, outputs), parts)


def load_controller(path: str, spec: GR1Spec | None = None, require_same_spec: bool = True):
    """A controller to run: a ``.ctrl`` file (symbolic) or an explicit ``semplan-controller`` JSON file."""
    from semplan.synthesis.controller import ExplicitController

    data = read_json_document(path)
    if looks_symbolic(data):
        return parse_controller(data, spec, source=path, require_same_spec=require_same_spec)
    return ExplicitController.from_json(data, spec, source=path)

