"""Scenario files: what the environment does during a run (the format is in docs/simulation.md).

A scenario scripts the world around the robot: a person who stands somewhere
and closes doors, sensors that change, objects that move, grabs that fail.
It is read with the safe YAML composer, so every error points at the file,
line and column of the offending node; names are checked against the spec and
the floorplan before the run starts.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from pathlib import Path

from yaml.nodes import Node, ScalarNode

from semplan.errors import QuotesItsText, SourceSpan, read_user_file
from semplan.execution.world import SimWorld
from semplan.logic.expr import Value
from semplan.logic.gr1 import GR1Spec, in_domain
from semplan.world.model import Floorplan
from semplan.world.yamlnodes import YamlSource, suggest

TRIGGERS = ("at_time", "at_step", "after_passing", "robot_enters", "robot_leaves")
EFFECTS = ("close", "open", "set", "move_object", "move_person")
#: actions a fault can make fail: on objects, and on doors and containers
FAULTY_VERBS = ("grab", "drop", "open", "close")
#: the key that names any other action of the spec, a timed one: ``{action: radio}``, ``{action: "wave bedroom"}``
ACTION_KEY = "action"
#: the target of a delay on every move, whatever region it goes to
ANY_MOVE = "any"
#: what a delay says besides the action it holds up
DELAY_KEYS = ("seconds", "attempts", "at_steps")


@dataclass(frozen=True)
class Trigger:
    """When an event fires: ``kind`` is one of TRIGGERS, ``value`` a time, step, door or region."""

    kind: str
    value: float | int | str
    span: SourceSpan | None = None

    def describe(self) -> str:
        words = {
            "at_time": "at t={}s",
            "at_step": "at step {}",
            "after_passing": "after the robot passed {}",
            "robot_enters": "when the robot enters {}",
            "robot_leaves": "when the robot leaves {}",
        }
        return words[self.kind].format(self.value)


@dataclass(frozen=True)
class Effect:
    """What an event does: ``kind`` is one of EFFECTS; ``name``/``value`` say to what."""

    kind: str
    name: str | None
    value: Value | None = None
    span: SourceSpan | None = None

    def apply(self, world: SimWorld) -> str:
        """Change the world; returns the event in words."""
        if self.kind in ("close", "open"):
            world.set_open(self.name, self.kind == "open")
            return f"the person {'opens' if self.kind == 'open' else 'closes'} {self.name}"
        if self.kind == "set":
            world.scripted[self.name] = self.value
            return f"{self.name} becomes {str(self.value).lower() if isinstance(self.value, bool) else self.value}"
        if self.kind == "move_object":
            world.place_object(self.name, str(self.value))
            return f"{self.name} is moved to {self.value}"
        world.move_person(self.name)
        return f"the person goes to {self.name}"


@dataclass(frozen=True)
class Event:
    trigger: Trigger
    effects: tuple[Effect, ...]


@dataclass(frozen=True)
class Fault:
    """Action ``verb`` on ``target`` fails: the first ``times`` attempts, always, or with ``probability``."""

    verb: str
    target: str | None
    times: int | None = None
    always: bool = False
    probability: float | None = None
    span: SourceSpan | None = None


@dataclass(frozen=True)
class Delay:
    """``verb target`` takes ``seconds`` longer: at every attempt, or at the given ``attempts`` (counted from 1),
    or at attempts made in the given steps; ``move any`` holds up every move."""

    verb: str
    target: str | None
    seconds: float
    attempts: tuple[int, ...] | None = None
    at_steps: tuple[int, ...] | None = None
    span: SourceSpan | None = None

    def holds_up(self, attempt: int, step: int) -> bool:
        if self.attempts is not None:
            return attempt in self.attempts
        return self.at_steps is None or step in self.at_steps


@dataclass(frozen=True)
class LateReport:
    """Changes of the input ``sensor`` reach the controller ``steps_late`` samplings after they happened:
    every change, or the given ``changes`` (counted from 1)."""

    sensor: str
    steps_late: int
    changes: tuple[int, ...] | None = None
    span: SourceSpan | None = None


@dataclass(frozen=True)
class Scenario(QuotesItsText):
    name: str = ""
    description: str = ""
    person: str | None = None
    person_span: SourceSpan | None = None
    #: scripted input -> initial value (with the span of each entry)
    sensors: dict[str, Value] = field(default_factory=dict)
    sensor_spans: dict[str, SourceSpan] = field(default_factory=dict)
    events: tuple[Event, ...] = ()
    faults: tuple[Fault, ...] = ()
    delays: tuple[Delay, ...] = ()
    late_reports: tuple[LateReport, ...] = ()
    path: str | None = None
    text: str | None = field(default=None, repr=False, compare=False)


def load_scenario(path: str) -> Scenario:
    return parse_scenario(read_user_file(path, kind="scenario"), path)


def parse_scenario(text: str, filename: str = "<scenario>") -> Scenario:
    """Parse the YAML of a scenario; names are checked later by :func:`check_scenario`."""
    src = YamlSource(filename, text)
    root = src.compose()
    if root is None:
        return Scenario(path=filename, text=text)
    top = src.mapping(root, "the scenario",
                      ("name", "description", "person", "sensors", "events", "faults", "delays", "late_reports"))
    person = src.string(top["person"], "person") if "person" in top else None
    sensors: dict[str, Value] = {}
    sensor_spans: dict[str, SourceSpan] = {}
    if "sensors" in top:
        for name, key_node, node in src.entries(top["sensors"], "sensors"):
            sensors[name] = _scalar(src, node, f"the value of sensor '{name}'")
            sensor_spans[name] = src.span(key_node)
    events = tuple(_event(src, node, i) for i, node in enumerate(src.sequence(top["events"], "events"))) if "events" in top else ()
    faults = tuple(_fault(src, node) for node in src.sequence(top["faults"], "faults")) if "faults" in top else ()
    delays = tuple(_delay(src, node) for node in src.sequence(top["delays"], "delays")) if "delays" in top else ()
    late = tuple(_late(src, node) for node in src.sequence(top["late_reports"], "late_reports")) if "late_reports" in top else ()
    return Scenario(
        name=src.string(top["name"], "name") if "name" in top else Path(filename).stem,
        description=src.string(top["description"], "description") if "description" in top else "",
        person=person,
        person_span=src.span(top["person"]) if "person" in top else None,
        sensors=sensors,
        sensor_spans=sensor_spans,
        events=events,
        faults=faults,
        delays=delays,
        late_reports=late,
        path=filename,
        text=text,
    )


def _scalar(src: YamlSource, node: Node, what: str) -> Value:
    if isinstance(node, ScalarNode):
        if node.tag.endswith(":bool"):
            return src.boolean(node, what)
        if node.tag.endswith(":int"):
            return int(src.number(node, what))
        if node.tag.endswith(":str"):
            return node.value
    raise src.error(node, f"{what} must be true, false, a number or a name, not {src.describe(node)}")


def _event(src: YamlSource, node: Node, index: int) -> Event:
    what = f"event {index + 1}"
    entries = src.mapping(node, what, ("when",) + EFFECTS, required=("when",))
    when = src.mapping(entries["when"], f"the 'when' of {what}", TRIGGERS)
    if len(when) != 1:
        raise src.error(entries["when"], f"the 'when' of {what} needs exactly one of: {', '.join(TRIGGERS)}")
    kind, value_node = next(iter(when.items()))
    if kind == "at_time":
        value: float | int | str = src.number(value_node, "at_time")
        if value < 0:
            raise src.error(value_node, "at_time must not be negative")
    elif kind == "at_step":
        value = src.number(value_node, "at_step")
        if value < 0 or value != int(value):
            raise src.error(value_node, "at_step must be a whole number >= 0")
        value = int(value)
    else:
        value = src.string(value_node, kind)
    trigger = Trigger(kind, value, src.span(value_node))
    effects: list[Effect] = []
    for key in EFFECTS:
        if key not in entries:
            continue
        effect_node = entries[key]
        if key in ("close", "open", "move_person"):
            effects.append(Effect(key, src.string(effect_node, key), span=src.span(effect_node)))
        else:
            for name, key_node, value_node in src.entries(effect_node, key):
                span = src.span(key_node)
                if key == "move_object":
                    effects.append(Effect(key, name, src.string(value_node, f"where {name} goes"), span))
                else:
                    effects.append(Effect(key, name, _scalar(src, value_node, f"the value of {name}"), span))
    if not effects:
        raise src.error(node, f"{what} does nothing", hint=f"give one of: {', '.join(EFFECTS)}")
    return Event(trigger, tuple(effects))


def faulty_action(src: YamlSource, node: Node, entries: dict[str, Node], what: str) -> tuple[str, str | None, SourceSpan]:
    """The action a fault names: ``grab: beer`` (a verb of FAULTY_VERBS and its target), or ``action: radio``
    (any action, a verb and its target, if it has one: a timed action of the house)."""
    named = [v for v in FAULTY_VERBS + (ACTION_KEY,) if v in entries]
    if len(named) != 1:
        raise src.error(node, f"{what} names one action", hint="e.g. 'grab: beer', or 'action: radio' for any other")
    text = src.string(entries[named[0]], named[0])
    span = src.span(entries[named[0]])
    return (*_named_action(named[0], text), span)


def action_entry(verb: str, target: str | None) -> dict[str, str]:
    """How a scenario names ``verb target``: by its verb when a fault or delay has a key for it, else ``action:``."""
    if target is not None and (verb in FAULTY_VERBS or verb == "move" or _has_primitive(verb)):
        return {verb: target}
    return {ACTION_KEY: verb if target is None else f"{verb} {target}"}


def _has_primitive(verb: str) -> bool:
    from semplan.execution.primitives import known_verbs  # the registry imports this module

    return verb in known_verbs()


def _fault(src: YamlSource, node: Node) -> Fault:
    entries = src.mapping(node, "a fault", FAULTY_VERBS + (ACTION_KEY, "fails", "probability"))
    verb, target, span = faulty_action(src, node, entries, "a fault")
    if ("fails" in entries) == ("probability" in entries):
        raise src.error(node, "a fault needs either 'fails' (always, or how many first attempts) or 'probability'")
    if "probability" in entries:
        p = src.number(entries["probability"], "probability")
        if not 0.0 <= p <= 1.0:
            raise src.error(entries["probability"], f"probability must be between 0 and 1, not {p:g}")
        return Fault(verb, target, probability=p, span=span)
    fails = entries["fails"]
    if isinstance(fails, ScalarNode) and fails.tag.endswith(":str") and fails.value == "always":
        return Fault(verb, target, always=True, span=span)
    times = src.number(fails, "fails") if isinstance(fails, ScalarNode) and fails.tag.endswith(":int") else None
    if times is None or times < 0:
        raise src.error(fails, "fails must be 'always' or a whole number of first attempts >= 0")
    return Fault(verb, target, times=int(times), span=span)


def action_key(src: YamlSource, node: Node, what: str, options: tuple[str, ...]) -> tuple[str, str | None, SourceSpan, dict[str, Node]]:
    """The action an entry names by its verb (``{grab: beer, ...}``, ``{move: kitchen, ...}``) and its other keys.

    The verbs are ``move`` and those with a primitive (docs/simulation.md);
    whether the spec has the action is checked by :func:`check_action`.
    """
    from semplan.execution.primitives import known_verbs  # the registry imports this module

    verbs = ("move",) + tuple(v for v in known_verbs() if v not in ("move", "stay"))
    entries = src.mapping(node, what, verbs + (ACTION_KEY,) + options)
    named = [v for v in verbs + (ACTION_KEY,) if v in entries]
    if len(named) != 1:
        raise src.error(node, f"{what} names one action",
                        hint="e.g. 'grab: beer', 'open: fridge_door', 'move: any', 'action: radio'")
    target = entries[named[0]]
    return (*_named_action(named[0], src.string(target, named[0])), src.span(target), entries)


def _named_action(key: str, text: str) -> tuple[str, str | None]:
    """``grab: beer`` is (grab, beer); ``action: radio`` (radio, None), ``action: wave hall`` (wave, hall)."""
    if key != ACTION_KEY:
        return key, text
    verb, _, target = text.strip().partition(" ")
    return verb, target.strip() or None


def _whole_numbers(src: YamlSource, node: Node, what: str, low: int) -> tuple[int, ...]:
    values = []
    for item in src.sequence(node, what):
        value = src.number(item, what)
        if value != int(value) or value < low:
            raise src.error(item, f"{what} are whole numbers >= {low}, not {item.value}")
        values.append(int(value))
    if not values:
        raise src.error(node, f"{what} must not be empty", hint=f"leave the key out to mean all {what}")
    return tuple(values)


def _delay(src: YamlSource, node: Node) -> Delay:
    verb, target, span, entries = action_key(src, node, "a delay", DELAY_KEYS)
    if "seconds" not in entries:
        raise src.error(node, "a delay needs the key 'seconds' (how much longer the action takes)")
    seconds = src.number(entries["seconds"], "seconds")
    if seconds <= 0:
        raise src.error(entries["seconds"], f"the seconds of a delay must be positive, not {seconds:g}")
    if "attempts" in entries and "at_steps" in entries:
        raise src.error(entries["at_steps"], "a delay gives either 'attempts' or 'at_steps', not both")
    attempts = _whole_numbers(src, entries["attempts"], "attempts", 1) if "attempts" in entries else None
    at_steps = _whole_numbers(src, entries["at_steps"], "at_steps", 0) if "at_steps" in entries else None
    return Delay(verb, target, seconds, attempts, at_steps, span)


def _late(src: YamlSource, node: Node) -> LateReport:
    entries = src.mapping(node, "a late report", ("sensor", "steps_late", "changes"), required=("sensor", "steps_late"))
    late = src.number(entries["steps_late"], "steps_late")
    if late != int(late) or late < 1:
        raise src.error(entries["steps_late"], f"steps_late is a whole number of samplings >= 1, not {entries['steps_late'].value}")
    changes = _whole_numbers(src, entries["changes"], "changes", 1) if "changes" in entries else None
    return LateReport(src.string(entries["sensor"], "sensor"), int(late), changes, src.span(entries["sensor"]))


def check_action(source: QuotesItsText, verb: str, target: str | None, span: SourceSpan | None, spec: GR1Spec,
                 floorplan: Floorplan) -> None:
    """``verb target`` is something the robot of ``spec`` does: a move into a region of the map (or ``move any``),
    or one of the spec's actions."""
    if verb == "move":
        if target != ANY_MOVE and target not in floorplan.region_names:
            raise source.error(span, f"unknown region '{target}'",
                               suggest(target, [ANY_MOVE, *floorplan.region_names], "'any' or a region"))
        return
    targets = [v.target for v in spec.variables if v.role == "action" and v.verb == verb]
    if target not in targets:
        words = verb if target is None else f"{verb} {target}"
        actions = [f"{v.verb} {v.target}" if v.target else v.verb for v in spec.variables if v.role == "action"]
        named = [t for t in targets if t is not None]
        hint = suggest(target or "", named, f"{verb} targets of the spec") if named else suggest(words, actions, "the spec's actions")
        raise source.error(span, f"the spec has no action '{words}'", hint)


