"""Controllers as the executor sees them, and the explicit (Mealy machine) form.

A controller state is an assignment of every variable plus the index of the
system goal being pursued. The explicit controller keeps, per state, its
transitions labelled by input cubes (partial assignments of the inputs: one
cube stands for every input valuation that agrees with it), and its states
leave out the inputs nothing depends on; ``successor`` follows the cube that
matches what the sensors report.
"""

from __future__ import annotations

import itertools
import json
import random
import re
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol

from semplan.errors import Diagnostic, SemplanError, SourceSpan, read_user_file
from semplan.logic.expr import Value
from semplan.logic.gr1 import MAX_INT_DOMAIN_VALUES, BoolDomain, EnumDomain, GR1Spec, IntDomain, Variable

FORMAT = "semplan-controller"
#: version 2: per state, transitions labelled by input cubes; version 1 (still read): per state its successor states
VERSION = 2
READABLE_VERSIONS = (1, 2)
#: the state cap of explicit extraction unless the caller sets another
DEFAULT_MAX_STATES = 100_000
#: the JSON an explicit controller may take unless the caller sets another cap, and from where it is worth a warning
DEFAULT_MAX_BYTES = 64 * 2**20
LARGE_BYTES = 8 * 2**20


@dataclass(frozen=True)
class ControllerState:
    id: int
    values: Mapping[str, Value]
    goal: int = 0


class Strategy(Protocol):
    spec: GR1Spec

    def initial(self, inputs: Mapping[str, Value]) -> ControllerState | None:
        """An initial state agreeing with ``inputs`` (the sensors' first values, and any output the robot is
        observed to hold: its region), or None when the controller has none."""
        ...

    def successor(self, state: ControllerState, inputs: Mapping[str, Value]) -> ControllerState | None: ...

    def reenter(self, values: Mapping[str, Value], mode: int) -> ControllerState | None:
        """A winning state agreeing with ``values`` that pursues goal ``mode``, or None (docs/simulation.md, "Re-entry")."""
        ...


def _agrees(values: Mapping[str, Value], other: Mapping[str, Value]) -> bool:
    """No variable named by both has two values (a state or cube leaves the rest open)."""
    return all(other[k] == v for k, v in values.items() if k in other)


@dataclass(frozen=True)
class Transition:
    """One move of an explicit machine: on every next input valuation that agrees with ``inputs`` (a cube: the inputs
    it does not name are don't-cares), go to state ``target``; ``waits``: the liveness assumption the move waits for
    (None: it makes progress)."""

    inputs: Mapping[str, Value]
    target: int
    waits: int | None = None

    def to_json(self) -> dict:
        return {"inputs": dict(self.inputs), "to": self.target, **({"waits": self.waits} if self.waits is not None else {})}

    def words(self, spec: GR1Spec) -> str:
        """The cube as written, in the spec's order of inputs: ``door=True, person=kitchen``, or ``any inputs``."""
        return ", ".join(f"{v.name}={self.inputs[v.name]}" for v in spec.inputs if v.name in self.inputs) or "any inputs"


