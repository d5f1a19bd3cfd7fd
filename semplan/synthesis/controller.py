"""Controllers as the executor sees them, and the explicit (Mealy machine) form.

A controller state is an assignment of every variable plus the index of the
system goal being pursued. The explicit controller keeps, per state, one
successor for each environment input the assumptions allow; ``successor``
picks the one that matches what the sensors report.
"""

from __future__ import annotations

import json
import re
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol

from semplan.errors import Diagnostic, SemplanError, SourceSpan, read_user_file
from semplan.logic.expr import Value
from semplan.logic.gr1 import MAX_INT_DOMAIN_VALUES, BoolDomain, EnumDomain, GR1Spec, IntDomain, Variable

FORMAT = "semplan-controller"
VERSION = 1
#: the state cap of explicit extraction unless the caller sets another
DEFAULT_MAX_STATES = 100_000


@dataclass(frozen=True)
class ControllerState:
    id: int
    values: Mapping[str, Value]
    goal: int = 0


class Strategy(Protocol):
    spec: GR1Spec

    def initial(self, inputs: Mapping[str, Value]) -> ControllerState | None: ...

    def successor(self, state: ControllerState, inputs: Mapping[str, Value]) -> ControllerState | None: ...

    def reenter(self, values: Mapping[str, Value], mode: int) -> ControllerState | None:
        """A winning state agreeing with ``values`` that pursues goal ``mode``, or None (docs/simulation.md, "Re-entry")."""
        ...


def _matches(values: Mapping[str, Value], inputs: Mapping[str, Value]) -> bool:
    return all(values.get(k) == v for k, v in inputs.items())


@dataclass
class ExplicitController:
    """A Mealy machine over the states reachable under the strategy."""

    spec: GR1Spec
    states: list[ControllerState]
    initial_ids: list[int]
    successors: dict[int, list[int]]
    #: "default" or "robotics" initial-condition semantics the controller was synthesized under
    semantics: str = "default"
    #: timings and sizes, for reports
    stats: dict = field(default_factory=dict)
    #: per state, the successors its strategy chose waiting, each with the liveness assumption (index) it waits for
    waits: dict[int, dict[int, int]] = field(default_factory=dict)

    def state(self, state_id: int) -> ControllerState:
        return self.states[self._index[state_id]]

    def __post_init__(self) -> None:
        self._index = {s.id: i for i, s in enumerate(self.states)}

    def _input_part(self, inputs: Mapping[str, Value]) -> dict[str, Value]:
        names = {v.name for v in self.spec.inputs}
        return {k: v for k, v in inputs.items() if k in names}

    def initial(self, inputs: Mapping[str, Value]) -> ControllerState | None:
        wanted = self._input_part(inputs)
        for sid in self.initial_ids:
            if _matches(self.state(sid).values, wanted):
                return self.state(sid)
        return None

    def successor(self, state: ControllerState, inputs: Mapping[str, Value]) -> ControllerState | None:
        wanted = self._input_part(inputs)
        for sid in self.successors.get(state.id, ()):
            if _matches(self.state(sid).values, wanted):
                return self.state(sid)
        return None

    def waiting_on(self, state: ControllerState, inputs: Mapping[str, Value]) -> int | None:
        """The liveness assumption the move on ``inputs`` from ``state`` waits for, or None (the move makes progress)."""
        following = self.successor(state, inputs)
        return None if following is None else self.waits.get(state.id, {}).get(following.id)

    def reenter(self, values: Mapping[str, Value], mode: int) -> ControllerState | None:
        """The first of the machine's states that agrees with ``values`` and pursues goal ``mode``, or None.

        The machine holds only the states reachable under its strategy, all of
        them winning; a winning state it never reaches is not among them (the
        symbolic strategy has every one).
        """
        return next((s for s in self.states if s.goal == mode and _matches(s.values, values)), None)

    # -- serialisation -------------------------------------------------------------

    def to_json(self) -> dict:
        return {
            **machine_header(FORMAT, VERSION, self.spec, self.semantics),
            "initial": list(self.initial_ids),
            "states": [
                {"id": s.id, "goal": s.goal, "values": dict(s.values), "successors": self.successors.get(s.id, []),
                 **({"waits": {str(t): i for t, i in self.waits[s.id].items()}} if self.waits.get(s.id) else {})}
                for s in self.states
            ],
            "stats": self.stats,
        }

    @classmethod
    def from_json(cls, data: dict, spec: GR1Spec | None = None, source: str = "<controller>") -> "ExplicitController":
        """Read a controller; ``spec`` (when given) supplies the formulas, else only variables are known."""
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise SemplanError(f"{source}: not a semplan controller file (missing \"format\": \"{FORMAT}\")")
        if data.get("version") != VERSION:
            raise SemplanError(f"{source}: controller format version {data.get('version')!r} is not supported")
        try:
            variables = tuple(variable_from_json(v) for v in data["variables"])
            if spec is None:
                spec = GR1Spec(variables=variables, name=data.get("spec", ""))
            else:
                check_same_variables(spec, variables, source)
            states = [ControllerState(_whole(s["id"]), dict(s["values"]), _whole(s.get("goal", 0))) for s in data["states"]]
            successors = {_whole(s["id"]): [_whole(t) for t in s["successors"]] for s in data["states"]}
            initial = [_whole(i) for i in data["initial"]]
            waits = {_whole(s["id"]): _wait_labels(s["waits"]) for s in data["states"] if s.get("waits")}
        except (KeyError, TypeError, ValueError) as exc:
            raise SemplanError(f"{source}: malformed controller file ({exc.__class__.__name__}: {exc})") from None
        known = {s.id for s in states}
        if len(known) != len(states):
            seen: set[int] = set()
            twice = next(s.id for s in states if s.id in seen or seen.add(s.id))
            raise SemplanError(f"{source}: state id {twice} is used by more than one state")
        dangling = [t for ts in successors.values() for t in ts if t not in known] + [i for i in initial if i not in known]
        if dangling:
            raise SemplanError(f"{source}: controller refers to unknown state {dangling[0]}")
        assumptions = max(1, len(spec.env_liveness)) if spec.env_liveness or spec.sys_liveness else None
        for sid, labels in waits.items():
            odd = next(((t, i) for t, i in labels.items() if t not in successors.get(sid, ())
                        or i < 0 or (assumptions is not None and i >= assumptions)), None)
            if odd is not None:
                raise SemplanError(f"{source}: state {sid} says its move to {odd[0]} waits for assumption {odd[1]}, "
                                   "which is not one of its successors and the spec's assumptions")
        return cls(spec, states, initial, successors, data.get("semantics", "default"), data.get("stats", {}), waits)

    @classmethod
    def load(cls, path: str, spec: GR1Spec | None = None) -> "ExplicitController":
        return cls.from_json(read_json_document(path), spec, source=path)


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