def check_reported_input(source: QuotesItsText, name: str, span: SourceSpan | None, spec: GR1Spec) -> None:
    """``name`` is an input the controller of ``spec`` reads, so a report of it can be late."""
    left_out = {v["name"]: v["why"] for v in spec.metadata.get("left_out", [])}
    if name in left_out:
        raise source.error(span, f"'{name}' is not an input of the compiled spec: it was left out ({left_out[name]})",
                           hint="the controller never reads it, so its reports cannot be late")
    inputs = [v.name for v in spec.inputs]
    if name not in inputs:
        raise source.error(span, f"unknown sensor '{name}'", suggest(name, inputs))


def check_scenario(scenario: Scenario, spec: GR1Spec, floorplan: Floorplan) -> None:
    """Every name the scenario uses exists, and it scripts only what the world does not compute."""
    regions = set(floorplan.region_names)
    doors_and_containers = set(floorplan.openables)
    objects = {o.name for o in floorplan.objects} | {h for c in floorplan.containers for h in c.holds}
    probe = SimWorld.initial(floorplan)
    inputs = {v.name: v for v in spec.inputs}

    def known(name: str, pool: set[str], what: str, span: SourceSpan | None) -> None:
        if name not in pool:
            raise scenario.error(span, f"unknown {what} '{name}'", suggest(name, sorted(pool)))

    left_out = {v["name"]: v["why"] for v in spec.metadata.get("left_out", [])}

    def scripted_input(name: str, value: Value, span: SourceSpan | None) -> None:
        if name in left_out:
            raise scenario.error(
                span,
                f"'{name}' is not an input of the compiled spec: it was left out ({left_out[name]})",
                hint="a scenario sets only inputs the spec reads; 'semplan check syntax' lists what was left out",
            )
        known(name, set(inputs), "sensor", span)
        variable = inputs[name]
        if probe.computed_sensor(variable) is not None:
            raise scenario.error(
                span,
                f"'{name}' is computed by the simulated world and cannot be set",
                hint="change the world instead: open/close a door, move_object, move_person",
            )
        if not in_domain(variable, value):
            raise scenario.error(span, f"{value!r} is not a value of '{name}'")

    if scenario.person is not None:
        known(scenario.person, regions, "region", scenario.person_span)
    for name, value in scenario.sensors.items():
        scripted_input(name, value, scenario.sensor_spans.get(name))
    for event in scenario.events:
        trigger = event.trigger
        if trigger.kind == "after_passing":
            known(str(trigger.value), {d.name for d in floorplan.doors}, "door", trigger.span)
        elif trigger.kind in ("robot_enters", "robot_leaves"):
            known(str(trigger.value), regions, "region", trigger.span)
        for effect in event.effects:
            if effect.kind in ("close", "open"):
                known(effect.name, doors_and_containers, "door or container", effect.span)
            elif effect.kind == "move_person":
                known(effect.name, regions, "region", effect.span)
            elif effect.kind == "move_object":
                known(effect.name, objects, "object", effect.span)
                known(str(effect.value), regions | {c.name for c in floorplan.containers}, "region or container", effect.span)
            else:
                scripted_input(effect.name, effect.value, effect.span)
    for fault in scenario.faults:
        if fault.verb not in FAULTY_VERBS or fault.target is None:
            check_action(scenario, fault.verb, fault.target, fault.span, spec, floorplan)
        elif fault.verb in ("grab", "drop"):
            known(fault.target, objects, "object", fault.span)
        else:
            known(fault.target, doors_and_containers, "door or container", fault.span)
    for delay in scenario.delays:
        check_action(scenario, delay.verb, delay.target, delay.span, spec, floorplan)
    for late in scenario.late_reports:
        check_reported_input(scenario, late.sensor, late.span, spec)


