"""The symbolic strategy: per-goal prioritized transition relations and a goal counter.

For goal ``j`` the strategy prefers, in order (the eager layers,
docs/synthesis.md "Eager strategies"):

1. a step that satisfies the goal (and stays winning; the counter then moves on);
2. a step into the goal's attractor ``a[k]`` for the smallest ``k``: the states
   from which the goal is forced in at most ``k`` steps whatever the
   environment does, without waiting for any of its liveness assumptions;
3. for increasing rank ``r``: a step into a lower Y approximant, and only when
   there is none, a step that stays in the X fixpoint of rank ``r`` and
   assumption ``i`` while that assumption is false (a *wait* on assumption ``i``).

The layers are folded into one BDD per goal that keeps, for each state and
next input, only the moves of the first layer that has any. Along a play the
measure (attractor index, or else the pair ``(r, i)``) never increases, and it
can only stay put while the environment keeps assumption ``i`` false, which is
why the goal is reached. Which (state, input) pairs wait on which assumption is
kept (``waits``), so a run can say what it waits for.

Among the moves of that layer the strategy picks "lazy" outputs, bit by bit:
actions off, location and memory unchanged, other outputs false, whenever that
keeps a move available (a lexicographically minimal choice).
"""

from __future__ import annotations

from collections.abc import Mapping
from contextlib import contextmanager

from semplan.errors import SemplanError
from semplan.logic.expr import Value
from semplan.logic.gr1 import GR1Spec, location_variable
from semplan.synthesis.controller import ControllerState
from semplan.synthesis.encoding import BACKEND, primed
from semplan.synthesis.fixpoints import FixpointResult, and_exists

KEEP = "keep"  # preference: the bit keeps its current value


#: while the strategy is built, dynamic reordering sifts at most this many variables per run
SIFT_VARIABLES = 20


@contextmanager
def _bounded_sifting(bdd):
    """Bound CUDD's sifting while the strategy's layers are folded.

    The folding grows the manager past the sifting thresholds again and
    again; sifting every one of hundreds of bits each time was three
    quarters of the construction time on a 150-door office floor (13.5 s
    against 3.4 s), while sifting only the bits with the most nodes (CUDD
    takes those first) keeps the BDDs about as small.
    """
    if BACKEND != "cudd":
        yield
        return
    before = bdd.configure(max_vars=SIFT_VARIABLES)["max_vars"]
    try:
        yield
    finally:
        bdd.configure(max_vars=before)


