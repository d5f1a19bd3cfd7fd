"""A short play of the environment's winning moves, told in the spec's words.

The environment's strategy comes from the complement fixpoint of the solver
(:meth:`semplan.synthesis.fixpoints.Fixpoints.env_z_fixpoint`), computed on the
unrealizable core so the story only involves the rules that matter. From a
state of level ``k`` the environment blocks goal ``j``: it keeps the play in
``Y_j`` (a visit of goal ``j`` only drops to a lower level) and, for its own
assumption ``i``, steps down the ranks of ``X_i`` until the assumption holds,
then turns to the next one. The robot's moves are one choice among those its
rules allow; the environment's choice works against all of them.

The solver's :func:`semplan.synthesis.counterstrategy.build_counterstrategy`
follows the same rule but builds the whole explicit machine (every robot
response of every state); a play-out needs one path, so this walks it on the
fly (on the shipped slugs examples 0.01 s where the machine took up to 20 s).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from semplan.logic.expr import Value
from semplan.logic.gr1 import GR1Spec
from semplan.diagnosis.core import GOAL, INITIAL, Failure, Goal
from semplan.diagnosis.rules import ClauseRef, RuleGame
from semplan.synthesis.controller import describe_state
from semplan.synthesis.fixpoints import Fixpoints

MAX_STEPS = 10


def input_words(spec: GR1Spec, values: Mapping[str, Value]) -> str:
    """What the environment reports, every input named (false sensors too)."""
    words = []
    for v in spec.inputs:
        value = values[v.name]
        if v.role == "openable":
            words.append(f"{v.target} {'open' if value else 'closed'}")
        elif v.is_bool:
            words.append(v.name if value else f"not {v.name}")
        else:
            words.append(f"{v.name}={value}")
    return ", ".join(words) if words else "nothing"


class _Play:
    """The environment's strategy on one game, step by step on explicit bit assignments."""

    def __init__(self, game: RuleGame, dropped: list[ClauseRef]):
        self.rules = game
        self.g = game.game
        self.bdd = game.bdd
        # where the robot could stay safe forever if it had no goals: it avoids leaving that region
        game.use(dropped + game.all_clauses(["sys_liveness"]))
        self.safe = Fixpoints(self.g).z_fixpoint(record=False).winning
        game.use(dropped)
        self.fixpoints = Fixpoints(self.g)
        self.env_wins, self.levels = self.fixpoints.env_z_fixpoint()
        self.current = self.g.inputs + self.g.outputs

    def decode(self, bits: Mapping[str, bool]) -> dict[str, Value]:
        return self.rules.solver.encoding.decode(bits)

    def level_of(self, state) -> tuple[int, int]:
        """(level, goal blocked) of a state the environment wins from."""
        for k, (below, per_goal) in enumerate(self.levels):
            for j, (y, _) in enumerate(per_goal):
                if (state & y & ~below) != self.bdd.false:
                    return k, j
        raise ValueError("state is not winning for the environment")

    def start(self):
        """A losing start, preferably one where the robot could at least stay safe.

        Default semantics: inputs the environment may pick that defeat every
        allowed robot start; robotics: any allowed start the environment wins from.
        """
        g, bdd = self.g, self.bdd
        if self.rules.semantics == "robotics":
            starts = g.env_init & g.sys_init & self.env_wins
        else:
            winnable = bdd.exist(g.outputs, g.env_init & g.sys_init & ~self.env_wins)
            inputs = bdd.exist(g.outputs, g.env_init) & ~winnable
            starts = bdd.cube(bdd.pick(inputs, care_vars=set(g.inputs))) & g.env_init & g.sys_init
        safe_starts = starts & self.safe
        return safe_starts if safe_starts != bdd.false else starts

    def env_move(self, state, level: int, goal: int, assumption: int):
        """Next inputs (a cube over next input bits) keeping the environment on its winning path."""
        g, bdd = self.g, self.bdd
        below, per_goal = self.levels[level]
        y, ranks = per_goal[goal]
        stay = (~g.sys_live[goal] | g.prime(below)) & g.prime(y)
        x_ranks = ranks[assumption]
        rank = next(r for r in range(1, len(x_ranks)) if (state & x_ranks[r]) != bdd.false)
        target = stay & (g.env_live[assumption] | g.prime(x_ranks[rank - 1]))
        choices = bdd.exist(self.current, state & self.fixpoints.epre_moves(target))
        return bdd.cube(bdd.pick(choices, care_vars=set(g.inputs_next)))

    def robot_move(self, state, inputs_next, goal: int):
        """The robot's best try among the responses its rules allow, or None when it has none.

        It reaches for the goal it is kept from if it can, else stays where it
        can remain safe, else takes any allowed move: the environment's
        answers defeat all of them, and the play should not show a robot
        that loses by carelessness.
        """
        g, bdd = self.g, self.bdd
        here = state & inputs_next & g.sys_trans & g.env_trans
        safe_next = g.prime(self.safe)
        for wanted in (g.sys_live[goal] & safe_next, safe_next, bdd.true):
            responses = bdd.exist(self.current + g.inputs_next, here & wanted)
            if responses != bdd.false:
                return bdd.cube(bdd.pick(responses, care_vars=set(g.outputs_next)))
        return None


