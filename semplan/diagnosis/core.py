"""Why a spec is unrealizable: the kind of failure and a minimal unrealizable core of the robot's rules."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from semplan.errors import Diagnostic, SourceSpan
from semplan.logic.gr1 import Clause, GR1Spec
from semplan.diagnosis.ddmin import minimize
from semplan.diagnosis.rules import ROBOT_PARTS, ClauseRef, Rule, RuleGame, core_spec, drop_all_but

#: failure kinds, checked in this order on smaller and smaller sub-specs
INITIAL, SAFETY, GOAL = "initial", "safety", "goal"


@dataclass
class Core:
    """A smallest set of the robot's rules (by inclusion) that is unrealizable with the world and assumptions."""

    rules: list[Rule]
    #: how many of the user's robot rules were searched
    candidates: int
    #: realizability checks the search ran (answers are cached, so repeats are free)
    checks: int
    seconds: float

    def diagnostics(self) -> list[Diagnostic]:
        return [
            Diagnostic(f"in the unrealizable core: {rule.describe()}", rule.origin, severity="note")
            for rule in self.rules
        ]

    def to_json(self) -> dict:
        return {
            "rules": [rule.to_json() for rule in self.rules],
            "candidates": self.candidates,
            "checks": self.checks,
            "seconds": round(self.seconds, 4),
        }


@dataclass(frozen=True)
class Goal:
    index: int
    clause: Clause

    def describe(self, located: bool = True) -> str:
        where = f" ({self.clause.origin})" if self.clause.origin and located else ""
        return f"'{self.clause.text or f'goal {self.index + 1}'}'{where}"

    def to_json(self) -> dict:
        return {
            "index": self.index,
            "text": self.clause.text,
            "span": self.clause.origin.to_json() if self.clause.origin else None,
        }


@dataclass
class Failure:
    """The kind of failure: ``initial`` (a), ``safety`` (b) or ``goal`` (c), with the goals blocked."""

    kind: str
    message: str
    goals: list[Goal] = field(default_factory=list)

    @property
    def span(self) -> SourceSpan | None:
        return self.goals[0].clause.origin if self.goals else None

    def to_json(self) -> dict:
        return {"kind": self.kind, "message": self.message, "goals": [g.to_json() for g in self.goals]}


def classify(
    spec: GR1Spec, semantics: str = "default", game: RuleGame | None = None, among: list[ClauseRef] | None = None,
) -> Failure:
    """Which part of an unrealizable spec fails, decided by the solver on sub-specs.

    Without any safety or liveness the only way to lose is at the start
    (``initial``); with all safety but no goals the robot loses only if it
    cannot stay safe (``safety``); otherwise a smallest set of goals the
    environment can keep the robot from (``goal``), found by delta debugging
    among the goal clauses ``among`` (default: all of them). Explanations pass
    the goals of the core, so the goal named is one the core shows: the spec's
    rules with only those goals are unrealizable, as the core is.
    """
    game = game or RuleGame(core_spec(spec), semantics)
    if game.realizable():
        raise ValueError("the spec is realizable; there is no failure to classify")
    goals = game.all_clauses(["sys_liveness"])
    if not game.realizable(game.all_clauses(["env_safety", "sys_safety", "env_liveness", "sys_liveness"])):
        return Failure(
            INITIAL,
            "the initial conditions contradict each other: for some start the environment may choose, "
            "no start of the robot satisfies its initial rules",
        )
    if not game.realizable(goals):
        return Failure(
            SAFETY,
            "the robot's safety rules deadlock: the environment can lead the robot into a state where "
            "no move satisfies them, whatever the goals",
        )
    blocked = minimize(goals if among is None else among,
                       lambda kept: not game.realizable([g for g in goals if g not in kept]))
    named = [Goal(index, spec.sys_liveness[index]) for _, index in blocked]
    if len(named) == 1:
        message = f"the environment can keep the robot from goal {named[0].describe()} forever"
    else:
        listed = ", ".join(g.describe() for g in named)
        message = (
            f"the environment can keep the robot from fulfilling all of the goals {listed}; "
            "each one alone is possible"
        )
    return Failure(GOAL, message, named)


def core_and_failure(spec: GR1Spec, semantics: str, game: RuleGame) -> tuple[Core, Failure]:
    """A minimal unrealizable core, and the failure classified among the core's goals (the goal named is one it shows)."""
    core = unrealizable_core(spec, semantics, game)
    goals = [ref for rule in core.rules for ref in rule.clauses if ref[0] == "sys_liveness"]
    return core, classify(spec, semantics, game, among=goals)


def unrealizable_core(spec: GR1Spec, semantics: str = "default", game: RuleGame | None = None) -> Core:
    """A 1-minimal set of the user's robot rules (initial, safety, goals) that is still unrealizable.

    The world's clauses, the environment's assumptions and the clauses of
    bit-blasting stay in every check. Removing any rule of the core makes the
    spec realizable. ValueError when the spec is realizable.
    """
    game = game or RuleGame(core_spec(spec), semantics)
    started, checks_before = time.perf_counter(), game.checks
    if game.realizable():
        raise ValueError("the spec is realizable; it has no unrealizable core")
    rules = game.rules(ROBOT_PARTS)
    core = minimize(rules, lambda kept: not game.realizable(drop_all_but(rules, kept)))
    return Core(core, len(rules), game.checks - checks_before, time.perf_counter() - started)