class ScenarioRuntime:
    """The scenario while it plays: events still to come, attempts counted, the run's random stream."""

    def __init__(self, scenario: Scenario, seed: int):
        self.scenario = scenario
        self.pending: list[Event] = list(scenario.events)
        self.rng = random.Random(seed)
        self.attempts: dict[tuple[str, str], int] = {}
        #: attempts at each action so far, every try counted (a delay's attempts); ("move", ANY_MOVE) counts all moves
        self.tries: dict[tuple[str, str | None], int] = {}
        #: doors the robot has crossed and moved clear of since the run began
        self.passed: set[str] = set()
        #: what the controller is told of the inputs whose reports are late; None when none are
        self.reports = LateReports(scenario.late_reports) if scenario.late_reports else None

    def start(self, world: SimWorld) -> None:
        world.person = self.scenario.person
        world.scripted.update(self.scenario.sensors)

    def fire(self, world: SimWorld, step: int, entered: str | None = None, left: str | None = None) -> list[str]:
        """Apply every pending event whose trigger holds now; returns what happened, in words."""
        happened: list[str] = []
        for event in list(self.pending):
            if self._due(event.trigger, world, step, entered, left):
                self.pending.remove(event)
                happened.extend(f"{effect.apply(world)} ({event.trigger.describe()})" for effect in event.effects)
        return happened

    def _due(self, trigger: Trigger, world: SimWorld, step: int, entered: str | None, left: str | None) -> bool:
        if trigger.kind == "at_time":
            return world.time >= float(trigger.value) - 1e-9
        if trigger.kind == "at_step":
            return step >= int(trigger.value)
        if trigger.kind == "after_passing":
            return trigger.value in self.passed
        if trigger.kind == "robot_enters":
            return entered == trigger.value
        return left == trigger.value

    def next_time_event(self) -> float | None:
        times = [float(e.trigger.value) for e in self.pending if e.trigger.kind == "at_time"]
        return min(times) if times else None

    def attempt_fails(self, verb: str, target: str) -> bool:
        """Whether this attempt at ``verb target`` fails; counts the attempt."""
        key = (verb, target)
        self.attempts[key] = self.attempts.get(key, 0) + 1
        for fault in self.scenario.faults:
            if (fault.verb, fault.target) != key:
                continue
            if fault.always:
                return True
            if fault.times is not None:
                return self.attempts[key] <= fault.times
            return self.rng.random() < fault.probability
        return False


    def delay(self, verb: str, target: str | None, step: int) -> float:
        """The seconds this attempt at ``verb target`` (in ``step``) is held up; counts the attempt."""
        if not self.scenario.delays:
            return 0.0
        keys = [(verb, target)] + ([(verb, ANY_MOVE)] if verb == "move" else [])
        for key in keys:
            self.tries[key] = self.tries.get(key, 0) + 1
        return sum(
            d.seconds for d in self.scenario.delays
            for key in keys if (d.verb, d.target) == key and d.holds_up(self.tries[key], step)
        )