class ExplicitController:
    """A Mealy machine over the states reachable under the strategy.

    A state holds every output and the inputs its future depends on; the inputs
    it leaves out (free inputs) may have any value. Each state lists its
    transitions, labelled by disjoint input cubes. A machine may also be given
    in the concrete form of version 1 files and slugs' format (``successors``:
    per state the states it may go to, each answering the inputs it holds, and
    ``waits``: per state, successor -> the assumption that move waits for).
    """

    def __init__(self, spec: GR1Spec, states: list[ControllerState], initial_ids: list[int],
                 successors: Mapping[int, list[int]] | None = None, semantics: str = "default", stats: dict | None = None,
                 waits: Mapping[int, Mapping[int, int]] | None = None,
                 transitions: Mapping[int, list[Transition]] | None = None):
        self.spec = spec
        self.states = states
        self.initial_ids = initial_ids
        #: "default" or "robotics" initial-condition semantics the controller was synthesized under
        self.semantics = semantics
        #: timings and sizes, for reports
        self.stats = {} if stats is None else stats
        self._index = {s.id: i for i, s in enumerate(states)}
        self._inputs = [v.name for v in spec.inputs]
        if transitions is None:
            transitions = self._from_successors(successors or {}, waits or {})
        #: per state, its transitions (disjoint input cubes)
        self.transitions: dict[int, list[Transition]] = {sid: list(ts) for sid, ts in transitions.items()}
        #: the concrete form (:meth:`concrete`): state id -> the id of the state it stands for (absent: itself)
        self.origin: dict[int, int] = {}

    def _from_successors(self, successors: Mapping[int, list[int]], waits: Mapping[int, Mapping[int, int]]) -> dict:
        """The concrete form as transitions: each successor answers exactly the inputs it holds."""
        def inputs_of(t: int) -> dict[str, Value]:
            values = self.states[self._index[t]].values if t in self._index else {}
            return {k: values[k] for k in self._inputs if k in values}

        return {sid: [Transition(inputs_of(t), t, waits.get(sid, {}).get(t)) for t in targets]
                for sid, targets in successors.items()}

    @property
    def successors(self) -> dict[int, list[int]]:
        """Per state, the state each of its transitions goes to, in order (one target twice if two cubes lead there)."""
        return {sid: [t.target for t in ts] for sid, ts in self.transitions.items()}

    def state(self, state_id: int) -> ControllerState:
        return self.states[self._index[state_id]]

    def _input_part(self, inputs: Mapping[str, Value]) -> dict[str, Value]:
        return {k: inputs[k] for k in self._inputs if k in inputs}

    def _entered(self, state_id: int, inputs: Mapping[str, Value]) -> ControllerState:
        """State ``state_id`` as a run is in it: with the inputs the run reported where the state leaves them open."""
        s = self.state(state_id)
        missing = {k: v for k, v in inputs.items() if k not in s.values}
        return ControllerState(s.id, {**s.values, **missing}, s.goal) if missing else s

    def _move(self, state: ControllerState, inputs: Mapping[str, Value]) -> Transition | None:
        wanted = self._input_part(inputs)
        return next((t for t in self.transitions.get(state.id, ()) if _agrees(t.inputs, wanted)), None)

    def initial(self, inputs: Mapping[str, Value]) -> ControllerState | None:
        """The first initial state agreeing with ``inputs`` (the inputs, and any output given, such as the region)."""
        known = {v.name for v in self.spec.variables}
        sid = next((i for i in self.initial_ids if _agrees({k: v for k, v in inputs.items() if k in known},
                                                            self.state(i).values)), None)
        return None if sid is None else self._entered(sid, self._input_part(inputs))

    def successor(self, state: ControllerState, inputs: Mapping[str, Value]) -> ControllerState | None:
        move = self._move(state, inputs)
        return None if move is None else self._entered(move.target, self._input_part(inputs))

    def waiting_on(self, state: ControllerState, inputs: Mapping[str, Value]) -> int | None:
        """The liveness assumption the move on ``inputs`` from ``state`` waits for, or None (the move makes progress)."""
        move = self._move(state, inputs)
        return None if move is None else move.waits

    def reenter(self, values: Mapping[str, Value], mode: int) -> ControllerState | None:
        """The first of the machine's states that agrees with ``values`` and pursues goal ``mode``, or None.

        The machine holds only the states reachable under its strategy, all of
        them winning; a winning state it never reaches is not among them (the
        symbolic strategy has every one).
        """
        found = next((s for s in self.states if s.goal == mode and _agrees(s.values, values)), None)
        return None if found is None else self._entered(found.id, self._input_part(values))

    # -- the concrete form -----------------------------------------------------------

    def is_concrete(self) -> bool:
        """Every state holds every input and every cube names every input (a version 1 machine)."""
        names = set(self._inputs)
        return (all(names <= set(s.values) for s in self.states)
                and all(names <= set(t.inputs) for ts in self.transitions.values() for t in ts))

    def concrete(self, max_states: int | None = None) -> "ExplicitController":
        """The same machine with the inputs spelled out: a state per input valuation a state stands for, reachable
        from the starts, and a successor per input valuation a cube covers (what slugs' format holds).

        Exponential in the free inputs: past ``max_states`` states, a SemplanError.
        """
        if self.is_concrete():
            return self
        domains = [(v.name, domain_values(v)) for v in self.spec.inputs]

        def completions(fixed: Mapping[str, Value]):
            open_ = [(name, values) for name, values in domains if name not in fixed]
            for combo in itertools.product(*(values for _, values in open_)):
                yield {**{k: fixed[k] for k in self._inputs if k in fixed}, **{n: v for (n, _), v in zip(open_, combo)}}

        ids: dict[tuple, int] = {}
        states: list[ControllerState] = []
        queue: list[tuple[int, dict]] = []
        origin: dict[int, int] = {}

        def node(sid: int, inputs: dict) -> int:
            key = (sid, tuple(inputs[k] for k in self._inputs))
            if key not in ids:
                if max_states is not None and len(states) >= max_states:
                    raise SemplanError(f"the concrete form of the controller (a state per input valuation, as "
                                       f"slugs' format holds) has more than {max_states} states; semplan's explicit "
                                       "JSON (--explicit) and the symbolic controller (-o controller.ctrl) leave the "
                                       "free inputs open instead")
                origin[len(states)] = sid
                ids[key] = len(states)
                s = self.state(sid)
                states.append(ControllerState(len(states), {**s.values, **inputs}, s.goal))
                queue.append((sid, inputs))
            return ids[key]

        initial = [node(i, inputs) for i in self.initial_ids for inputs in completions(self.state(i).values)]
        successors: dict[int, list[int]] = {}
        waits: dict[int, dict[int, int]] = {}
        for here, (sid, inputs) in enumerate(queue):
            successors[here] = []
            for t in self.transitions.get(sid, ()):
                for following in completions(t.inputs):
                    there = node(t.target, following)
                    successors[here].append(there)
                    if t.waits is not None:
                        waits.setdefault(here, {})[there] = t.waits
        machine = ExplicitController(self.spec, states, initial, successors, self.semantics, dict(self.stats), waits)
        machine.origin = origin
        return machine

    # -- serialisation -------------------------------------------------------------

    def state_json(self, s: ControllerState) -> dict:
        return {"id": s.id, "goal": s.goal, "values": dict(s.values),
                "transitions": [t.to_json() for t in self.transitions.get(s.id, ())]}

    def to_json(self) -> dict:
        return {
            **machine_header(FORMAT, VERSION, self.spec, self.semantics),
            "initial": list(self.initial_ids),
            "states": [self.state_json(s) for s in self.states],
            "stats": self.stats,
        }

    def estimated_bytes(self, sample: int = 1000) -> int:
        """About how many bytes the JSON file takes (indented as written), from a sample of the states (seeded, so
        the same machine gets the same estimate)."""
        kept = {k: v for k, v in self.stats.items() if not is_measured(k)}
        header = len(json.dumps({**machine_header(FORMAT, VERSION, self.spec, self.semantics), "stats": kept,
                                 "initial": self.initial_ids}, indent=1, default=str))
        if not self.states:
            return header
        picked = random.Random(len(self.states)).sample(self.states, min(sample, len(self.states)))
        texts = [json.dumps(self.state_json(s), indent=1) for s in picked]
        per_state = sum(len(text) + 2 * text.count("\n") + 2 for text in texts) / len(texts)  # nested two levels deep
        return int(header + per_state * len(self.states))

    @classmethod
    def from_json(cls, data: dict, spec: GR1Spec | None = None, source: str = "<controller>") -> "ExplicitController":
        """Read a controller (format version 2, or 1); ``spec`` (when given) supplies the formulas, else only variables
        are known."""
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise SemplanError(f"{source}: not a semplan controller file (missing \"format\": \"{FORMAT}\")")
        version = data.get("version")
        if version not in READABLE_VERSIONS or isinstance(version, bool):
            raise SemplanError(f"{source}: controller format version {version!r} is not supported "
                               f"(this semplan reads versions {', '.join(map(str, READABLE_VERSIONS))})")
        try:
            variables = tuple(variable_from_json(v) for v in data["variables"])
            if spec is None:
                spec = GR1Spec(variables=variables, name=data.get("spec", ""))
            else:
                check_same_variables(spec, variables, source)
            states = [ControllerState(_whole(s["id"]), dict(s["values"]), _whole(s.get("goal", 0))) for s in data["states"]]
            initial = [_whole(i) for i in data["initial"]]
            if version == 1:
                successors = {_whole(s["id"]): [_whole(t) for t in s["successors"]] for s in data["states"]}
                waits = {_whole(s["id"]): _wait_labels(s["waits"]) for s in data["states"] if s.get("waits")}
                transitions = None
            else:
                transitions = {_whole(s["id"]): [_transition(t) for t in s["transitions"]] for s in data["states"]}
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise SemplanError(f"{source}: malformed controller file ({exc.__class__.__name__}: {exc})") from None
        known = {s.id for s in states}
        if len(known) != len(states):
            seen: set[int] = set()
            twice = next(s.id for s in states if s.id in seen or seen.add(s.id))
            raise SemplanError(f"{source}: state id {twice} is used by more than one state")
        if version == 1:
            dangling = [t for ts in successors.values() for t in ts if t not in known]
            for sid, labels in waits.items():
                odd = next(((t, i) for t, i in labels.items() if t not in successors.get(sid, ())), None)
                if odd is not None:
                    raise SemplanError(f"{source}: state {sid} says its move to {odd[0]} waits for assumption {odd[1]}, "
                                       "which is not one of its successors")
        else:
            dangling = [t.target for ts in transitions.values() for t in ts if t.target not in known]
        dangling += [i for i in initial if i not in known]
        if dangling:
            raise SemplanError(f"{source}: controller refers to unknown state {dangling[0]}")
        controller = cls(spec, states, initial, successors if version == 1 else None, data.get("semantics", "default"),
                         data.get("stats", {}), waits if version == 1 else None, transitions)
        problem = next(iter(controller.transition_problems()), None)
        if problem:
            raise SemplanError(f"{source}: {problem}")
        return controller

    def transition_problems(self) -> list[str]:
        """What makes transitions unreadable: cubes over unknown names, waits for no assumption of the spec, a cube
        that gives an input another value than the state it goes to holds."""
        spec = self.spec
        inputs = set(self._inputs)
        assumptions = max(1, len(spec.env_liveness)) if spec.env_liveness or spec.sys_liveness else None
        problems = []
        for sid, ts in self.transitions.items():
            for t in ts:
                unknown = sorted(set(t.inputs) - inputs)
                if unknown:
                    problems.append(f"state {sid} has a transition on {', '.join(unknown)}, which "
                                    f"{'is not an input' if len(unknown) == 1 else 'are not inputs'} of the spec")
                elif t.waits is not None and (t.waits < 0 or (assumptions is not None and t.waits >= assumptions)):
                    problems.append(f"state {sid} says its move to {t.target} waits for assumption {t.waits}, "
                                    "which is not one of the spec's assumptions")
                elif t.target in self._index and not _agrees(t.inputs, self.state(t.target).values):
                    clash = next(k for k, v in t.inputs.items() if self.state(t.target).values.get(k, v) != v)
                    problems.append(f"state {sid} moves on {clash}={t.inputs[clash]!r} to state {t.target}, which "
                                    f"holds {clash}={self.state(t.target).values[clash]!r}")
        return problems

    @classmethod
    def load(cls, path: str, spec: GR1Spec | None = None) -> "ExplicitController":
        return cls.from_json(read_json_document(path), spec, source=path)