class SymbolicStrategy:
    """Implements the ``Strategy`` protocol of :mod:`semplan.synthesis.controller` on BDDs."""

    def __init__(self, solver, fixpoint: FixpointResult):
        game = solver.game
        self._setup(solver.spec, solver.semantics, solver.encoding, game)
        self.solver = solver
        self.winning = fixpoint.winning
        self.win_next = game.prime(fixpoint.winning)
        self.env_init = game.env_init
        self.initial_states = solver.initial_states(fixpoint.winning)
        #: the next inputs the environment's safety allows from a state (it may also constrain next outputs)
        self.env_allows = self.bdd.exist(game.outputs_next, game.env_trans)
        #: every move the system's safety allows into the winning region (the choices a run may make besides the strategy's)
        self.safe = game.sys_trans & self.win_next
        #: per goal, the strategy's deterministic moves (state, next state)
        self.relations, self.waits = [], []
        with _bounded_sifting(self.bdd):
            for j, layers in enumerate(fixpoint.layers):
                relation, waits = self._prioritized(j, layers, solver.fixpoints.attractor(j, fixpoint.winning))
                self.relations.append(self._lazy(self._keeping_env_rules(relation)))
                self.waits.append(waits)
        #: the system goals as sets of transitions; a step advances the counter past every goal it meets
        self.goals = list(game.sys_live)
        self.relations, self.waits = self._moving_on(self.relations, self.waits)
        #: one lazy initial state per initial input and start region (default semantics)
        self.lazy_initial_states = self._lazy_starts(self.initial_states)

    @classmethod
    def from_parts(cls, spec: GR1Spec, semantics: str, encoding, layout, parts: Mapping[str, object]) -> "SymbolicStrategy":
        """A strategy from its BDDs (read from a controller file): no solver, no fixpoint."""
        self = cls.__new__(cls)
        self._setup(spec, semantics, encoding, layout)
        self.solver = None
        self.winning = parts["winning"]
        self.env_init = parts["env_init"]
        self.initial_states = parts["initial"]
        self.lazy_initial_states = parts["lazy_initial"]
        self.env_allows = parts["env_allows"]
        self.safe = parts["safe"]
        self.relations = list(parts["relations"])
        self.goals = list(parts["goals"])
        self.waits = [list(w) for w in parts["waits"]]
        return self

    def _setup(self, spec: GR1Spec, semantics: str, encoding, layout) -> None:
        self.spec = spec
        self.semantics = semantics
        self.encoding = encoding
        #: the bit layout: ``inputs``, ``outputs``, their primed copies, ``prime``/``unprime``, reordering
        self.game = layout
        self.bdd = layout.bdd
        self.output_preferences = self._preferences()
        #: the state bits in a fixed order, and (those bits as bytes in that order, goal) -> number: a key of 460
        #: bits is 0.5 KB so, 30 KB as a sorted tuple of pairs, and a run's look-aheads number thousands of states
        self._state_bits = tuple(layout.inputs) + tuple(layout.outputs)
        self._ids: dict[tuple[bytes, int], int] = {}
        self._moves: list | None = None
        #: per goal, the inputs that meet it whatever the robot does, and the states that meet it whatever
        #: comes next (built on first use)
        self._free: list | None = None
        self._anyway: list | None = None
        #: the support of each of the strategy's own BDDs that a step evaluates (goals, relations, waits, ...)
        self._supports: dict = {}

    def moves(self) -> list[list[tuple[object, int]]]:
        """Per goal ``j``, the strategy's moves split by the goal pursued next: ``[(transitions, next goal)]``.

        A step that meets goal ``j`` moves the counter on, and on past every
        following goal the same step also meets (as slugs does), so a step
        meeting several goals does not cost a state per goal.
        """
        if self._moves is None:
            bdd = self.bdd
            count = len(self.goals)
            self._moves = []
            for j, relation in enumerate(self.relations):
                by_next: dict[int, object] = {}
                rest = relation
                for d in range(count):
                    k = (j + d) % count
                    by_next[k] = by_next.get(k, bdd.false) | (rest & ~self.goals[k])
                    rest &= self.goals[k]
                by_next[j] |= rest  # every goal met: pursue goal j again
                self._moves.append([(u, k) for k, u in by_next.items() if u != bdd.false])
        return self._moves

    def next_goal(self, goal: int, transition_bits: Mapping[str, bool]) -> int:
        """The goal pursued after a step (current and primed bits): past every goal the step meets."""
        count = len(self.goals)
        k = goal
        for _ in range(count):
            if not self._holds(transition_bits, self.goals[k]):
                break
            k = (k + 1) % count
        return k

    def _prioritized(self, j: int, layers, attractor: list) -> tuple[object, list]:
        """The moves of the first layer that has any for (state, input), and per assumption the pairs that wait on it.

        The layers are targets over the next state, in the order of the module
        docstring; the system's safety is conjoined once, at the end
        (``sys_trans`` distributes over the union of the layers), and which
        (state, input) a layer covers is one ``and_exists``, so no layer's
        moves are built as a BDD of their own. When the environment's safety
        reads next outputs, ``cpre`` also counts a move that breaks it, so a
        state may sit in a layer by such a move alone; its uncovered pairs take
        that move at the layer of its measure (``forced``), not a later
        layer's move that stays put.
        """
        game, bdd = self.game, self.bdd
        breaks = bool(bdd.support(game.env_trans) & set(game.outputs_next))
        # (target, the assumption a move into it waits on, the states whose measure this layer is)
        own = attractor[1:] + [bdd.false]
        targets: list[tuple[object, int | None, object]] = [(game.sys_live[j] & self.win_next, None, own[0])]
        targets += [(game.prime(a), None, own[k + 1]) for k, a in enumerate(attractor[1:])]
        for r, xs in enumerate(layers.x):
            targets.append((game.prime(layers.y[r]), None, bdd.false))
            targets += [(game.prime(x) & ~game.env_live[i], i, x) for i, x in enumerate(xs)]
        chosen = covered = forced = bdd.false
        waits = [bdd.false] * len(game.env_live)
        for target, assumption, states in targets:
            chosen |= target & ~covered
            newly = and_exists(game.sys_trans, target, game.outputs_next) & ~covered
            if assumption is not None:
                waits[assumption] |= newly
            covered |= newly
            if breaks:
                forced |= states & ~covered
                covered |= forced
        relation = game.sys_trans & chosen
        if breaks:
            relation |= ~game.env_trans & (forced | ~covered)
        return relation, waits

    def _moving_on(self, relations: list, waits: list) -> tuple[list, list]:
        """Where goal ``j+1``'s move meets goal ``j`` too (always so where every move does: a false condition, a
        goal read on the current state), goal ``j`` takes that move.

        A goal read on the current state is met by the step *from* that state
        whatever the robot does, so the lazy choice of goal ``j``'s layer would
        stand still for a step; goal ``j+1``'s move meets goal ``j`` too, so the
        counter moves past ``j`` and the play is the one that pursued ``j+1``
        from here (docs/synthesis.md, "Eager strategies"). Folded from the last
        goal back, so a state that meets several goals at once takes the move
        of the first goal it does not meet; the last goal folds in goal 0's
        unfolded move. What a pair waits on comes along with its move.
        """
        bdd, game = self.bdd, self.game
        count = len(relations)
        if count < 2:
            return relations, waits
        folded, folded_waits = list(relations), list(waits)
        for j in reversed(range(count)):
            k = (j + 1) % count
            meets = bdd.exist(game.outputs_next, folded[k] & self.goals[j])
            folded[j] = (folded[k] & meets) | (relations[j] & ~meets)
            folded_waits[j] = [(mine & ~meets) | (theirs & meets) for mine, theirs in zip(waits[j], folded_waits[k])]
        return folded, folded_waits

    def _keeping_env_rules(self, relation):
        """Prefer moves that keep the environment's safety when it talks about next outputs.

        Breaking an environment rule wins the step for the system (that is how
        ``cpre`` counts it), but a controller that does it when it need not
        leaves the environment's next input without a lawful continuation.
        """
        game, bdd = self.game, self.bdd
        if not bdd.support(game.env_trans) & set(game.outputs_next):
            return relation
        lawful = relation & game.env_trans
        return lawful | (relation & ~bdd.exist(game.outputs_next, lawful))

    def _lazy(self, relation):
        """Keep only the lazy choice of next outputs, decided bit by bit, symbolically.

        For each output bit in preference order: if some choice with the
        preferred value exists (for the same state and input), drop the
        choices with the other value. The result is deterministic in the
        outputs, so stepping needs no search.
        """
        game, bdd = self.game, self.bdd
        literals = []
        for bit, wanted in self.output_preferences:
            chosen = bdd.var(primed(bit))
            literals.append(chosen.equiv(bdd.var(bit)) if wanted == KEEP else (chosen if wanted else ~chosen))
        return self._lazy_run(relation, literals, game.outputs_next)

    def _lazy_starts(self, states):
        """One lazy start of ``states`` per initial input and location: every other output false where possible.

        The location is left to the robot: a robot on site starts in the
        region it stands in (docs/robots.md, "The first state"), so an explicit
        machine keeps a start in each region the spec allows, not only in the
        lazy one.
        """
        game = self.game
        location = location_variable(self.spec)
        located = set(self.encoding.bits(location.name)) if location is not None else set()
        chosen = [bit for bit, _ in self.output_preferences if bit not in located]
        return self._lazy_run(states, [~self.bdd.var(bit) for bit in chosen], {b for b in game.outputs if b not in located})

    def _lazy_run(self, relation, literals: list, quantified):
        """The bit-by-bit choice over a run of preferred ``literals``, a whole run at a time where it can be.

        Where (for a state and input) every bit of the run can take its
        preferred value at once, the bit-by-bit choice takes each of them, so
        those moves are decided in one step; only the rest is split in halves
        (earlier bits first). Most moves leave most actions off, so the deeper
        splits work on the few moves still undecided, and their operations
        stay cheap (office floor: 10.2 s bit by bit, 4.5 s by runs).
        """
        bdd = self.bdd
        if relation == bdd.false or not literals:
            return relation
        preferred = bdd.true
        for literal in literals:
            preferred &= literal
        with_preferred = relation & preferred
        possible = bdd.exist(quantified, with_preferred)
        rest = relation & ~possible
        if rest == bdd.false or len(literals) == 1:
            return with_preferred | rest  # one bit: the other value only where the preferred one is impossible
        half = len(literals) // 2
        rest = self._lazy_run(self._lazy_run(rest, literals[:half], quantified), literals[half:], quantified)
        return with_preferred | rest

    def _preferences(self) -> list[tuple[str, object]]:
        """Next-state output bits in declaration order with the value a lazy controller prefers."""
        prefs = []
        for v in self.spec.outputs:
            wanted = KEEP if v.role in ("location", "memory") else False
            for bit in self.encoding.bits(v.name):
                prefs.append((bit, wanted))
        return prefs

    # -- bit level ---------------------------------------------------------------

    def _let(self, bits: Mapping[str, bool], function):
        """``function`` with ``bits`` substituted, for one of the strategy's own BDDs: only the bits of its
        support are given to CUDD (the same result; a 272-bit step's cube cost 3 ms a goal, its support's 6 bits
        6 us, and a look-ahead evaluates every goal at every step)."""
        support = self._supports.get(function)
        if support is None:
            support = self._supports[function] = tuple(self.bdd.support(function))
        given = {bit: bits[bit] for bit in support if bit in bits}
        return self.bdd.let(given, function) if given else function

    def _holds(self, bits: Mapping[str, bool], function) -> bool:
        return self._let(bits, function) == self.bdd.true

    def pick_initial_outputs(self, options) -> dict[str, bool]:
        """Current output bits from ``options`` (nonempty), false wherever possible, bit by bit."""
        bdd = self.bdd
        chosen: dict[str, bool] = {}
        for bit, _ in self.output_preferences:
            restricted = bdd.let({bit: False}, options)
            chosen[bit] = restricted == bdd.false
            options = bdd.let({bit: True}, options) if chosen[bit] else restricted
        return chosen

    def allowed_inputs(self, state_bits: Mapping[str, bool]):
        """The next inputs the environment's safety allows from a state (a BDD over next input bits)."""
        return self._let(state_bits, self.env_allows)

    def step_bits(self, state_bits: Mapping[str, bool], goal: int, input_bits: Mapping[str, bool]):
        """The strategy's move: (next bits, next goal), or None when no move exists."""
        bdd = self.bdd
        here = {**state_bits, **{primed(k): v for k, v in input_bits.items()}}
        moves = self._let(here, self.relations[goal])
        if moves == bdd.false:
            return None
        outputs = bdd.pick(moves, care_vars=set(self.game.outputs_next))
        nxt = {**input_bits, **{self.game.unprime_map[k]: v for k, v in outputs.items()}}
        return nxt, self.next_goal(goal, {**here, **outputs})

    def initial_bits(self, given_bits: Mapping[str, bool]) -> dict[str, bool] | None:
        """A lazy initial state agreeing with ``given_bits`` (inputs, maybe some outputs)."""
        bdd = self.bdd
        if bdd.let(dict(given_bits), bdd.exist(self.game.outputs, self.env_init)) == bdd.false:
            return None
        return self.state_bits_in(self.initial_states, given_bits)

    def state_bits_in(self, states, given_bits: Mapping[str, bool]) -> dict[str, bool] | None:
        """A state of ``states`` (a BDD over current bits) agreeing with ``given_bits``, or None.

        Inputs not given are false; outputs not given are chosen lazily (false
        wherever possible, bit by bit), as for an initial state.
        """
        bdd = self.bdd
        game = self.game
        options = bdd.let(dict(given_bits), states)
        if options == bdd.false:
            return None
        free_inputs = {n: False for n in game.inputs if n not in given_bits}
        options_with_inputs = bdd.let(free_inputs, options) if free_inputs else options
        if options_with_inputs == bdd.false:
            return None
        # given output bits are already substituted into the options, so the
        # lazy pick is free on them; what the caller gave wins
        outputs = self.pick_initial_outputs(options_with_inputs)
        return {**free_inputs, **outputs, **given_bits}

    # -- the Strategy protocol ---------------------------------------------------

    def make_state(self, bits: Mapping[str, bool], goal: int) -> ControllerState:
        values = self.encoding.decode(bits)
        key = (bytes(bits[bit] for bit in self._state_bits), goal)
        state_id = self._ids.setdefault(key, len(self._ids))
        return ControllerState(state_id, values, goal)

    def forget_states(self) -> None:
        """Number the states from 0 again, as a fresh strategy does (a new run; the table does not grow across runs)."""
        self._ids.clear()

    def _step_bits(self, state: ControllerState, following: Mapping[str, Value]) -> dict[str, bool]:
        """The bits of a step: ``state``'s current bits and ``following``'s values (all, or the inputs) as next bits."""
        return {**self._encode(state.values), **{primed(k): v for k, v in self._encode(following).items()}}

    def _inputs_of(self, values: Mapping[str, Value]) -> dict[str, Value]:
        names = {v.name for v in self.spec.inputs}
        return {k: v for k, v in values.items() if k in names}

    def _encode(self, values: Mapping[str, Value]) -> dict[str, bool]:
        known = {v.name for v in self.spec.variables}
        try:
            return self.encoding.encode({k: v for k, v in values.items() if k in known})
        except ValueError as exc:
            raise SemplanError(str(exc)) from None

    def initial(self, inputs: Mapping[str, Value]) -> ControllerState | None:
        bits = self.initial_bits(self._encode(inputs))
        return None if bits is None else self.make_state(bits, 0)

    def reenter(self, values: Mapping[str, Value], mode: int) -> ControllerState | None:
        """A winning state agreeing with ``values`` that pursues goal ``mode``; None when every such state is losing.

        For a robot found elsewhere than the controller believes (a move that
        failed half-way): the runtime gives what is true, and the strategy
        carries on from there as from any of its states. Every state of the
        winning region is winning for every goal (it is the fixpoint of all
        of them), so ``mode`` only says which goal the strategy pursues next.
        """
        if not 0 <= mode < len(self.goals):
            raise SemplanError(f"goal {mode} out of range: the strategy has {len(self.goals)} goals")
        bits = self.state_bits_in(self.winning, self._encode(values))
        return None if bits is None else self.make_state(bits, mode)

    def retarget(self, state: ControllerState, goal: int) -> ControllerState:
        """The same state pursuing ``goal`` instead: every state of the winning region is winning for every goal."""
        if not 0 <= goal < len(self.goals):
            raise SemplanError(f"goal {goal} out of range: the strategy has {len(self.goals)} goals")
        return state if state.goal == goal else self.make_state(self._encode(state.values), goal)

    def goals_met(self, state: ControllerState, following: ControllerState) -> frozenset[int]:
        """The goals the step from ``state`` to ``following`` meets (goals are sets of transitions)."""
        here = self._step_bits(state, following.values)
        return frozenset(k for k, goal in enumerate(self.goals) if self._holds(here, goal))

    def goals_free_after(self, inputs: Mapping[str, Value]) -> frozenset[int]:
        """The goals a state with these inputs meets whatever the robot and the next inputs do (``when C, X`` while C is false)."""
        bits = self._encode(self._inputs_of(inputs))
        return frozenset(k for k, free in enumerate(self._free_sets()) if self._holds(bits, free))

    def goals_met_anyway(self, state: ControllerState) -> frozenset[int]:
        """The goals the step from ``state`` meets whatever comes next (a goal read on the state it leaves)."""
        if self._anyway is None:
            nexts = set(self.game.inputs_next) | set(self.game.outputs_next)
            self._anyway = [self.bdd.forall(nexts, goal) for goal in self.goals]
        bits = self._encode(state.values)
        return frozenset(k for k, anyway in enumerate(self._anyway) if self._holds(bits, anyway))

    def conditional_goals(self) -> frozenset[int]:
        """The goals some inputs meet by themselves: goals with a condition (``when C, ...``)."""
        return frozenset(k for k, free in enumerate(self._free_sets()) if free != self.bdd.false)

    def _free_sets(self) -> list:
        """Per goal, the current inputs that meet it whatever the robot and the next inputs do (built on first use)."""
        if self._free is None:
            game = self.game
            others = set(game.outputs) | set(game.outputs_next) | set(game.inputs_next)
            self._free = [self.bdd.forall(others, goal) for goal in self.goals]
        return self._free

    def anticipate(self, state: ControllerState, inputs: Mapping[str, Value], goal: int) -> ControllerState | None:
        """The move toward ``goal`` the strategy would take from ``state`` had its inputs already been ``inputs``, if winning.

        A goal whose condition the next inputs raise is met by this step
        anyway (it reads the state the robot leaves), so the strategy's own
        move for it heads elsewhere; this is the move it makes one step
        later, taken now when it is a safe move into the winning region from
        the state as it is (a choice among winning moves).
        """
        ahead = self.make_state(self._encode({**state.values, **self._inputs_of(inputs)}), goal)
        following = self.successor(ahead, inputs)
        return following if following is not None and self.safe_move(state, following) else None

    def safe_move(self, state: ControllerState, following: ControllerState) -> bool:
        """Whether the step from ``state`` to ``following`` keeps the system's safety and stays in the winning region."""
        return self._holds(self._step_bits(state, following.values), self.safe)

    def expected_inputs(self, state: ControllerState, previous: Mapping[str, Value]) -> dict[str, Value] | None:
        """The next inputs of a cooperative world, for looking ahead: what it allows, with the strategy not waiting where it can.

        Of those, the ones closest to ``previous`` bit by bit (a sensor keeps
        its value unless a rule or a wait needs it changed): doors open when
        opened, a grab succeeds, a person leaves the room the robot waits for.
        None when the environment's safety allows no next input at all.
        """
        bdd = self.bdd
        state_bits = self._encode(state.values)
        allowed = self.allowed_inputs(state_bits)
        waiting = bdd.false
        for waits in self.waits[state.goal]:
            waiting |= self._let(state_bits, waits)
        options = allowed & ~waiting
        if options == bdd.false:
            options = allowed
        if options == bdd.false:
            return None
        wanted = self._encode({v.name: previous[v.name] for v in self.spec.inputs if v.name in previous})
        chosen: dict[str, bool] = {}
        for bit in self.game.inputs:
            name = primed(bit)
            preferred = bdd.let({name: wanted.get(bit, False)}, options)
            value = wanted.get(bit, False) if preferred != bdd.false else not wanted.get(bit, False)
            chosen[bit] = value
            options = preferred if preferred != bdd.false else bdd.let({name: value}, options)
        return self.encoding.decode(chosen)

    def waiting_on(self, state: ControllerState, inputs: Mapping[str, Value]) -> int | None:
        """The environment liveness assumption (its index) the strategy waits for on these next inputs, or None.

        None means the move it takes makes progress toward the goal it pursues
        (the goal itself, its attractor or a lower rank).
        """
        here = self._step_bits(state, self._inputs_of(inputs))
        for i, waits in enumerate(self.waits[state.goal]):
            if self._holds(here, waits):
                return i
        return None

    def successor(self, state: ControllerState, inputs: Mapping[str, Value]) -> ControllerState | None:
        input_names = [v.name for v in self.spec.inputs]
        missing = [n for n in input_names if n not in inputs]
        if missing:
            raise SemplanError(f"successor needs every input; missing: {', '.join(missing)}")
        state_bits = self._encode(state.values)
        input_bits = self._encode(self._inputs_of(inputs))
        allowed = self.bdd.let({primed(k): v for k, v in input_bits.items()}, self.allowed_inputs(state_bits))
        if allowed == self.bdd.false:
            return None
        step = self.step_bits(state_bits, state.goal, input_bits)
        if step is None:
            return None
        nxt, goal = step
        return self.make_state(nxt, goal)
