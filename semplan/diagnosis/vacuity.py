"""Assumptions that the environment cannot keep, which make any spec "realizable".

A GR(1) spec promises the robot's rules only while the environment keeps its
assumptions. If the robot can make the environment break them (because they
contradict each other, leave the environment no move, or cannot be met
against some robot behaviour) the spec is realizable even with the goal
``GF false``: that one solver call decides vacuity. A minimal set of the
user's assumptions that is still vacuous is found by delta debugging.
Dead ends the robot cannot force are only reachable, not vacuous: warnings.
"""

from __future__ import annotations

from semplan.errors import Diagnostic
from semplan.logic.gr1 import GR1Spec
from semplan.diagnosis.ddmin import minimize
from semplan.diagnosis.rules import ENV_PARTS, Rule, RuleGame, drop_all_but
from semplan.synthesis.controller import describe_state
from semplan.synthesis.fixpoints import and_exists

VACUOUS_HINT = "with assumptions the environment cannot keep, every robot behaviour satisfies the spec"


def describe_bits(game: RuleGame, states) -> str:
    """One state of a nonempty BDD over current bits, in the spec's words."""
    g = game.game
    bits = game.bdd.pick(states, care_vars=set(g.inputs + g.outputs))
    words = describe_state(game.spec, game.solver.encoding.decode(bits))
    return ", ".join(words) if words else "the first state"


#: how many of the other conflicting assumptions one message names before it counts the rest
NAMED_PARTNERS = 4


def _partners(rule: Rule, rules: list[Rule]) -> str:
    """`` (together with a.spec:7, a.spec:9 and 5 more)``: short, since every partner has its own message."""
    others = [f"{o.origin.file}:{o.origin.line}" for o in rules if o is not rule]
    if not others:
        return ""
    named = ", ".join(others[:NAMED_PARTNERS])
    rest = len(others) - NAMED_PARTNERS
    return f" (together with {named}{f' and {rest} more' if rest > 0 else ''})"


def _assumption_diagnostics(rules: list[Rule], cause: str, severity: str, hint: str) -> list[Diagnostic]:
    found = []
    for rule in rules:
        found.append(Diagnostic(f"{cause}: {rule.describe()}{_partners(rule, rules)}", rule.origin, severity, hint))
    return found


def _conjoin(game: RuleGame, refs) -> object:
    result = game.bdd.true
    for ref in refs:
        result &= game.clause_bdd(ref)
    return result


def _contradictory_start(game: RuleGame) -> list[Diagnostic]:
    """Robotics semantics: no state satisfies both initial conditions, so nothing needs to be won."""
    rules = game.rules(("env_init", "sys_init"))
    fixed = [ref for ref in game.all_clauses(("env_init", "sys_init"))
             if not any(ref in r.clauses for r in rules)]

    def empty(kept: list[Rule]) -> bool:
        return _conjoin(game, fixed + [ref for r in kept for ref in r.clauses]) == game.bdd.false

    conflict = minimize(rules, empty)
    cause = "no start satisfies both the initial assumptions and the robot's initial conditions"
    if not conflict:
        return [Diagnostic(cause + " (the world's own initial facts conflict)", None, "error", VACUOUS_HINT)]
    return _assumption_diagnostics(conflict, cause, "error", VACUOUS_HINT)


def _cause(game: RuleGame, dropped: list) -> str:
    """What makes the assumptions left after ``dropped`` impossible to keep."""
    game.use(dropped)
    g = game.game
    if g.env_init == game.bdd.false:
        return "the initial assumptions contradict each other"
    start = g.env_init & g.sys_init
    if (start & game.bdd.exist(g.inputs_next + g.outputs_next, g.env_trans)) == game.bdd.false:
        return "the safety assumptions allow the environment no move from the start"
    if game.realizable(dropped + game.all_clauses(["env_liveness"]), goals_false=True):
        return "the robot can lead the environment into a state where its safety assumptions allow no move"
    return "the robot can keep the environment from ever fulfilling its liveness assumptions"


def _vacuous(game: RuleGame) -> list[Diagnostic]:
    game.use()
    g = game.game
    if game.semantics == "robotics" and g.env_init != game.bdd.false and (g.env_init & g.sys_init) == game.bdd.false:
        return _contradictory_start(game)
    rules = game.rules(ENV_PARTS)
    conflict = minimize(rules, lambda kept: game.realizable(drop_all_but(rules, kept), goals_false=True))
    cause = _cause(game, drop_all_but(rules, conflict))
    if not conflict:
        return [Diagnostic(f"{cause}, even without any of the written assumptions (the world's own facts and "
                           "the robot's rules alone)", None, "error", VACUOUS_HINT)]
    return _assumption_diagnostics(conflict, cause, "error", VACUOUS_HINT)


def _reaches(game: RuleGame, targets) -> object:
    """A state of ``targets`` reachable from a start under both sides' safety, or false (stops at the first)."""
    g = game.game
    bdd = game.bdd
    moves = g.env_trans & g.sys_trans
    current = g.inputs + g.outputs
    reached = frontier = g.env_init & g.sys_init
    while frontier != bdd.false:
        if (frontier & targets) != bdd.false:
            return frontier & targets
        frontier = g.unprime(and_exists(frontier, moves, current)) & ~reached
        reached |= frontier
    return bdd.false


def _dead_ends(game: RuleGame) -> list[Diagnostic]:
    """Reachable states with no move the safety assumptions allow: the environment silently avoids them."""
    game.use()
    g = game.game
    bdd = game.bdd
    next_bits = g.inputs_next + g.outputs_next
    dead = ~bdd.exist(next_bits, g.env_trans)
    if dead == bdd.false:
        return []
    dead = _reaches(game, dead)
    if dead == bdd.false:
        return []
    example = bdd.cube(bdd.pick(dead, care_vars=set(g.inputs + g.outputs)))
    rules = game.rules(("env_safety",))
    fixed = [ref for ref in game.all_clauses(("env_safety",)) if not any(ref in r.clauses for r in rules)]

    def stuck(kept: list[Rule]) -> bool:
        allowed = _conjoin(game, fixed + [ref for r in kept for ref in r.clauses if ref[0] == "env_safety"])
        return (example & bdd.exist(next_bits, allowed)) == bdd.false

    conflict = minimize(rules, stuck)
    where = describe_bits(game, example)
    cause = f"the safety assumptions allow the environment no move from a reachable state ({where})"
    hint = "the environment must then avoid that state, which assumes more than is written"
    if not conflict:
        return [Diagnostic(cause, None, "warning", hint)]
    return _assumption_diagnostics(conflict, cause, "warning", hint)


def vacuity_problems(spec: GR1Spec, semantics: str = "default", game: RuleGame | None = None) -> list[Diagnostic]:
    """Errors for assumptions that make the spec vacuously realizable; warnings for reachable dead ends.

    Every diagnostic points at one of the conflicting assumptions (a minimal set
    of them) and names the others' lines.
    """
    game = game or RuleGame(spec, semantics)
    if game.realizable(goals_false=True):
        return _vacuous(game)
    return _dead_ends(game)

