"""The record of a run: one entry per controller step, and how the run ended."""

from __future__ import annotations

from dataclasses import dataclass, field

from semplan.logic.expr import Value
from semplan.runtime.monitor import RunOutcome

TRACE_FORMAT = "semplan-trace"


@dataclass
class Outcome:
    success: bool
    #: the step in words, "open bedroom_door"
    words: str
    #: why it failed, or what it found
    note: str = ""
    #: a move cut short by a closed door or by the synchronisation policy
    blocked_by: str | None = None
    interrupted_in: str | None = None
    #: succeeded without changing anything (the door was already open)
    no_effect: bool = False
    #: the action's verb and target; the runtime fills them in
    verb: str = ""
    target: str | None = None
    #: seconds the action was held up before it began (a scenario's delay)
    delay: float = 0.0

    def describe(self) -> str:
        """The words, with why it failed or why it changed nothing."""
        if not self.success:
            return f"{self.words} (failed: {self.note})"
        return f"{self.words} ({self.note})" if self.no_effect else self.words

    def to_json(self) -> dict:
        data = {"verb": self.verb, "target": self.target, "success": self.success, "words": self.words}
        for key in ("note", "blocked_by", "interrupted_in", "no_effect", "delay"):
            if getattr(self, key):
                data[key] = getattr(self, key)
        return data


@dataclass(frozen=True)
class Reentry:
    """A failed move after which the controller was re-entered where the robot really is (docs/simulation.md)."""

    #: the region the controller chose for the step, where it believed the robot would be
    believed: str | None
    #: A(x, y) of the robot's pose after the failed move
    actual: str | None
    #: why the move failed
    why: str
    #: the controller state re-entered at, None when every state consistent with the world is losing
    state: int | None

    def to_json(self) -> dict:
        return {"believed": self.believed, "actual": self.actual, "why": self.why, "state": self.state}

    @classmethod
    def from_json(cls, data: dict) -> "Reentry":
        return cls(data["believed"], data["actual"], data["why"], data["state"])


@dataclass
class StepRecord:
    index: int
    start_time: float
    end_time: float
    controller_state: int
    goal: int
    #: the region the controller says the robot is in
    location: str | None
    #: A(x, y) of the robot's pose when the step ended
    actual_region: str | None
    #: the actions the controller switched on, in words ("open bedroom_door")
    actions: list[str]
    #: the inputs the controller saw when it chose this state
    sensors: dict[str, Value]
    #: the step in words: what the robot did ("open bedroom_door", "go to kitchen")
    words: str
    outcomes: list[Outcome]
    path: list[tuple[float, float]]
    #: the clock at each point of ``path``
    times: list[float]
    #: regions entered on the way, in order; the last is where a move ended
    regions_crossed: list[str] = field(default_factory=list)
    #: the index in ``path`` where each of ``regions_crossed`` was entered
    crossed_at: list[int] = field(default_factory=list)
    events: list[str] = field(default_factory=list)
    #: the controller's other outputs (memory, the user's system variables), for the run monitor
    memory: dict[str, Value] = field(default_factory=dict)
    #: set when the step's move failed and the controller was re-entered (or could not be) where the robot is
    reentry: Reentry | None = None
    #: the world's value of each input ``sensors`` holds a late report of (it reached the controller late)
    late: dict[str, Value] = field(default_factory=dict)
    #: the environment assumption ({"text", "origin"}) the controller chose this state waiting for, when it did
    waiting_for: dict | None = None

    @property
    def moved(self) -> bool:
        return any(p != self.path[0] for p in self.path)

    def to_json(self) -> dict:
        return {
            "step": self.index,
            "time": [round(self.start_time, 3), round(self.end_time, 3)],
            "controller_state": self.controller_state,
            "goal": self.goal,
            "location": self.location,
            "actual_region": self.actual_region,
            "actions": self.actions,
            "sensors": self.sensors,
            "words": self.words,
            "outcomes": [o.to_json() for o in self.outcomes],
            "regions_crossed": self.regions_crossed,
            "crossed_at": self.crossed_at,
            "memory": self.memory,
            "reentry": self.reentry.to_json() if self.reentry else None,
            "late": self.late,
            "waiting_for": self.waiting_for,
            "events": self.events,
            "path": [[round(x, 4), round(y, 4)] for x, y in self.path],
            "times": [round(t, 3) for t in self.times],
        }


@dataclass
class Trace:
    spec_name: str
    map_path: str
    scenario: str
    seed: int
    sync: str
    steps: list[StepRecord]
    #: "settled" (nothing left to do), "max-steps", "assumption-violated", "blocked", "guarantee-violated"
    stop: str
    stop_message: str
    #: env assumptions the world broke: [{"text", "origin"}]
    violated: list[dict] = field(default_factory=list)
    #: the world before the first step and after the last
    initial_world: dict = field(default_factory=dict)
    final_world: dict = field(default_factory=dict)
    #: (time, door or container, open?) for every change, for pictures and animations
    openings: list[tuple[float, str, bool]] = field(default_factory=list)
    #: (time, object, new place) for every object that moved
    object_moves: list[tuple[float, str, str]] = field(default_factory=list)
    #: (time, region) for every move of the person
    person_moves: list[tuple[float, str]] = field(default_factory=list)
    #: what the run achieved: goals reached, what it waited for, a broken guarantee (the run monitor's verdict)
    outcome: RunOutcome | None = None
    #: for a settled run: the first step of the loop of idle states the controller came back to (it repeats for ever)
    loop_from: int | None = None

    @property
    def reentries(self) -> list[Reentry]:
        """The times the controller was re-entered where the robot really was, in order."""
        return [s.reentry for s in self.steps if s.reentry is not None and s.reentry.state is not None]

    def to_json(self) -> dict:
        return {
            "format": TRACE_FORMAT,
            "spec": self.spec_name,
            "map": self.map_path,
            "scenario": self.scenario,
            "seed": self.seed,
            "sync": self.sync,
            "stop": self.stop,
            "stop_message": self.stop_message,
            "loop_from": self.loop_from,
            "violated": self.violated,
            "outcome": self.outcome.to_json() if self.outcome else None,
            "initial_world": self.initial_world,
            "final_world": self.final_world,
            "openings": [[round(t, 3), name, is_open] for t, name, is_open in self.openings],
            "object_moves": [[round(t, 3), name, place] for t, name, place in self.object_moves],
            "person_moves": [[round(t, 3), region] for t, region in self.person_moves],
            "steps": [s.to_json() for s in self.steps],
        }
