"""The user's rules of a spec and realizability of any subset of them, on one BDD manager.

A *rule* is what the user wrote on one line; the compiler may turn it into
several clauses (``never X`` is an initial and a safety clause), so diagnosis
keeps or drops the clauses of a rule together. Clauses the compiler generated
from the world (movement, doors, the map's start) are not rules: they stay in
every check, as do the environment assumptions when the robot's rules are
searched, and the domain clauses bit-blasting adds.

:class:`RuleGame` wraps one :class:`semplan.synthesis.solver.Solver`, whose
clause BDDs are translated once, and answers realizability questions about
sub-specs by selecting clauses, so a core search costs one fixpoint per check.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from semplan.errors import SemplanError, SourceSpan
from semplan.logic.gr1 import PARTS, Clause, GR1Spec
from semplan.synthesis.solver import Solver

ClauseRef = tuple[str, int]  # (part, index in the original spec)

#: what each part is called in messages
PART_WORDS = {
    "env_init": "initial assumption",
    "sys_init": "initial condition",
    "env_safety": "safety assumption",
    "sys_safety": "safety rule",
    "env_liveness": "liveness assumption",
    "sys_liveness": "goal",
}
ROBOT_PARTS = ("sys_init", "sys_safety", "sys_liveness")
ENV_PARTS = ("env_init", "env_safety", "env_liveness")


def core_spec(spec: GR1Spec) -> GR1Spec:
    """The spec whose rules a core search drops: the compiler's unpruned one when it pruned world clauses.

    The compiler gives a region that a rule forbids no door clauses; a search
    that dropped that rule would then miss the doors and keep the rule in the
    core although the doors alone defeat the robot.
    """
    return spec.unpruned or spec


@dataclass(frozen=True)
class Rule:
    """One rule the user wrote and the clauses it became."""

    clauses: tuple[ClauseRef, ...]
    origin: SourceSpan
    text: str

    @property
    def parts(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(part for part, _ in self.clauses))

    def describe(self) -> str:
        kind = " and ".join(PART_WORDS[p] for p in self.parts)
        return f"{kind} '{self.text}'" if self.text else kind

    def to_json(self) -> dict:
        return {
            "text": self.text,
            "parts": list(self.parts),
            "span": self.origin.to_json(),
            "clauses": [{"part": p, "index": i} for p, i in self.clauses],
        }


@lru_cache(maxsize=64)
def _rule_starts(path: str, text: str) -> frozenset[tuple[int, int]] | None:
    """(line, col) where the rules of a .spec text start; None when it cannot be parsed."""
    from semplan.spec import ast, parse_text

    try:
        tree = parse_text(text, path)
    except SemplanError:
        return None
    return frozenset(
        (s.span.line, s.span.col) for s in tree.statements if isinstance(s, (ast.Rule, ast.StartRule))
    )


def is_user_rule(clause: Clause, spec: GR1Spec, sources: Mapping[str, str] | None = None) -> bool:
    """Whether a clause comes from a rule the user wrote, rather than from the world or the encoding.

    In a ``.spec`` file only rule statements count (door and region
    declarations generate world clauses that point at the declaration); a clause
    pointing into the map file is a world clause; any other located clause (a
    slugsin line, say) is the user's. ``sources`` gives the text of files that
    differ from the disk (an editor's unsaved buffer), by the file name of the spans.
    """
    origin = clause.origin
    if origin is None:
        return False
    map_path = spec.metadata.get("map")
    path = Path(origin.file)
    if map_path and path.resolve() == Path(map_path).resolve():
        return False
    if path.suffix != ".spec":
        return True
    text = (sources or {}).get(origin.file)
    if text is None:
        try:
            text = path.read_text(encoding="utf-8")
        except OSError:
            return True
    starts = _rule_starts(origin.file, text)
    return starts is None or (origin.line, origin.col) in starts


def user_rules(spec: GR1Spec, parts: Iterable[str], sources: Mapping[str, str] | None = None) -> list[Rule]:
    """The user's rules with clauses in ``parts``, in the order they are written.

    Clauses with one origin and one text form one rule (``never X`` gives an
    initial and a safety clause); a patrol's goals differ in text, one per region.
    """
    grouped: dict[tuple, list[ClauseRef]] = {}
    texts: dict[tuple, tuple[SourceSpan, str]] = {}
    for part in parts:
        for index, clause in enumerate(spec.part(part)):
            if not is_user_rule(clause, spec, sources):
                continue
            key = (clause.origin.file, clause.origin.line, clause.origin.col, clause.text)
            grouped.setdefault(key, []).append((part, index))
            texts[key] = (clause.origin, clause.text)
    return [Rule(tuple(refs), *texts[key]) for key, refs in sorted(grouped.items(), key=lambda kv: kv[0][:3])]


class RuleGame:
    """Realizability of sub-specs of one spec, sharing the solver's BDD manager and clause BDDs.

    ``realizable(dropped)`` answers for the spec without the clauses in
    ``dropped``; with ``goals_false`` the robot's goals are replaced by
    ``GF false``, so the answer says whether the robot wins by making the
    environment break its assumptions (vacuity). ``checks`` counts fixpoint runs.
    """

    def __init__(
        self, spec: GR1Spec, semantics: str = "default", solver: Solver | None = None,
        sources: Mapping[str, str] | None = None,
    ):
        self.spec = spec
        #: texts of spec files that differ from the disk (see :func:`is_user_rule`)
        self.sources = dict(sources or {})
        self.solver = solver if solver is not None and solver.spec is spec else Solver(spec, semantics)
        self.semantics = self.solver.semantics
        self.checks = 0
        self.seconds = 0.0
        self._answers: dict[tuple, bool] = {}

    def rules(self, parts: Iterable[str]) -> list[Rule]:
        """The user's rules with clauses in ``parts``."""
        return user_rules(self.spec, parts, self.sources)

    def selection(self, dropped: Iterable[ClauseRef]) -> dict[str, list[int]]:
        """The solver's clause selection without ``dropped`` (clauses bit-blasting added always stay)."""
        gone = set(dropped)
        blasted = self.solver.boolean_spec
        return {
            part: [i for i in range(len(blasted.part(part))) if (part, i) not in gone]
            for part in PARTS
        }

    @property
    def game(self):
        """The solver's game, kept as it is from here on (a frozen start still on trial could otherwise
        be abandoned under a caller that holds it, synthesis/encoding.py)."""
        self.solver.game.end_trial()
        return self.solver.game

    @property
    def bdd(self):
        return self.solver.game.bdd

    def realizable(self, dropped: Iterable[ClauseRef] = (), goals_false: bool = False) -> bool:
        key = (frozenset(dropped), goals_false)
        if key in self._answers:
            return self._answers[key]
        started = time.perf_counter()
        self.checks += 1
        if goals_false:
            self.game.set_parts(self.selection(key[0]))
            self.game.sys_live = [self.bdd.false]
            result = self.solver.winning(record=False, stop_early=True)
            answer = result.complete and self.solver.initial_ok(result.winning)
        else:
            answer = self.solver.realizable(self.selection(key[0]))
        self.seconds += time.perf_counter() - started
        self._answers[key] = answer
        return answer

    def use(self, dropped: Iterable[ClauseRef] = ()) -> None:
        """Combine the game's BDDs without ``dropped``, for direct inspection of the parts."""
        self.game.set_parts(self.selection(dropped))

    def clause_bdd(self, ref: ClauseRef):
        return self.game.clause_bdds[ref[0]][ref[1]]

    def all_clauses(self, parts: Iterable[str]) -> list[ClauseRef]:
        return [(part, i) for part in parts for i in range(len(self.spec.part(part)))]


def drop_all_but(rules: Iterable[Rule], kept: Iterable[Rule]) -> list[ClauseRef]:
    """The clauses of ``rules`` that are not in ``kept``."""
    keep = {ref for rule in kept for ref in rule.clauses}
    return [ref for rule in rules for ref in rule.clauses if ref not in keep]