@dataclass
class Play:
    """The environment's winning play: states, its answers, and how it ends.

    ``end`` is ``initial`` (no robot start fits ``answers[0]``), ``stuck`` (the
    robot has no move after the last answer), ``loop`` (the last state equals
    ``states[loop_start]`` with the same strategy memory) or ``limit``.
    """

    states: list[dict[str, Value]] = field(default_factory=list)
    answers: list[dict[str, Value]] = field(default_factory=list)
    end: str = "limit"
    loop_start: int | None = None
    #: index in the spec of the goal blocked at the end (None for initial and safety failures)
    goal: int | None = None

    def lines(self, spec: GR1Spec) -> list[str]:
        if self.end == "initial":
            return [f"step 0: the environment starts with {input_words(spec, self.answers[0])}; "
                    "no start of the robot satisfies its initial rules"]
        lines = []
        for step, values in enumerate(self.states):
            lines.append(f"step {step}: {', '.join(describe_state(spec, values)) or 'the start'}")
            if step < len(self.answers):
                lines.append(f"  the environment answers: {input_words(spec, self.answers[step])}")
        if self.end == "stuck":
            lines.append("  no move of the robot satisfies its safety rules")
        elif self.end == "loop":
            last = len(self.states) - 2
            again = f"step {last}" if self.loop_start == last else f"steps {self.loop_start} to {last}"
            lines.append(f"the play is back at step {self.loop_start}: the environment can repeat {again} forever")
        else:
            lines.append(f"(cut after {len(self.states) - 1} steps: the environment's strategy goes on the same way)")
        if self.goal is not None:
            lines.append(f"the robot never reaches goal {Goal(self.goal, spec.sys_liveness[self.goal]).describe()}")
        return lines


def play(game: RuleGame, failure: Failure, dropped: list[ClauseRef], max_steps: int = MAX_STEPS) -> Play:
    """The environment's winning play on the spec without ``dropped`` (the rules outside the core).

    An ``initial`` failure is shown on the whole spec: a core may fail for
    another reason than the start when the spec fails for several.
    """
    game.use([] if failure.kind == INITIAL else dropped)
    g, bdd = game.game, game.bdd
    result = Play()
    if failure.kind == INITIAL:
        bad = bdd.exist(g.outputs, g.env_init) & ~bdd.exist(g.outputs, g.env_init & g.sys_init)
        result.answers.append(game.solver.encoding.decode(bdd.pick(bad, care_vars=set(g.inputs))))
        result.end = "initial"
        return result
    strategy = _Play(game, dropped)
    current = set(strategy.current)
    state = bdd.cube(bdd.pick(strategy.start(), care_vars=current))
    level, goal = strategy.level_of(state)
    assumption = 0
    seen: dict[tuple, int] = {}
    for step in range(max_steps + 1):
        bits = bdd.pick(state, care_vars=current)
        result.states.append(strategy.decode(bits))
        key = (frozenset(bits.items()), level, goal, assumption)
        if key in seen:
            result.end, result.loop_start = "loop", seen[key]
            break
        seen[key] = step
        inputs_next = strategy.env_move(state, level, goal, assumption)
        result.answers.append(strategy.decode(bdd.pick(g.unprime(inputs_next), care_vars=set(g.inputs))))
        outputs_next = strategy.robot_move(state, inputs_next, goal)
        if outputs_next is None:
            result.end = "stuck"
            return result
        transition = state & inputs_next & outputs_next
        if (transition & g.env_live[assumption]) != bdd.false:
            assumption = (assumption + 1) % len(g.env_live)
        state = g.unprime(bdd.exist(strategy.current, transition))
        new_level, new_goal = strategy.level_of(state)
        if new_level != level:
            level, goal = new_level, new_goal
    kept_goals = [i for i in range(len(game.spec.sys_liveness)) if ("sys_liveness", i) not in set(dropped)]
    if failure.kind == GOAL and goal < len(kept_goals):
        result.goal = kept_goals[goal]
    return result


def play_out(game: RuleGame, failure: Failure, dropped: list[ClauseRef], max_steps: int = MAX_STEPS) -> list[str]:
    """The play told in the spec's words, one line per state and answer."""
    return play(game, failure, dropped, max_steps).lines(game.spec)