def domain_values(v: Variable) -> list[Value]:
    if isinstance(v.domain, EnumDomain):
        return list(v.domain.values)
    if isinstance(v.domain, IntDomain):
        return list(range(v.domain.low, v.domain.high + 1))
    return [False, True]


def _transition(value) -> Transition:
    """A transition as written: ``{"inputs": {name: value, ...}, "to": id}``, with ``"waits": i`` when the move waits."""
    if not isinstance(value, dict) or not isinstance(value.get("inputs"), dict):
        raise TypeError(f"transition {json.dumps(value)[:60]} has no \"inputs\" object")
    waits = value.get("waits")
    return Transition(dict(value["inputs"]), _whole(value["to"]), None if waits is None else _whole(waits))


def read_json_document(path: str) -> object:
    """A controller file's JSON document; unreadable files, bad or too deeply nested JSON are input errors."""
    text = read_user_file(path, kind="controller")
    try:
        return json.loads(text)
    except RecursionError:
        raise SemplanError(f"{path}: not a controller file (its JSON is nested too deeply)") from None
    except json.JSONDecodeError as exc:
        raise SemplanError(Diagnostic(f"invalid JSON: {exc.msg}", SourceSpan(path, exc.lineno, exc.colno))) from None
    except ValueError:  # json's int() of a number over Python's digit limit, with no position
        raise SemplanError(_too_long_number(path, text)) from None


