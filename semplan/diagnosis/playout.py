"""A short play of the environment's winning moves against a robot that tries, told in the spec's words.

The environment's strategy comes from the complement fixpoint of the solver
(:meth:`semplan.synthesis.fixpoints.Fixpoints.env_z_fixpoint`), computed on the
unrealizable core so the story only involves the rules that matter. From a
state of level ``k`` the environment blocks goal ``j``: it keeps the play in
``Y_j`` (a visit of goal ``j`` only drops to a lower level) and, for its own
assumption ``i``, steps down the ranks of ``X_i`` until the assumption holds,
then turns to the next one. The environment's choice works against every
robot move.

The robot shown is not a lazy one: it takes the move that brings it closest
to the goal it is kept from, by the number of steps it would need if the
environment helped (``toward``: backward layers over both sides' safety,
inside the states where the robot can stay safe; the helping environment
opens a door the robot can open only when it does, see ``_helping``), then
by the steps of its own it would need (``effort``). So when the robot does
not get closer, it is the environment's answer that stops it, and each such
answer is recorded with the inputs that would have let the robot closer
(``blocked``): the environment's trick, which :mod:`semplan.diagnosis.hint`
turns into the assumption that would rule it out.

The solver's :func:`semplan.synthesis.counterstrategy.build_counterstrategy`
follows the same rule but builds the whole explicit machine (every robot
response of every state); a play-out needs one path, so this walks it on the
fly (on the shipped slugs examples 0.01 s where the machine took up to 20 s).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from semplan.logic.expr import Value
from semplan.logic.gr1 import GR1Spec, Variable
from semplan.diagnosis.core import GOAL, INITIAL, Failure, Goal
from semplan.diagnosis.rules import ClauseRef, RuleGame
from semplan.synthesis.encoding import primed
from semplan.synthesis.fixpoints import Fixpoints, and_exists

MAX_STEPS = 10
#: actions whose success is a value of the input they are about: verb -> (role of that input, the value)
ACTION_EFFECTS = {"open": ("openable", True), "close": ("openable", False), "put": ("placement", True),
                  "grab": ("sensor", True)}
#: backward images computed for one distance to a goal; states farther than they reach count as equally far
MAX_IMAGES = 512


def literal_words(v: Variable, value: Value) -> str:
    """One variable's value as a spec writes it: ``in hall``, ``bedroom_door closed``, ``not alarm``, ``mode=idle``."""
    if v.role == "location":
        return f"in {value}"
    if v.role == "openable":
        return f"{v.target} {'open' if value else 'closed'}"
    if v.role == "placement" and v.target:
        thing, _, place = v.target.partition(" in ")
        return f"{thing} {'in' if value else 'not in'} {place}"
    if v.role == "action" and v.verb:
        return f"{v.verb} {v.target}" if value else f"not {v.verb} {v.target}"
    if v.is_bool:
        return v.name if value else f"not {v.name}"
    return f"{v.name}={value}"


def effect_of(action: Variable, v: Variable) -> Value | None:
    """The value ``action`` is meant to give input ``v``, or None: opening a door opens it, putting a thing
    somewhere places it there, grabbing beer makes a sensor named after the beer (``has_beer``) true."""
    effect = ACTION_EFFECTS.get(action.verb or "") if action.role == "action" else None
    if effect is None or v.role != effect[0] or not v.is_bool or action.target is None:
        return None
    about = action.target in v.name.split("_") if v.role == "sensor" else v.target == action.target
    return effect[1] if about else None


def state_words(spec: GR1Spec, values: Mapping[str, Value], variables: Sequence[Variable] | None = None) -> str:
    """The values of ``variables`` (default: all, without the actions not taken), comma-separated."""
    shown = variables if variables is not None else [
        v for v in spec.variables if not (v.role == "action" and not values[v.name])
    ]
    return ", ".join(literal_words(v, values[v.name]) for v in shown)


def input_words(spec: GR1Spec, values: Mapping[str, Value]) -> str:
    """What the environment reports, every input named (false sensors too)."""
    return state_words(spec, values, spec.inputs) or "nothing"


@dataclass(frozen=True)
class Blocked:
    """One answer of the environment that kept the robot from getting closer to goal ``goal`` (spec index).

    ``wanted`` holds the fewest inputs (name, value) that, answered instead,
    would have let the robot closer.
    """

    goal: int
    wanted: tuple[tuple[str, Value], ...]


