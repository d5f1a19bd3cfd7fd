"""The environment's counterstrategy for an unrealizable spec, explicit, and a play-out in words.

Built from the complement fixpoint (:meth:`Fixpoints.env_z_fixpoint`): the
losing states of the system come in levels; from a state of level ``k`` the
environment blocks some goal ``j`` (it keeps the play in ``Y_j`` and lets the
goal happen only into a lower level, which can happen finitely often) while it
satisfies its own liveness assumptions one after the other (``i`` is the one
it is working on; the X ranks say how far it is). A counterstrategy state is
the game state plus this memory ``(j, i)``. The environment picks one input per
state; the machine lists every system response its safety allows.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

from semplan.logic.expr import Value
from semplan.logic.gr1 import GR1Spec
from semplan.synthesis.controller import describe_state, machine_header
from semplan.synthesis.encoding import primed
from semplan.synthesis.explicit import MaskSplitter, minterm_masks
from semplan.synthesis.fixpoints import Fixpoints

FORMAT = "semplan-counterstrategy"
VERSION = 1
#: explicit counterstrategies stop growing here (the play-out needs far fewer)
DEFAULT_MAX_STATES = 20000


@dataclass(frozen=True)
class CounterState:
    id: int
    values: dict[str, Value]
    #: the system goal the environment blocks
    goal: int
    #: the environment liveness assumption it is working towards
    assumption: int


@dataclass
class CounterStrategy:
    spec: GR1Spec
    semantics: str
    states: list[CounterState]
    initial_ids: list[int]
    successors: dict[int, list[int]]
    #: True when the state limit stopped the construction (the play-out is still valid)
    truncated: bool = False
    #: initial inputs the environment may choose for which no initial output keeps the initial guarantees
    unanswerable_start: dict | None = None
    stats: dict = field(default_factory=dict)

    def state(self, state_id: int) -> CounterState:
        return self.states[state_id]

    def to_json(self) -> dict:
        return {
            **machine_header(FORMAT, VERSION, self.spec, self.semantics),
            "assumptions": [c.text for c in self.spec.env_liveness],
            "initial": list(self.initial_ids),
            "truncated": self.truncated,
            "states": [
                {"id": s.id, "blocked_goal": s.goal, "assumption": s.assumption, "values": dict(s.values),
                 "successors": self.successors.get(s.id, [])}
                for s in self.states
            ],
        }

    # -- explanation --------------------------------------------------------------

    def playout(self, max_steps: int = 50) -> tuple[list[CounterState], int | None]:
        """A play from the first initial state, the system taking its first answer each time.

        Returns the states and the index where the play loops back (None when it
        ends because the system has no answer).
        """
        if not self.initial_ids:
            return [], None
        seen: dict[int, int] = {}
        play: list[CounterState] = []
        current = self.initial_ids[0]
        while current not in seen and len(play) < max_steps:
            seen[current] = len(play)
            play.append(self.state(current))
            nexts = self.successors.get(current, [])
            if not nexts:
                return play, None
            current = nexts[0]
        return play, seen.get(current)

    def explain(self) -> list[str]:
        """A few sentences in the spec's words: what the environment does and what the robot misses."""
        spec = self.spec
        if not self.initial_ids:
            if self.unanswerable_start is not None:
                words = [w for v in spec.inputs
                         for w in describe_state(GR1Spec(variables=(v,)), self.unanswerable_start)] or ["all inputs false"]
                return [f"the environment starts with {', '.join(words)}; then no initial state of the robot "
                        "satisfies its initial guarantees"]
            return ["no initial state satisfies the initial conditions, so the robot cannot even start"]
        play, loop = self.playout()
        lines = [f"the play starts: {', '.join(describe_state(spec, play[0].values)) or '(all false)'}"]
        if loop is None:
            last = play[-1]
            lines.append(f"after {len(play) - 1} step(s), in the state {', '.join(describe_state(spec, last.values))}, "
                         "every move of the robot breaks one of its safety guarantees")
            return lines
        cycle = play[loop:]
        kept = []
        for v in spec.inputs:
            values = {s.values[v.name] for s in cycle}
            if len(values) == 1:
                kept.append(", ".join(describe_state(GR1Spec(variables=(v,)), cycle[0].values)) or f"{v.name} false")
        goal = cycle[0].goal
        goal_words = spec.sys_liveness[goal].text if goal < len(spec.sys_liveness) else "true"
        env = f"the environment keeps {' and '.join(kept)}" if kept else "the environment varies its inputs"
        lines.append(f"{env}; the robot can never reach goal {goal + 1} '{goal_words}' "
                     f"(the play repeats every {len(cycle)} step(s))")
        return lines


def build_counterstrategy(solver, max_states: int = DEFAULT_MAX_STATES) -> CounterStrategy:
    """The environment's winning strategy from the initial states the system loses."""
    game = solver.game
    bdd = game.bdd
    fixpoints = Fixpoints(game)
    losing, levels = fixpoints.env_z_fixpoint()
    order = game.inputs + game.outputs
    split = MaskSplitter(bdd, order)
    was_reordering = game.reordering
    game.set_reordering(False)
    try:
        return _explicit(solver, fixpoints, losing, levels, order, split, max_states)
    finally:
        game.set_reordering(was_reordering)


