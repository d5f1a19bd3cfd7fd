"""Draw one concrete scenario per run from a fault model.

Every random choice is made here, up front, from the run's own seed, and the
result is the ordinary scenario format (docs/simulation.md): timed and
per-step events, action faults as "the first N attempts fail", delays of
given attempts and late reports of given changes. Nothing
random is left for the executor, so ``semplan simulate --scenario`` on the
written file replays the run exactly.
"""

from __future__ import annotations

import hashlib
import random

import yaml

from semplan.campaign.faults import FaultModel, Rate
from semplan.execution.scenario import DELAY_KEYS, Delay, Effect, Event, Fault, LateReport, Scenario, Trigger, action_entry
from semplan.world.model import Floorplan


def run_seed(campaign_seed: int, index: int) -> int:
    """The seed of run ``index``: independent streams per run, the same on every machine and Python."""
    digest = hashlib.sha256(f"semplan-campaign:{campaign_seed}:{index}".encode()).digest()
    return int.from_bytes(digest[:4], "big")


def scenario_data(model: FaultModel, floorplan: Floorplan, seed: int, steps: int) -> dict:
    """The scenario of one run as plain data (the YAML structure of a scenario file)."""
    rng = random.Random(seed)
    data: dict = {"name": f"{model.name} #{seed}", "description": f"drawn from {model.path} with run seed {seed}"}
    events: list[dict] = []
    person = _draw_start(rng, model) if model.person is not None else None
    if person is not None:
        data["person"] = person
    sensor_values = {s.name: s.start for s in model.sensors}
    if sensor_values:
        data["sensors"] = dict(sensor_values)
    for step in range(1, steps):
        if person is not None and model.person.moves and rng.random() < model.person.moves:
            ways = sorted({edge.b for edge in floorplan.neighbours(person)})
            if ways:
                person = rng.choice(ways)
                events.append({"when": {"at_step": step}, "move_person": person})
        for entry in model.openables:
            if entry.near_person and not _near(floorplan, entry.name, person):
                continue
            for verb, rate in (("close", entry.close), ("open", entry.open)):
                if rate is not None and rate.per_step and rng.random() < rate.per_step:
                    events.append({"when": {"at_step": step}, verb: entry.name})
        for sensor in model.sensors:
            value = sensor_values[sensor.name]
            flip = sensor.becomes_false if value else sensor.becomes_true
            if flip and rng.random() < flip:
                sensor_values[sensor.name] = not value
                events.append({"when": {"at_step": step}, "set": {sensor.name: not value}})
    events.extend(_timed_events(rng, model))
    if events:
        data["events"] = events
    faults = []
    for fault in model.actions:
        failures = _failures(rng, fault.probability, steps)
        if failures:
            faults.append({**action_entry(fault.verb, fault.target), "fails": failures})
    if faults:
        data["faults"] = faults
    delays = _delays(rng, model, steps)
    if delays:
        data["delays"] = delays
    late = _late_reports(rng, model, steps)
    if late:
        data["late_reports"] = late
    return data


def _delays(rng: random.Random, model: FaultModel, steps: int) -> list[dict]:
    """Per attempt (an action is tried at most once a step, so ``steps`` of them), held up or not, and how long."""
    delays = []
    for entry in model.delays:
        for attempt in range(1, steps + 1):
            if rng.random() < entry.probability:
                seconds = round(entry.seconds.draw(rng), 3)
                if seconds > 0:
                    delays.append({**action_entry(entry.verb, entry.target), "seconds": seconds, "attempts": [attempt]})
    return delays


def _late_reports(rng: random.Random, model: FaultModel, steps: int) -> list[dict]:
    """Per change (at most one per sampling, so ``steps`` of them), late or not, and by how many samplings."""
    reports = []
    for entry in model.late_reports:
        changes_by_lateness: dict[int, list[int]] = {}
        for change in range(1, steps + 1):
            if rng.random() < entry.probability:
                changes_by_lateness.setdefault(int(entry.steps_late.draw(rng)), []).append(change)
        reports.extend({"sensor": entry.sensor, "steps_late": late, "changes": changes}
                       for late, changes in sorted(changes_by_lateness.items()))
    return reports