class _Play:
    """The environment's strategy on one game, step by step on explicit bit assignments."""

    def __init__(self, game: RuleGame, dropped: list[ClauseRef]):
        self.rules = game
        self.spec = game.spec
        self.g = game.game
        self.bdd = game.bdd
        game.use([])
        #: the robot's safety rules of the whole spec
        self.all_rules = self.g.sys_trans
        # where the robot could stay safe forever if it had no goals: it avoids leaving that region
        game.use(dropped + game.all_clauses(["sys_liveness"]))
        self.safe = Fixpoints(self.g).z_fixpoint(record=False).winning
        game.use(dropped)
        self.fixpoints = Fixpoints(self.g)
        self.env_wins, self.levels = self.fixpoints.env_z_fixpoint()
        self.current = self.g.inputs + self.g.outputs
        self.next_bits = self.g.inputs_next + self.g.outputs_next
        self.helping = self._helping()
        #: transitions in which the robot changes no output
        self.waiting = self.bdd.true
        for bit in self.g.outputs:
            self.waiting &= self.bdd.var(bit).equiv(self.g.prime(self.bdd.var(bit)))
        #: (goal, strict, waiting is free) -> cumulative distance layers (see ``toward``)
        self._layers: dict[tuple[int, bool, bool], list] = {}

    def decode(self, bits: Mapping[str, bool]) -> dict[str, Value]:
        return self.rules.solver.encoding.decode(bits)

    def _helping(self):
        """Transitions of an environment that helps but does not do the robot's work: a door the robot can open
        opens, a thing it can put somewhere arrives there, the beer it can grab is held, only in answer to its
        action (or is so already); see :func:`effect_of`."""
        bdd, g = self.bdd, self.g
        helping = bdd.true
        for action in self.spec.outputs:
            for v in self.spec.inputs:
                value = effect_of(action, v)
                if value is not None and action.name in g.outputs and v.name in g.inputs:
                    done = bdd.var(v.name) if value else ~bdd.var(v.name)
                    helping &= ~g.prime(done) | done | bdd.var(action.name)
        return helping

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
        return bdd.cube(bdd.pick(self._closest(choices, state), care_vars=set(g.inputs_next)))

    def _closest(self, inputs_next, state, first=frozenset()):
        """``inputs_next`` narrowed, bit by bit (the bits in ``first`` first), to the inputs of ``state`` where it
        allows them.

        The environment changes no input its trick does not need, and the
        fewest inputs that would have helped the robot are named.
        """
        g, bdd = self.g, self.bdd
        now = bdd.pick(state, care_vars=set(self.current))
        for bit in sorted(g.inputs, key=lambda b: b not in first):
            kept = inputs_next & g.prime(bdd.var(bit) if now[bit] else ~bdd.var(bit))
            if kept != bdd.false:
                inputs_next = kept
        return inputs_next

    def toward(self, goal: int, strict: bool = False) -> list:
        """Safe states within 0, 1, 2, ... steps of a transition that fulfils goal ``goal``, if the environment helped.

        Cumulative layers; the steps keep both sides' safety (with ``strict``,
        all the robot's rules of the spec, else the core's) and stay where the
        robot can remain safe.
        """
        key = (goal, strict, False)
        if key not in self._layers:
            self._layers[key] = self._distances(goal, strict, waiting_is_free=False)
        return self._layers[key]

    def effort(self, goal: int, strict: bool) -> list:
        """As :meth:`toward`, counting only the steps in which the robot changes something (waiting is free).

        Ties in :meth:`toward` are common: a robot in the kitchen and one at a
        closed door are both two steps from the room behind it, since the door
        may open while the robot walks; only the second has done its part.
        """
        key = (goal, strict, True)
        if key not in self._layers:
            self._layers[key] = self._distances(goal, strict, waiting_is_free=True)
        return self._layers[key]

    def _distances(self, goal: int, strict: bool, waiting_is_free: bool) -> list:
        g, bdd = self.g, self.bdd
        moves = g.env_trans & g.sys_trans & g.prime(self.safe) & self.helping
        if strict:
            moves &= self.all_rules
        waits = moves & self.waiting if waiting_is_free else bdd.false
        budget = [MAX_IMAGES]

        def back(states, steps):
            budget[0] -= 1
            return states | (self.safe & and_exists(steps, g.prime(states), self.next_bits))

        def closed(states):
            while waiting_is_free and budget[0] > 0:
                wider = back(states, waits)
                if wider == states:
                    break
                states = wider
            return states

        layer = closed(self.safe & bdd.exist(self.next_bits, moves & g.sys_live[goal]))
        layers = [layer]
        while budget[0] > 0:
            wider = closed(back(layer, moves))
            if wider == layer:
                break
            layers.append(wider)
            layer = wider
        return layers

    def targets(self, goal: int, strict: bool) -> list:
        """Next states (over current and next bits), best first: the goal now, then one step closer each."""
        g = self.g
        return [g.sys_live[goal] & g.prime(self.safe)] + [g.prime(layer) for layer in self.toward(goal, strict)]

    def reachable(self, state, goal: int) -> bool:
        """Whether some safe way under the core's rules leads from ``state`` to goal ``goal`` if the environment helped."""
        return (state & self.toward(goal)[-1]) != self.bdd.false

    def blocking(self, moves, inputs_next, goal: int, targets: list, rank: int | None) -> tuple[tuple[str, Value], ...]:
        """The fewest inputs that, answered instead of ``inputs_next``, would let the robot reach a better target."""
        g, bdd = self.g, self.bdd
        better = bdd.false
        for target in targets[: len(targets) if rank is None else rank]:
            better |= target
        better_inputs = bdd.exist(self.current + g.outputs_next, moves & self.helping & better)
        if better_inputs == bdd.false:
            return ()
        # the inputs the goal reads keep the environment's answer if they can: "with the dirt gone" is no help
        # the robot could use, "with the person gone" is
        read = bdd.support(g.sys_live[goal])
        goal_bits = {b for b in g.inputs if b in read or primed(b) in read}
        better_inputs = self._closest(better_inputs, g.unprime(inputs_next), goal_bits)
        wanted = self.decode(bdd.pick(g.unprime(better_inputs), care_vars=set(g.inputs)))
        actual = self.decode(bdd.pick(g.unprime(inputs_next), care_vars=set(g.inputs)))
        return tuple((v.name, wanted[v.name]) for v in self.spec.inputs if wanted[v.name] != actual[v.name])

    def robot_move(self, state, inputs_next, goal: int):
        """The robot's best try among the responses its rules allow, and what in the answer blocked it.

        It keeps all the spec's safety rules while they leave it a way toward
        the goal (so it does not open the fridge from the kitchen only because
        the rule against that is outside the core), else the core's rules. It
        fulfils the goal it is kept from if it can, else gets as close to it
        as the answer allows (acting on whatever the blocking inputs are about:
        it opens the door the environment keeps closed), else stays where it
        can remain safe, else takes any allowed move. Returns (a cube over the
        next outputs or None when it has no move, the blocking inputs).
        """
        g, bdd = self.g, self.bdd
        allowed = state & g.sys_trans & g.env_trans
        for strict in (True, False):
            moves = allowed & self.all_rules if strict else allowed
            here = moves & inputs_next
            targets = self.targets(goal, strict)
            rank = next((k for k, t in enumerate(targets) if (here & t) != bdd.false), None)
            if rank is None and strict:
                continue
            blocked = self.blocking(moves, inputs_next, goal, targets, rank)
            if rank is not None:  # as close as it can get; of those, the move that leaves the robot the least to do
                tries = [targets[rank] & g.prime(layer) for layer in self.effort(goal, strict)] + [targets[rank]]
            else:
                tries = [g.prime(self.safe) & self.waiting, g.prime(self.safe), bdd.true]
            for wanted in tries:
                responses = bdd.exist(self.current + g.inputs_next, here & wanted)
                if responses != bdd.false:
                    responses = self._acting_on(responses, blocked)
                    return bdd.cube(bdd.pick(responses, care_vars=set(g.outputs_next))), blocked
        return None, blocked

    def _acting_on(self, responses, blocked):
        """``responses`` narrowed to those that take the robot's actions on what the blocking inputs are about."""
        g, bdd = self.g, self.bdd
        about = [self.spec.variable(name) for name, _ in blocked]
        for v in self.spec.outputs:
            if any(effect_of(v, input) is not None for input in about):
                acting = responses & g.prime(bdd.var(v.name))
                if acting != bdd.false:
                    responses = acting
        return responses


