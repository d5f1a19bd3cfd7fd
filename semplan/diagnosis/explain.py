"""One explanation of a spec's verdict: failure kind, core, vacuity and a play-out, for people and JSON."""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

from semplan.errors import Diagnostic
from semplan.logic.gr1 import GR1Spec
from semplan.diagnosis.core import Core, Failure, Goal, core_and_failure
from semplan.diagnosis.hint import MAX_LINES, Hint, hint_for
from semplan.diagnosis.playout import play
from semplan.diagnosis.rules import ROBOT_PARTS, RuleGame, core_spec, drop_all_but
from semplan.diagnosis.vacuity import vacuity_problems
from semplan.synthesis.solver import Solver


#: exit codes of a verdict: unrealizable, and (under --strict) realizable only vacuously
EXIT_UNREALIZABLE, EXIT_VACUOUS = 1, 3


def as_warnings(diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    """``diagnostics`` with errors turned into warnings: how vacuity is shown unless --strict asks otherwise."""
    return [replace(d, severity="warning") if d.severity == "error" else d for d in diagnostics]


@dataclass
class Explanation:
    """Why a spec is (un)realizable. ``failure``, ``core`` and ``playout`` are only set when it is not."""

    realizable: bool
    semantics: str
    failure: Failure | None = None
    core: Core | None = None
    vacuity: list[Diagnostic] = field(default_factory=list)
    playout: list[str] = field(default_factory=list)
    #: the environment's trick in the play-out and an assumption that rules it out
    hint: Hint | None = None
    checks: int = 0
    seconds: float = 0.0

    @property
    def vacuous(self) -> bool:
        return any(d.severity == "error" for d in self.vacuity)

    def exit_code(self, strict: bool = False) -> int:
        """The CLI's answer: 1 unrealizable; vacuously realizable 0 (with a warning), or 3 when ``strict``.

        Vacuity is a finding about a spec that parsed and solved, not broken
        input, so it never takes the input-error code 2 that scripts read as such.
        """
        if not self.realizable:
            return EXIT_UNREALIZABLE
        return EXIT_VACUOUS if self.vacuous and strict else 0

    def diagnostics(self, strict: bool = True) -> list[Diagnostic]:
        """The failure as an error, the core rules as notes, then the vacuity problems (warnings unless ``strict``)."""
        found: list[Diagnostic] = []
        if self.failure is not None:
            span = self.failure.span
            if span is None and self.core is not None and self.core.rules:
                span = self.core.rules[0].origin
            hint = self.hint.text() if self.hint is not None else None
            found.append(Diagnostic(f"unrealizable: {self.failure.message}", span, hint=hint))
        if self.core is not None:
            found.extend(self.core.diagnostics())
        found.extend(self.vacuity if strict else as_warnings(self.vacuity))
        return found

    def render(self) -> str:
        parts = [d.render() for d in self.diagnostics()]
        if self.playout:
            parts.append("how the environment wins:\n" + "\n".join(f"  {line}" for line in self.playout))
        return "\n".join(parts)

    def to_json(self) -> dict:
        return {
            "realizable": self.realizable,
            "vacuous": self.vacuous,
            "semantics": self.semantics,
            "failure": self.failure.to_json() if self.failure else None,
            "core": self.core.to_json() if self.core else None,
            "vacuity": [d.to_json() for d in self.vacuity],
            "playout": list(self.playout),
            "hint": self.hint.to_json() if self.hint else None,
            "checks": self.checks,
            "seconds": round(self.seconds, 4),
        }


def explain(
    spec: GR1Spec, semantics: str = "default", solver: Solver | None = None, sources: Mapping[str, str] | None = None,
    hint_lines: int = MAX_LINES,
) -> Explanation:
    """Diagnose ``spec``: for an unrealizable one the failure, core, play-out and hint; vacuity in every case.

    ``solver`` may be the one that decided the verdict, so its BDD manager and
    clause BDDs are reused; ``sources`` holds spec texts not (yet) on disk;
    ``hint_lines`` bounds the assumptions a hint may propose (0: only the trick).
    """
    started = time.perf_counter()
    game = RuleGame(spec, semantics, solver, sources)
    result = Explanation(game.realizable(), game.semantics)
    if not result.realizable:
        if spec.unpruned is not None:
            spec = core_spec(spec)
            game = RuleGame(spec, semantics, None, sources)
        result.core, result.failure = core_and_failure(spec, semantics, game)
        # the play starts where the spec starts: initial conditions stay even when the core does not need them
        robot = game.rules(ROBOT_PARTS)
        starts = [r for r in robot if r.parts == ("sys_init",)]
        outside = drop_all_but(robot, result.core.rules + starts)
        shown = play(game, result.failure, outside)
        result.hint = hint_for(spec, shown, semantics, sources, hint_lines)
        result.playout = shown.lines(spec)
        if shown.goal is not None and result.hint is not None:
            result.playout.append(result.hint.trick)
        if shown.goal is not None and not shown.reachable:
            result.failure = replace(result.failure, message=(
                f"the robot's own rules keep it from goal {Goal(shown.goal, spec.sys_liveness[shown.goal]).describe()}"
                ", whatever the environment does"))
    result.vacuity = vacuity_problems(spec, semantics, game)
    result.checks = game.checks
    result.seconds = time.perf_counter() - started
    return result