def _too_long_number(path: str, text: str) -> Diagnostic:
    """Where the number json refused to convert is: the first one of more digits than Python converts."""
    limit = sys.get_int_max_str_digits()
    found = re.search(rf"[0-9]{{{limit + 1},}}", text)
    start = found.start() if found else 0
    line, col = text.count("\n", 0, start) + 1, start - text.rfind("\n", 0, start)
    return Diagnostic(f"invalid JSON: a number of more than {limit:,} digits", SourceSpan(path, line, col))


def _wait_labels(value) -> dict[int, int]:
    """A state's ``waits`` as written: successor id (a JSON key) -> the index of the assumption its move waits for."""
    if not isinstance(value, dict):
        raise TypeError(f"waits is {json.dumps(value)[:40]}, not an object")
    return {_whole(int(t)): _whole(i) for t, i in value.items()}


def _whole(value) -> int:
    """A state id or goal index as written in a controller file: an integer (``1e400`` or ``2.5`` is not one)."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"{str(value)[:40]!r} is not a whole number")
    return value


def check_same_variables(spec: GR1Spec, declared: tuple[Variable, ...], source: str) -> None:
    """A controller file names the variables it was made for; they must be the spec's."""
    ours = {v.name: (v.owner, v.domain) for v in spec.variables}
    theirs = {v.name: (v.owner, v.domain) for v in declared}
    if ours == theirs:
        return
    missing = sorted(set(ours) - set(theirs))
    extra = sorted(set(theirs) - set(ours))
    changed = sorted(n for n in set(ours) & set(theirs) if ours[n] != theirs[n])
    problems = [f"lacks {', '.join(missing)}"] if missing else []
    problems += [f"has {', '.join(extra)}, which the spec does not declare"] if extra else []
    problems += [f"declares {', '.join(changed)} with another owner or domain"] if changed else []
    raise SemplanError(f"{source}: the controller was made for other variables than the spec's: it {'; it '.join(problems)}")