@dataclass
class Play:
    """The environment's winning play: states, its answers, and how it ends.

    ``end`` is ``initial`` (no robot start fits ``answers[0]``), ``stuck`` (the
    robot has no move after the last answer), ``loop`` (the last state equals
    ``states[loop_start]`` with the same strategy memory) or ``limit``.
    ``blocked[k]`` is the environment's answer ``answers[k]`` when it kept the
    robot from getting closer to its goal, else None.
    """

    states: list[dict[str, Value]] = field(default_factory=list)
    answers: list[dict[str, Value]] = field(default_factory=list)
    blocked: list[Blocked | None] = field(default_factory=list)
    end: str = "limit"
    loop_start: int | None = None
    #: index in the spec of the goal blocked at the end (None for initial and safety failures)
    goal: int | None = None
    #: False when not even an environment that helped would let the robot reach ``goal`` from the start (the
    #: core's rules alone keep it from there)
    reachable: bool = True

    def lines(self, spec: GR1Spec) -> list[str]:
        if self.end == "initial":
            return [f"step 0: the environment starts with {input_words(spec, self.answers[0])}; "
                    "no start of the robot satisfies its initial rules"]
        lines = [f"step 0: {state_words(spec, self.states[0]) or 'the start'}"]
        for step in range(1, len(self.states)):
            lines.append(f"step {step}: {changes(spec, self.states[step - 1], self.states[step])}")
            blocked = self.blocked[step - 1]
            if blocked is not None:
                lines.append("  " + _blocked_words(spec, blocked, named=blocked.goal != self.goal))
        if self.end == "stuck":
            answer = {**self.states[-1], **self.answers[-1]}
            changed = [v for v in spec.inputs if answer[v.name] != self.states[-1][v.name]]
            lines.append(f"  the environment answers: {state_words(spec, answer, changed) or 'no change'}")
            lines.append("  no move of the robot satisfies its safety rules")
        elif self.end == "loop":
            last = len(self.states) - 2
            again = f"step {last}" if self.loop_start == last else f"steps {self.loop_start} to {last}"
            lines.append(f"the play is back at step {self.loop_start}: the environment can repeat {again} forever")
        else:
            lines.append(f"(cut after {len(self.states) - 1} steps: the environment's strategy goes on the same way)")
        if self.goal is not None:
            goal = Goal(self.goal, spec.sys_liveness[self.goal]).describe()
            lines.append(f"the robot never reaches goal {goal}")
            if not self.reachable:
                lines.append("not even an environment that helped would let it: the robot's own rules in the core "
                             "keep it from that goal")
        return lines

    def repeated(self) -> range:
        """The indices of the answers the environment can repeat forever (the loop), or of all of them."""
        start = self.loop_start if self.end == "loop" else 0
        return range(start, len(self.answers))