def _explicit(solver, fixpoints, losing, levels, order, split, max_states) -> CounterStrategy:
    game = solver.game
    bdd = game.bdd
    width = 2 * len(order)
    n_assumptions = len(game.env_live)
    no_next = bdd.cube({primed(n): False for n in order})
    no_current = bdd.cube({n: False for n in order})

    if solver.semantics == "robotics":
        start = game.env_init & game.sys_init & losing
    else:
        good_inputs = bdd.exist(game.outputs, game.env_init & game.sys_init & ~losing)
        start = game.env_init & game.sys_init & ~good_inputs

    def bits_of(mask: int) -> dict[str, bool]:
        return {name: bool(mask >> k & 1) for k, name in enumerate(order)}

    def level_and_goal(bits: dict[str, bool]) -> tuple[int, int]:
        for k, (_, per_goal) in enumerate(levels):
            for j, (y, _) in enumerate(per_goal):
                if bdd.let(bits, y) == bdd.true:
                    return k, j
        raise AssertionError("state outside the environment's winning region")

    ids: dict[tuple, int] = {}
    states: list[CounterState] = []
    memory: list[tuple[dict[str, bool], int, int, int]] = []
    successors: dict[int, list[int]] = {}
    queue: deque[int] = deque()
    truncated = False

    def state_id(mask: int, level: int, goal: int, assumption: int) -> int | None:
        nonlocal truncated
        key = (mask, level, goal, assumption)
        found = ids.get(key)
        if found is None:
            if len(states) >= max_states:
                truncated = True
                return None
            bits = bits_of(mask)
            found = ids[key] = len(states)
            states.append(CounterState(found, solver.encoding.decode(bits), goal, assumption))
            memory.append((bits, level, goal, assumption))
            queue.append(found)
        return found

    initial_ids = []
    for m in sorted(minterm_masks(bdd, start & no_next, width)):
        src, _ = split(m)
        level, goal = level_and_goal(bits_of(src))
        sid = state_id(src, level, goal, 0)
        if sid is not None:
            initial_ids.append(sid)

    while queue:
        sid = queue.popleft()
        bits, level, goal, assumption = memory[sid]
        z_below, per_goal = levels[level]
        y, ranks_per_assumption = per_goal[goal]
        ranks = ranks_per_assumption[assumption]
        rank = next(r for r in range(1, len(ranks)) if bdd.let(bits, ranks[r]) == bdd.true)
        stay = (~game.sys_live[goal] | game.prime(z_below)) & game.prime(y)
        target = stay & (game.env_live[assumption] | game.prime(ranks[rank - 1]))
        choices = bdd.let(bits, fixpoints.epre_moves(target))
        inputs = _lazy_inputs(bdd, choices, game.inputs_next)
        here = {**bits, **inputs}
        answers = bdd.let(here, game.sys_trans) & no_current
        targets = []
        for m in minterm_masks(bdd, answers & bdd.cube({k: False for k in game.inputs_next}), width):
            _, outputs_mask = split(m)
            nxt = {**{game.unprime_map[k]: v for k, v in inputs.items()},
                   **{n: v for n, v in bits_of(outputs_mask).items() if n in game.outputs}}
            transition = {**bits, **{primed(k): v for k, v in nxt.items()}}
            next_assumption = assumption
            if bdd.let(transition, game.env_live[assumption]) == bdd.true:
                next_assumption = (assumption + 1) % n_assumptions
            next_level, next_goal = level, goal
            if bdd.let(transition, game.sys_live[goal]) == bdd.true:
                next_level, next_goal = level_and_goal(nxt)
            next_mask = sum(1 << k for k, name in enumerate(order) if nxt[name])
            target_id = state_id(next_mask, next_level, next_goal, next_assumption)
            if target_id is not None:
                targets.append(target_id)
        successors[sid] = targets
    unanswerable = None
    if not initial_ids and solver.semantics == "default":
        stuck = bdd.exist(game.outputs, game.env_init) & ~bdd.exist(game.outputs, game.env_init & game.sys_init)
        if stuck != bdd.false:
            picked = _lazy_inputs(bdd, stuck, game.inputs)
            unanswerable = solver.encoding.decode(picked)
    return CounterStrategy(solver.spec, solver.semantics, states, initial_ids, successors, truncated, unanswerable,
                           {"states": len(states), "levels": len(levels)})


def _lazy_inputs(bdd, choices, names: list[str]) -> dict[str, bool]:
    """One assignment of ``names`` from ``choices``, preferring false bit by bit (lexicographically minimal)."""
    picked = {}
    for name in names:
        restricted = bdd.let({name: False}, choices)
        value = restricted == bdd.false
        if value:
            restricted = bdd.let({name: True}, choices)
        picked[name] = value
        choices = restricted
    return picked