@dataclass(frozen=True)
class _Channel:
    """One late-reported input after a sampling: the world's value, what the controller was told, the reports under way."""

    truth: Value
    told: Value
    #: changes of the world's value seen so far
    changes: int = 0
    #: (sampling at which the controller is told, value), oldest first
    under_way: tuple[tuple[int, Value], ...] = ()


class LateReports:
    """The inputs a scenario reports late, sampling by sampling (docs/simulation.md, "Late sensor reports").

    A change is what the world's value did between two samplings; the
    controller is told of change *c* ``steps_late`` samplings after the
    sampling that saw it, and in order: a report never overtakes an earlier
    one, as on one message channel. :meth:`report` may be called more than
    once per sampling (a served house republishes); the last call of a
    sampling is the one that counts when the next begins.
    """

    def __init__(self, reports: tuple[LateReport, ...]):
        self.rules: dict[str, list[LateReport]] = {}
        for report in reports:
            self.rules.setdefault(report.sensor, []).append(report)
        #: the channels after the last finished sampling, and the sampling being taken with its channels
        self._done: dict[str, _Channel] = {}
        self._taking: tuple[int, dict[str, _Channel]] | None = None
        #: the world's value of every input the controller was told otherwise at the last sampling
        self.stale: dict[str, Value] = {}

    def lateness(self, sensor: str, change: int) -> int:
        return next((r.steps_late for r in self.rules[sensor] if r.changes is None or change in r.changes), 0)

    def report(self, values: dict[str, Value], sampling: int) -> dict[str, Value]:
        """``values`` (the world's, read at ``sampling``) as the controller is told them."""
        if self._taking is not None and self._taking[0] != sampling:
            self._done = self._taking[1]
        channels = {}
        for name in self.rules:
            if name in values:
                channels[name] = self._advance(name, self._done.get(name), values[name], sampling)
        self._taking = (sampling, channels)
        told = dict(values)
        for name, channel in channels.items():
            told[name] = channel.told
        self.stale = {name: c.truth for name, c in channels.items() if c.told != c.truth}
        return told

    def _advance(self, name: str, channel: _Channel | None, truth: Value, sampling: int) -> _Channel:
        if channel is None:
            return _Channel(truth, truth)
        changes, under_way = channel.changes, channel.under_way
        if truth != channel.truth:
            changes += 1
            due = sampling + self.lateness(name, changes)
            if under_way:
                due = max(due, under_way[-1][0])
            under_way += ((due, truth),)
        told = channel.told
        while under_way and under_way[0][0] <= sampling:
            told, under_way = under_way[0][1], under_way[1:]
        return _Channel(truth, told, changes, under_way)

    def pending(self) -> bool:
        """Some change has not reached the controller yet."""
        return self._taking is not None and any(c.under_way for c in self._taking[1].values())