def is_measured(stat: str) -> bool:
    """Whether a stat is a measurement (seconds, peak memory), which a machine file leaves out so that two solves
    of one spec write the same bytes (docs/synthesis.md)."""
    return stat.endswith("_seconds") or stat == "peak_rss_mb"


def machine_header(fmt: str, version: int, spec: GR1Spec, semantics: str) -> dict:
    """The fields every machine file (controller, counterstrategy) opens with, so readers of one read the other."""
    return {
        "format": fmt,
        "version": version,
        "spec": spec.name,
        "semantics": semantics,
        "variables": [variable_to_json(v) for v in spec.variables],
        "goals": [c.text for c in spec.sys_liveness],
    }


def variable_to_json(v: Variable) -> dict:
    if isinstance(v.domain, EnumDomain):
        domain = {"kind": "enum", "values": list(v.domain.values)}
    elif isinstance(v.domain, IntDomain):
        domain = {"kind": "int", "low": v.domain.low, "high": v.domain.high}
    else:
        domain = {"kind": "bool"}
    return {"name": v.name, "owner": v.owner, "role": v.role, "domain": domain, "verb": v.verb, "target": v.target}


def variable_from_json(d: dict) -> Variable:
    kind = d["domain"]["kind"]
    if kind == "enum":
        domain = EnumDomain(tuple(d["domain"]["values"]))
    elif kind == "int":
        domain = IntDomain(_whole(d["domain"]["low"]), _whole(d["domain"]["high"]))
        if not 1 <= domain.size() <= MAX_INT_DOMAIN_VALUES:
            raise ValueError(f"the domain {domain.low}..{domain.high} of {d['name']!r} is empty or has more than "
                             f"{MAX_INT_DOMAIN_VALUES:,} values")
    elif kind == "bool":
        domain = BoolDomain()
    else:
        raise ValueError(f"unknown domain kind {kind!r}")
    return Variable(d["name"], d["owner"], domain, d.get("role", "variable"), d.get("verb"), d.get("target"))


def describe_state(spec: GR1Spec, values: Mapping[str, Value]) -> list[str]:
    """A state in the spec's own words: where the robot is, what it does, what it senses."""
    words: list[str] = []
    for v in spec.variables:
        value = values.get(v.name)
        if v.role == "location":
            words.append(f"in {value}")
        elif v.role == "action" and value:
            words.append(f"{v.verb} {v.target}" if v.verb else v.name)
        elif v.role == "openable":
            words.append(f"{v.target} {'open' if value else 'closed'}")
        elif v.is_bool:
            if value:
                words.append(v.name)
        else:
            words.append(f"{v.name}={value}")
    return words