def changes(spec: GR1Spec, before: Mapping[str, Value], after: Mapping[str, Value]) -> str:
    """``environment: bedroom_door closed; robot: in hall``: only what changed, by whom."""
    parts = []
    for who, variables in (("environment", spec.inputs), ("robot", spec.outputs)):
        changed = [v for v in variables if after[v.name] != before[v.name]]
        if changed:
            parts.append(f"{who}: {state_words(spec, after, changed)}")
    return "; ".join(parts) or "no change"


def _blocked_words(spec: GR1Spec, blocked: Blocked, named: bool) -> str:
    """``(with bedroom_door open the robot could get closer to its goal)``; the goal named when ``named``."""
    wanted = " and ".join(literal_words(spec.variable(name), value) for name, value in blocked.wanted)
    goal = f"goal {Goal(blocked.goal, spec.sys_liveness[blocked.goal]).describe(located=False)}" if named else "its goal"
    return f"(with {wanted} the robot could get closer to {goal})"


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
    if dropped and strategy.start() == bdd.false:
        # robotics semantics: without the rules outside the core the environment may win from no start the
        # robot may have, though it wins from one with them (they narrowed the starts): play the whole spec
        return play(game, failure, [], max_steps)
    current = set(strategy.current)
    kept_goals = [i for i in range(len(game.spec.sys_liveness)) if ("sys_liveness", i) not in set(dropped)]
    state = start = bdd.cube(bdd.pick(strategy.start(), care_vars=current))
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
        outputs_next, wanted = strategy.robot_move(state, inputs_next, goal)
        result.blocked.append(Blocked(kept_goals[goal], wanted) if wanted and goal < len(kept_goals) else None)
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
    if failure.kind == GOAL and goal < len(kept_goals):
        result.goal = kept_goals[goal]
        result.reachable = strategy.reachable(start, goal)
    return result