def _draw_start(rng: random.Random, model: FaultModel) -> str:
    regions = [r for r, _ in model.person.start]
    weights = [w for _, w in model.person.start]
    return rng.choices(regions, weights)[0]


def _near(floorplan: Floorplan, name: str, person: str | None) -> bool:
    if person is None:
        return False
    for door in floorplan.doors:
        if door.name == name:
            return person in door.joins
    return floorplan.container(name).region == person


def _timed_events(rng: random.Random, model: FaultModel) -> list[dict]:
    """Changes given per second: a Poisson process over the horizon, one per door and verb."""
    events = []
    for entry in model.openables:
        for verb, rate in (("close", entry.close), ("open", entry.open)):
            for moment in _poisson(rng, rate, model.horizon):
                events.append({"when": {"at_time": moment}, verb: entry.name})
    events.sort(key=lambda e: e["when"]["at_time"])
    return events


def _poisson(rng: random.Random, rate: Rate | None, horizon: float) -> list[float]:
    if rate is None or not rate.per_second:
        return []
    moments, t = [], 0.0
    while True:
        t += rng.expovariate(rate.per_second)
        if t > horizon:
            return moments
        moments.append(round(t, 3))


def _failures(rng: random.Random, probability: float, cap: int) -> int | str:
    """How many first attempts fail: geometric, each attempt failing with ``probability``; 'always' at 1."""
    if probability >= 1.0:
        return "always"
    failures = 0
    while failures < cap and rng.random() < probability:
        failures += 1
    return failures


def scenario_yaml(data: dict, header: str = "") -> str:
    """The scenario as a file a person can read and ``semplan simulate --scenario`` replays."""
    comment = "".join(f"# {line}\n" if line else "#\n" for line in header.splitlines())
    return comment + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)


def scenario_of(data: dict) -> Scenario:
    """The Scenario that :func:`parse_scenario` reads from ``scenario_yaml(data)``, built without the YAML round trip.

    A campaign draws one scenario per run, and composing YAML would cost more
    than the run's controller steps; tests/test_campaign_faults.py checks that
    both ways give the same scenario.
    """
    events = []
    for event in data.get("events", ()):
        (kind, value), = event["when"].items()
        (verb, target), = ((k, v) for k, v in event.items() if k != "when")
        if verb == "set":
            effects = tuple(Effect("set", name, val) for name, val in target.items())
        else:
            effects = (Effect(verb, target),)
        events.append(Event(Trigger(kind, value), effects))
    faults = []
    for fault in data.get("faults", ()):
        (verb, target), = ((k, v) for k, v in fault.items() if k != "fails")
        fails = fault["fails"]
        faults.append(Fault(verb, target, always=True) if fails == "always" else Fault(verb, target, times=fails))
    delays = []
    for delay in data.get("delays", ()):
        (verb, target), = ((k, v) for k, v in delay.items() if k not in DELAY_KEYS)
        delays.append(Delay(verb, target, delay["seconds"], tuple(delay["attempts"])))
    late = tuple(LateReport(r["sensor"], r["steps_late"], tuple(r["changes"])) for r in data.get("late_reports", ()))
    return Scenario(
        name=data["name"], description=data["description"], person=data.get("person"),
        sensors=dict(data.get("sensors", {})), events=tuple(events), faults=tuple(faults),
        delays=tuple(delays), late_reports=late,
    )


def draw_scenario(model: FaultModel, floorplan: Floorplan, seed: int, steps: int) -> Scenario:
    """The scenario of one run."""
    return scenario_of(scenario_data(model, floorplan, seed, steps))
