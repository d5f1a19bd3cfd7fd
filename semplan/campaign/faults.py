"""Fault model files: how often the household disturbs the robot (the format is in docs/campaigns.md).

A fault model gives probabilities, not events: per step, the person walks to a
neighbouring room, closes or opens a door, a scripted sensor flips; per
attempt, a grab or an open fails. :mod:`semplan.campaign.generate` draws one
concrete scenario from it per run. The file is read with the safe composer,
and every name is checked against the floorplan and the spec with the
position of the offending node, like scenarios and maps.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from yaml.nodes import Node, ScalarNode

from semplan.errors import QuotesItsText, SourceSpan, read_user_file
from semplan.execution.scenario import ACTION_KEY, FAULTY_VERBS, action_key, check_action, check_reported_input, faulty_action
from semplan.execution.world import SimWorld
from semplan.logic.gr1 import BoolDomain, GR1Spec
from semplan.world.model import Floorplan
from semplan.world.yamlnodes import YamlSource, suggest

#: seconds over which changes given per second are drawn, unless the file says otherwise
DEFAULT_HORIZON = 300.0
#: changes a rate given per second may draw for one run, on average (rate times horizon): each is an
#: event of the run's scenario, so ``per_second: 1e9`` or ``horizon: 1e12`` would never finish drawing
MAX_TIMED_CHANGES = 10_000


@dataclass(frozen=True)
class Rate:
    """How often a change happens: with probability ``per_step`` at each step, or at ``per_second`` on average."""

    per_step: float | None = None
    per_second: float | None = None
    span: SourceSpan | None = None


@dataclass(frozen=True)
class OpenableFaults:
    """A door or container that someone closes and opens at random."""

    name: str
    close: Rate | None = None
    open: Rate | None = None
    #: only while the person stands in a region the door joins (the container's region)
    near_person: bool = False
    span: SourceSpan | None = None


@dataclass(frozen=True)
class PersonModel:
    """Where the person starts (regions with weights) and how often they walk to a neighbouring region."""

    start: tuple[tuple[str, float], ...]
    moves: float = 0.0
    span: SourceSpan | None = None


@dataclass(frozen=True)
class ActionFault:
    """Each attempt at ``verb target`` fails with ``probability`` until the first success."""

    verb: str
    target: str | None
    probability: float
    span: SourceSpan | None = None


@dataclass(frozen=True)
class SensorFaults:
    """A scripted sensor that turns true / false with these per-step probabilities."""

    name: str
    becomes_true: float = 0.0
    becomes_false: float = 0.0
    start: bool = False
    span: SourceSpan | None = None


@dataclass(frozen=True)
class Spread:
    """How many seconds (or samplings): ``fixed`` at ``low``, ``uniform`` between ``low`` and ``high``, or
    ``exponential`` with mean ``low``; ``whole`` draws whole numbers (uniform only)."""

    kind: str
    low: float
    high: float = 0.0
    whole: bool = False

    def draw(self, rng) -> float:
        if self.kind == "fixed":
            return self.low
        if self.kind == "exponential":
            return rng.expovariate(1.0 / self.low)
        return rng.randint(int(self.low), int(self.high)) if self.whole else rng.uniform(self.low, self.high)


@dataclass(frozen=True)
class DelayModel:
    """Each attempt at ``verb target`` (``move any``: each move) is held up with ``probability``, for ``seconds``."""

    verb: str
    target: str | None
    probability: float
    seconds: Spread
    span: SourceSpan | None = None


@dataclass(frozen=True)
class LateModel:
    """Each change of the input ``sensor`` reaches the controller late with ``probability``, ``steps_late`` samplings."""

    sensor: str
    probability: float
    steps_late: Spread
    span: SourceSpan | None = None


@dataclass(frozen=True)
class FaultModel(QuotesItsText):
    name: str = ""
    description: str = ""
    person: PersonModel | None = None
    openables: tuple[OpenableFaults, ...] = ()
    actions: tuple[ActionFault, ...] = ()
    sensors: tuple[SensorFaults, ...] = ()
    delays: tuple[DelayModel, ...] = ()
    late_reports: tuple[LateModel, ...] = ()
    horizon: float = DEFAULT_HORIZON
    path: str | None = None
    text: str | None = field(default=None, repr=False, compare=False)


def load_faults(path: str) -> FaultModel:
    return parse_faults(read_user_file(path, kind="fault model"), path)


def parse_faults(text: str, filename: str = "<faults>") -> FaultModel:
    """Parse a fault model; names are checked later against a spec and a map by :func:`check_faults`."""
    src = YamlSource(filename, text)
    root = src.compose()
    if root is None:
        return FaultModel(name=Path(filename).stem, path=filename, text=text)
    top = src.mapping(root, "the fault model", ("name", "description", "person", "doors", "actions", "sensors", "delays",
                                                "late_reports", "horizon"))
    horizon = DEFAULT_HORIZON
    if "horizon" in top:
        horizon = src.number(top["horizon"], "horizon")
        if horizon <= 0:
            raise src.error(top["horizon"], "horizon (seconds) must be positive")
    model = FaultModel(
        name=src.string(top["name"], "name") if "name" in top else Path(filename).stem,
        description=src.string(top["description"], "description") if "description" in top else "",
        person=_person(src, top["person"]) if "person" in top else None,
        openables=tuple(_openable(src, name, key, node) for name, key, node in src.entries(top["doors"], "doors"))
        if "doors" in top else (),
        actions=tuple(_action(src, node) for node in src.sequence(top["actions"], "actions")) if "actions" in top else (),
        sensors=tuple(_sensor(src, name, key, node) for name, key, node in src.entries(top["sensors"], "sensors"))
        if "sensors" in top else (),
        delays=tuple(_delay(src, node) for node in src.sequence(top["delays"], "delays")) if "delays" in top else (),
        late_reports=tuple(_late(src, name, key, node) for name, key, node in src.entries(top["late_reports"], "late_reports"))
        if "late_reports" in top else (),
        horizon=horizon,
        path=filename,
        text=text,
    )
    _check_timed_changes(model)
    return model


def _check_timed_changes(model: FaultModel) -> None:
    """The changes given per second draw at most :data:`MAX_TIMED_CHANGES` a run on average, over all doors."""
    rates = [rate for entry in model.openables for rate in (entry.close, entry.open) if rate and rate.per_second]
    per_second = sum(rate.per_second for rate in rates)
    if per_second * model.horizon > MAX_TIMED_CHANGES:
        raise model.error(max(rates, key=lambda rate: rate.per_second).span,
                          f"the changes given per_second draw about {per_second * model.horizon:,.0f} events a run "
                          f"({per_second:g} a second over the horizon of {model.horizon:g} s); at most {MAX_TIMED_CHANGES:,}",
                          hint="lower per_second (this is the largest) or the horizon, in seconds (300 unless the file gives it)")


def _probability(src: YamlSource, node: Node, what: str) -> float:
    p = src.number(node, what)
    if not 0.0 <= p <= 1.0:
        raise src.error(node, f"{what} is a probability, between 0 and 1, not {p:g}")
    return p


def _person(src: YamlSource, node: Node) -> PersonModel:
    entries = src.mapping(node, "person", ("start", "moves"), required=("start",))
    start_node = entries["start"]
    if isinstance(start_node, ScalarNode):
        start = ((src.string(start_node, "the person's start"), 1.0),)
    elif start_node.tag.endswith(":seq"):
        start = tuple((src.string(n, "a start region"), 1.0) for n in src.sequence(start_node, "the person's start"))
    else:
        start = tuple(
            (region, src.number(weight, f"the weight of {region}")) for region, _, weight in src.entries(start_node, "start")
        )
    if not start or any(w < 0 for _, w in start) or sum(w for _, w in start) <= 0:
        raise src.error(start_node, "the person's start needs at least one region with a positive weight")
    moves = _probability(src, entries["moves"], "moves") if "moves" in entries else 0.0
    return PersonModel(start, moves, src.span(start_node))


def _rate(src: YamlSource, node: Node, what: str) -> Rate:
    if isinstance(node, ScalarNode):
        return Rate(per_step=_probability(src, node, what), span=src.span(node))
    entries = src.mapping(node, what, ("per_step", "per_second"))
    if len(entries) != 1:
        raise src.error(node, f"{what} needs exactly one of per_step (a probability) or per_second (a rate)")
    if "per_step" in entries:
        return Rate(per_step=_probability(src, entries["per_step"], f"{what} per_step"), span=src.span(node))
    rate = src.number(entries["per_second"], f"{what} per_second")
    if rate < 0:
        raise src.error(entries["per_second"], f"{what} per_second must not be negative")
    return Rate(per_second=rate, span=src.span(node))


def _openable(src: YamlSource, name: str, key: Node, node: Node) -> OpenableFaults:
    entries = src.mapping(node, f"the faults of {name}", ("close", "open", "near_person"))
    close = _rate(src, entries["close"], f"close of {name}") if "close" in entries else None
    open_ = _rate(src, entries["open"], f"open of {name}") if "open" in entries else None
    near = src.boolean(entries["near_person"], "near_person") if "near_person" in entries else False
    if near and any(r is not None and r.per_second is not None for r in (close, open_)):
        raise src.error(entries["near_person"], "near_person needs changes given per_step",
                        hint="the person's room is known per step, not per second")
    return OpenableFaults(name, close, open_, near, src.span(key))


def _action(src: YamlSource, node: Node) -> ActionFault:
    entries = src.mapping(node, "an action fault", FAULTY_VERBS + (ACTION_KEY, "probability"), required=("probability",))
    verb, target, span = faulty_action(src, node, entries, "an action fault")
    return ActionFault(verb, target, _probability(src, entries["probability"], "probability"), span)


def _sensor(src: YamlSource, name: str, key: Node, node: Node) -> SensorFaults:
    entries = src.mapping(node, f"the faults of sensor {name}", ("becomes_true", "becomes_false", "start"))
    return SensorFaults(
        name,
        _probability(src, entries["becomes_true"], "becomes_true") if "becomes_true" in entries else 0.0,
        _probability(src, entries["becomes_false"], "becomes_false") if "becomes_false" in entries else 0.0,
        src.boolean(entries["start"], "start") if "start" in entries else False,
        src.span(key),
    )


def _spread(src: YamlSource, node: Node, what: str, whole: bool) -> Spread:
    """A number, ``{uniform: [low, high]}`` or (seconds only) ``{exponential: mean}``."""
    kinds = ("uniform",) if whole else ("uniform", "exponential")
    least, words = (1, "a whole number >= 1") if whole else (0, "a number >= 0")

    def amount(number: Node, positive: bool) -> float:
        value = src.number(number, what)
        if value < least or (whole and value != int(value)) or (positive and value <= 0):
            raise src.error(number, f"{what} must be {'positive' if positive and not whole else words}, not {number.value}")
        return value

    if isinstance(node, ScalarNode):
        return Spread("fixed", amount(node, True), whole=whole)
    entries = src.mapping(node, what, kinds)
    if len(entries) != 1:
        raise src.error(node, f"{what} needs a number or exactly one of: {', '.join(kinds)}")
    (kind, value), = entries.items()
    if kind == "exponential":
        return Spread(kind, amount(value, True))
    bounds = src.sequence(value, f"{what} uniform")
    if len(bounds) != 2:
        raise src.error(value, f"{what} uniform needs [low, high]")
    low, high = amount(bounds[0], False), amount(bounds[1], True)
    if high < low:
        raise src.error(value, f"{what} uniform needs low <= high")
    return Spread(kind, low, high, whole)


def _delay(src: YamlSource, node: Node) -> DelayModel:
    verb, target, span, entries = action_key(src, node, "a delay", ("probability", "seconds"))
    for key in ("probability", "seconds"):
        if key not in entries:
            raise src.error(node, f"a delay needs the key '{key}'",
                            hint="e.g. '{grab: beer, probability: 0.2, seconds: {uniform: [1, 5]}}'")
    return DelayModel(verb, target, _probability(src, entries["probability"], "probability"),
                      _spread(src, entries["seconds"], "seconds", whole=False), span)


def _late(src: YamlSource, name: str, key: Node, node: Node) -> LateModel:
    entries = src.mapping(node, f"the entry of {name} in late_reports", ("probability", "steps_late"),
                          required=("probability", "steps_late"))
    return LateModel(name, _probability(src, entries["probability"], "probability"),
                     _spread(src, entries["steps_late"], "steps_late", whole=True), src.span(key))


def check_faults(model: FaultModel, spec: GR1Spec, floorplan: Floorplan) -> None:
    """Every name exists in the map or the spec; only scripted boolean sensors are flipped."""
    regions = list(floorplan.region_names)
    openables = list(floorplan.openables)
    objects = sorted({o.name for o in floorplan.objects} | {h for c in floorplan.containers for h in c.holds})

    def known(name: str, pool: list[str], what: str, span: SourceSpan | None) -> None:
        if name not in pool:
            raise model.error(span, f"unknown {what} '{name}'", suggest(name, pool))

    if model.person is not None:
        for region, _ in model.person.start:
            known(region, regions, "region", model.person.span)
    seen: set[str] = set()
    for entry in model.openables:
        known(entry.name, openables, "door or container", entry.span)
        if entry.near_person and model.person is None:
            raise model.error(entry.span, f"{entry.name} changes only near the person, but the model has no person",
                              hint="add a 'person:' section or drop near_person")
        seen.add(entry.name)
    for fault in model.actions:
        if fault.verb not in FAULTY_VERBS or fault.target is None:
            check_action(model, fault.verb, fault.target, fault.span, spec, floorplan)
        elif fault.verb in ("grab", "drop"):
            known(fault.target, objects, "object", fault.span)
        else:
            known(fault.target, openables, "door or container", fault.span)
    inputs = {v.name: v for v in spec.inputs}
    probe = SimWorld.initial(floorplan)
    for sensor in model.sensors:
        known(sensor.name, sorted(inputs), "sensor", sensor.span)
        variable = inputs[sensor.name]
        if probe.computed_sensor(variable) is not None:
            raise model.error(sensor.span, f"'{sensor.name}' is computed by the simulated world and cannot be flipped",
                              hint="disturb the world instead: doors, the person, action faults")
        if not isinstance(variable.domain, BoolDomain):
            raise model.error(sensor.span, f"'{sensor.name}' is not a boolean sensor; only those can flip")
    for delay in model.delays:
        check_action(model, delay.verb, delay.target, delay.span, spec, floorplan)
    for late in model.late_reports:
        check_reported_input(model, late.sensor, late.span, spec)
