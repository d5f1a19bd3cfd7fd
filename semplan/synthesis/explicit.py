"""From the symbolic strategy to an explicit Mealy machine, and its minimization.

Only the states reachable under the strategy are built, and a state holds
only the inputs its moves read: the others are free (don't-cares). From each
state the transitions are read off the paths of the BDD of its moves, each
labelled by a cube of next inputs (the inputs a path does not test stay
open), never by looping over all 2^n input valuations.
"""

from __future__ import annotations

import resource
import time
from collections import deque

from semplan.synthesis.controller import DEFAULT_MAX_BYTES, DEFAULT_MAX_STATES, ControllerState, ExplicitController, Transition
from semplan.synthesis.encoding import primed
from semplan.synthesis.fixpoints import and_exists
from semplan.synthesis.strategy import SymbolicStrategy


#: what one explicit state costs in memory, roughly: a decoded value per variable plus its successor list
BYTES_PER_VALUE = 120
BYTES_PER_TRANSITION = 100
#: no transition is written in fewer bytes (``{"inputs": {}, "to": 1}``, indented as in the file)
MIN_BYTES_PER_TRANSITION = 30


class TooManyStates(Exception):
    """The explicit controller would exceed the state, transition, memory or file-size limit the caller set."""

    def __init__(self, message: str, states: int = 0, multipliers: tuple[tuple[str, float], ...] = ()):
        super().__init__(message)
        self.states = states
        #: input variables with the factor by which they multiply the states found, largest first
        self.multipliers = multipliers


def resident_mb() -> float:
    """The process's resident memory now (not the peak), in MB."""
    try:
        with open("/proc/self/statm", encoding="ascii") as fh:
            pages = int(fh.read().split()[1])
        return pages * resource.getpagesize() / 2**20
    except (OSError, ValueError, IndexError):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def default_memory_mb() -> float:
    """Half of the memory available now (the rest is for the BDDs and the machine), at least 256 MB."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return max(256.0, int(line.split()[1]) / 1024 / 2)
    except (OSError, ValueError):
        pass
    return 2048.0


def multipliers(strategy: SymbolicStrategy, states) -> tuple[tuple[str, float], ...]:
    """Which inputs multiply a set of states: per input variable, |states| / |states with it forgotten|."""
    game, bdd = strategy.game, strategy.bdd
    width = len(game.inputs) + len(game.outputs)
    total = states.count(width)
    found = []
    for v in strategy.spec.inputs:
        bits = strategy.encoding.bits(v.name)
        without = bdd.exist(set(bits), states).count(width - len(bits))
        if without and total / without > 1.0:
            found.append((v.name, total / without))
    found.sort(key=lambda item: -item[1])
    return tuple(found[:8])


def inputs_bdd(strategy: SymbolicStrategy, valuations) -> object:
    """The given input valuations (mappings of input variables to values), as a BDD over next input bits."""
    bdd = strategy.bdd
    names = {v.name for v in strategy.spec.inputs}
    result = bdd.false
    for values in valuations:
        bits = strategy.encoding.encode({k: v for k, v in values.items() if k in names})
        result |= bdd.cube({primed(k): v for k, v in bits.items()})
    return result


def initial_set(strategy: SymbolicStrategy):
    """Where an explicit controller starts, as a BDD over current bits.

    Default semantics: one lazy initial state per input valuation the
    environment may start with. Robotics semantics: every state allowed by both
    initial conditions (the robot does not choose where it starts).
    """
    if strategy.semantics == "robotics":
        return strategy.initial_states
    return strategy.lazy_initial_states


def reachable_sets(strategy: SymbolicStrategy, start, max_states: int | None = None,
                   max_memory_mb: float | None = None, allowed=None, forget=frozenset()) -> list:
    """Per goal, the states reachable under the strategy with that goal pending (symbolic BFS).

    Stops with :class:`TooManyStates` as soon as more than ``max_states`` are
    found, or when the machine of the states found so far would not fit in
    ``max_memory_mb`` beside what the process holds already. ``allowed``
    (over next inputs) restricts the environment's moves further. States are
    counted with the bits of ``forget`` (the free inputs) left open.
    """
    game, bdd = strategy.game, strategy.bdd
    moves = strategy.moves()
    goals = len(moves)
    current = game.inputs + game.outputs
    reach = [bdd.false] * goals
    frontier = [bdd.false] * goals
    reach[0] = frontier[0] = start
    env_allows = strategy.env_allows if allowed is None else strategy.env_allows & allowed
    per_state = BYTES_PER_VALUE * len(strategy.spec.variables) + BYTES_PER_TRANSITION
    while any(f != bdd.false for f in frontier):
        found = [bdd.false] * goals
        for j in range(goals):
            if frontier[j] == bdd.false:
                continue
            here = frontier[j] & env_allows
            for relation, next_goal in moves[j]:
                found[next_goal] |= game.unprime(and_exists(here, relation, current))
        frontier = [f & ~r for f, r in zip(found, reach)]
        reach = [r | f for r, f in zip(reach, frontier)]
        if max_states is None and max_memory_mb is None:
            continue
        count = sum(int(bdd.exist(forget, r).count(len(current) - len(forget))) for r in reach)
        too_many = max_states is not None and count > max_states
        needed = resident_mb() + count * per_state / 2**20
        if too_many or (max_memory_mb is not None and needed > max_memory_mb):
            every = bdd.false
            for r in reach:
                every |= r
            limit = (f"more than {max_states} states" if too_many
                     else f"more memory than the {max_memory_mb:.0f} MB allowed (about {needed:.0f} MB)")
            raise TooManyStates(f"the explicit controller would have {limit}: {count} states found so far",
                                count, multipliers(strategy, every))
    return reach


def minterm_masks(bdd, u, width: int) -> list[int]:
    """Every satisfying assignment of ``u`` over the variables at levels ``0..width-1``, as an int
    whose bit L is the value of the variable at level L (every level fixed: :func:`path_masks`)."""
    return [value for _, value in path_masks(bdd, u, width, (1 << width) - 1)]


class MaskSplitter:
    """Turns a level mask over current and next bits into two ints with bit k = k-th variable of ``order``.

    Works for any variable order (reordering may have swapped a bit and its
    next copy) with one table lookup per byte of the mask.
    """

    def __init__(self, bdd, order: list[str]):
        levels = bdd.var_levels
        width = 2 * len(order)
        owner = [(0, 0)] * width  # level -> (state bit, next bit) contributions
        for k, name in enumerate(order):
            owner[levels[name]] = (1 << k, 0)
            owner[levels[primed(name)]] = (0, 1 << k)
        self.tables = []
        for base in range(0, width, 8):
            table = []
            for byte in range(256):
                src = dst = 0
                for b in range(8):
                    if byte >> b & 1 and base + b < width:
                        src |= owner[base + b][0]
                        dst |= owner[base + b][1]
                table.append((src, dst))
            self.tables.append(table)

    def __call__(self, mask: int) -> tuple[int, int]:
        src = dst = 0
        for table in self.tables:
            s, d = table[mask & 255]
            src |= s
            dst |= d
            mask >>= 8
        return src, dst


class Machine:
    """The explicit machine read off the strategy's BDDs, one state at a time.

    A state is a valuation of the outputs, the goal pursued and the inputs
    its moves read at that valuation: the inputs on which the moves from
    those outputs (the strategy's, from the reachable states, restricted to
    the outputs) do not depend are free there, and the state leaves them
    open. Its transitions are the paths of its moves over the next bits: a
    BDD's paths are disjoint, so are the cubes of a state. A cube fixes the
    outputs and every input a path tests (whole variables), and the inputs
    the state it goes to holds; the others are don't-cares.
    """

    def __init__(self, strategy: SymbolicStrategy, reach: list, env_allows, max_memory_mb: float | None = None):
        game, bdd = strategy.game, strategy.bdd
        self.max_memory_mb = max_memory_mb
        #: transitions listed so far (of every state of the outputs visited, reached or not yet)
        self.listed = 0
        self.bdd, self.encoding = bdd, strategy.encoding
        self.order = order = game.inputs + game.outputs
        index = {b: k for k, b in enumerate(order)}
        self.width = 2 * len(order)
        self.split = MaskSplitter(bdd, order)
        self.inputs = set(game.inputs)
        self.outputs = list(game.outputs)
        self.output_mask = sum(1 << index[b] for b in game.outputs)
        self.input_mask = sum(1 << index[b] for b in game.inputs)
        #: per input variable, the order mask of its bits
        self.variable_masks = [sum(1 << index[b] for b in strategy.encoding.bits(v.name)) for v in strategy.spec.inputs]
        self.next_outputs = sum(1 << bdd.var_levels[primed(b)] for b in game.outputs)
        #: per goal, its moves from the reachable states, split by next goal and by the assumption a move waits on
        self.pieces = [[(piece, next_goal, waits_on)
                        for relation, next_goal in goal_moves
                        for piece, waits_on in _by_wait(strategy, reach[j] & env_allows & relation, j)
                        if piece != bdd.false]
                       for j, goal_moves in enumerate(strategy.moves())]
        self._at: dict[tuple[int, int], tuple[list, int]] = {}
        self._transitions: dict[tuple[int, int], dict[int, list[tuple]]] = {}
        self._decoded: dict[tuple[int, int], dict] = {}

    def whole(self, mask: int) -> int:
        """``mask`` with every input variable it touches in full."""
        for m in self.variable_masks:
            if mask & m:
                mask |= m
        return mask

    def outputs_cube(self, outputs: int) -> dict[str, bool]:
        return {b: bool(outputs >> k & 1) for k, b in enumerate(self.order) if self.output_mask >> k & 1}

    def at(self, outputs: int, goal: int) -> tuple[list, int]:
        """The moves of ``goal`` from the outputs ``outputs`` (an order mask), and the inputs they read there."""
        key = (outputs, goal)
        found = self._at.get(key)
        if found is None:
            cube = self.outputs_cube(outputs)
            moves = [(self.bdd.let(cube, piece), next_goal, waits_on) for piece, next_goal, waits_on in self.pieces[goal]]
            read = {b for u, _, _ in moves for b in self.bdd.support(u) if b in self.inputs}
            found = self._at[key] = (moves, self.whole(self.order_mask(read)))
        return found

    def order_mask(self, bits) -> int:
        return sum(1 << k for k, b in enumerate(self.order) if b in bits)

    def held(self, outputs: int, goal: int) -> int:
        """What the state of ``outputs`` pursuing ``goal`` holds: the outputs and the inputs read there."""
        return self.output_mask | self.at(outputs, goal)[1]

    def transitions(self, value: int, goal: int) -> list[tuple]:
        """The transitions of the state ``value`` (an order mask of the bits it holds) pursuing ``goal``: per path,
        (cube fixed bits, cube values, target key, waits)."""
        outputs = value & self.output_mask
        return self.from_outputs(outputs, goal).get(value & self.at(outputs, goal)[1], [])

    def from_outputs(self, outputs: int, goal: int) -> dict[int, list[tuple]]:
        """The transitions of every state of ``outputs`` pursuing ``goal``, by the values of the inputs read there.

        One walk over the paths of the moves, which fix the inputs read (so a
        path is one state's) and the next outputs; paths of one state part at
        a next bit, so their cubes are disjoint.
        """
        key = (outputs, goal)
        found = self._transitions.get(key)
        if found is not None:
            return found
        moves, read = self.at(outputs, goal)
        always = self.next_outputs | sum(1 << self.bdd.var_levels[b] for k, b in enumerate(self.order) if read >> k & 1)
        found = self._transitions[key] = {}
        for u, next_goal, waits_on in moves:
            _check_memory(self.listed + path_count(self.bdd, u, self.width, always), self.max_memory_mb)
            for fixed_levels, value_levels in path_masks(self.bdd, u, self.width, always):
                _, fixed = self.split(fixed_levels)
                source, after = self.split(value_levels)
                target_outputs = after & self.output_mask
                needed = self.whole(fixed & self.input_mask) | self.at(target_outputs, next_goal)[1]
                missing = needed & ~fixed
                target = self.held(target_outputs, next_goal)
                listed = found.setdefault(source & read, [])
                for extra in _subsets(missing):
                    listed.append(((needed, (after & self.input_mask) | extra), (target, (after | extra) & target),
                                   next_goal, waits_on))
                self.listed += 1 << bin(missing).count("1")
            _check_memory(self.listed, self.max_memory_mb)
        return found

    def values(self, fixed: int, value: int) -> dict:
        """The variables whose bits ``fixed`` (an order mask) holds, decoded from ``value``."""
        key = (fixed, value)
        found = self._decoded.get(key)
        if found is None:
            found = self._decoded[key] = self.encoding.decode(
                {name: bool(value >> k & 1) for k, name in enumerate(self.order) if fixed >> k & 1})
        return found

    def starts(self, start) -> list[tuple[int, int]]:
        """The initial states: per start, its outputs, the inputs read there and those the start set reads there."""
        bdd = self.bdd
        found = []
        outputs_only = bdd.exist(self.inputs, start)
        output_levels = sum(1 << bdd.var_levels[b] for b in self.outputs)
        for _, levels in path_masks(bdd, outputs_only, self.width, output_levels):
            outputs = self.split(levels)[0]
            here = bdd.let(self.outputs_cube(outputs), start)
            held = self.held(outputs, 0) | self.whole(self.order_mask(set(bdd.support(here))))
            kept = {b for k, b in enumerate(self.order) if held >> k & 1 and b in self.inputs}
            input_levels = sum(1 << bdd.var_levels[b] for b in kept)
            for _, values in path_masks(bdd, bdd.exist(self.inputs - kept, here), self.width, input_levels):
                found.append((held, outputs | self.split(values)[0]))
        return sorted(found)


def _subsets(mask: int):
    """Every mask whose bits are some of ``mask``'s."""
    sub = mask
    while True:
        yield sub
        if sub == 0:
            return
        sub = (sub - 1) & mask


def path_masks(bdd, u, width: int, always: int) -> list[tuple[int, int]]:
    """The paths of ``u`` over the levels ``0..width-1`` as (fixed levels, their values) level masks: disjoint cubes.

    The levels of ``always`` a path skips are expanded (both values), the
    others stay open. Memoized per node and built with list comprehensions,
    so the cost is about one machine operation per path and level instead of
    a Python call per path (``pick_iter``).
    """
    memo: dict[int, list[tuple[int, int]]] = {}
    true, false = bdd.true, bdd.false

    def level(node) -> int:
        return width if node == true or node == false else node.level

    def expand(paths: list, low: int, high: int) -> list:
        skipped = always & ((1 << high) - (1 << low))
        while skipped:
            bit = skipped & -skipped
            paths = [(f | bit, v) for f, v in paths] + [(f | bit, v | bit) for f, v in paths]
            skipped ^= bit
        return paths

    def below(node) -> list:
        if node == false:
            return []
        if node == true:
            return [(0, 0)]
        key = int(node)
        found = memo.get(key)
        if found is None:
            lev = node.level
            low, high = node.low, node.high
            if node.negated:  # CUDD complement edge: the children belong to the regular node
                low, high = ~low, ~high
            bit = 1 << lev
            under_low, under_high = below(low), below(high)
            if always >> (lev + 1):  # expand only where a path skips a level of ``always``
                under_low, under_high = expand(under_low, lev + 1, level(low)), expand(under_high, lev + 1, level(high))
            found = [(f | bit, v) for f, v in under_low] + [(f | bit, v | bit) for f, v in under_high]
            memo[key] = found
        return found

    return expand(below(u), 0, level(u))


def path_count(bdd, u, width: int, always: int) -> int:
    """How many paths :func:`path_masks` lists, without listing them (a count per node)."""
    memo: dict[int, int] = {}
    true, false = bdd.true, bdd.false

    def level(node) -> int:
        return width if node == true or node == false else node.level

    def times(count: int, low: int, high: int) -> int:
        return count << bin(always & ((1 << high) - (1 << low))).count("1")

    def below(node) -> int:
        if node == false or node == true:
            return int(node == true)
        key = int(node)
        if key not in memo:
            low, high = (~node.low, ~node.high) if node.negated else (node.low, node.high)
            memo[key] = (times(below(low), node.level + 1, level(low))
                         + times(below(high), node.level + 1, level(high)))
        return memo[key]

    return times(below(u), 0, level(u))


def extract_explicit(strategy: SymbolicStrategy, minimize: bool = False, max_states: int | None = DEFAULT_MAX_STATES,
                     max_transitions: int | None = None, max_memory_mb: float | None = None, allowed=None,
                     every_start: bool = False, max_bytes: int | None = DEFAULT_MAX_BYTES) -> ExplicitController:
    """The explicit controller of the states reachable under ``strategy`` (optionally minimized).

    Capped by default, as everything that can grow exponentially: at most
    ``max_states`` states (None: no limit), ``max_memory_mb`` of memory
    (None: half of what is free now; ``math.inf``: no limit) and a JSON file
    of about ``max_bytes`` (None: no limit), else :class:`TooManyStates`.

    The reachable states are found symbolically first; then a breadth-first
    walk from the initial states lists each state's transitions from the BDD
    of its moves (see :class:`Machine`) and numbers the states it reaches.

    ``allowed`` (a BDD over next inputs) keeps only the environment's moves
    into those inputs, and the initial states with them. ``every_start``
    starts from every allowed initial state, not only the lazy one per
    initial input (what readers of slugs' files expect).
    """
    started = time.perf_counter()
    if max_memory_mb is None:
        max_memory_mb = default_memory_mb()
    game = strategy.game
    was_reordering = game.reordering
    start = strategy.initial_states if every_start else initial_set(strategy)
    if allowed is not None:
        start &= game.unprime(allowed)
    reach = reachable_sets(strategy, start, max_states, max_memory_mb, allowed, forget=set(game.inputs))
    env_allows = strategy.env_allows if allowed is None else strategy.env_allows & allowed
    ids: dict[tuple, int] = {}
    keys: list[tuple] = []
    queue: deque[tuple] = deque()

    def state_id(key: tuple) -> int:
        found = ids.get(key)
        if found is None:
            found = ids[key] = len(keys)
            keys.append(key)
            queue.append(key)
        return found

    transitions: dict[int, list[Transition]] = {}
    count = 0
    try:
        game.set_reordering(False)  # the level of each bit must stay put while masks are read
        machine = Machine(strategy, reach, env_allows, max_memory_mb)
        initial_ids = [state_id((held, value, 0)) for held, value in machine.starts(start)]
        while queue:
            held, value, goal = key = queue.popleft()
            here = ids[key]
            transitions[here] = [Transition(machine.values(*cube), state_id((*target, next_goal)), waits_on)
                                 for cube, target, next_goal, waits_on in machine.transitions(value, goal)]
            count += len(transitions[here])
            if here % 256 == 0 or not queue:
                _check_caps(len(keys), count, max_states, max_transitions, max_bytes)
    finally:
        game.set_reordering(was_reordering)
    states = [ControllerState(i, machine.values(held, value), goal) for i, (held, value, goal) in enumerate(keys)]
    controller = ExplicitController(strategy.spec, states, initial_ids, semantics=strategy.semantics,
                                    transitions=transitions)
    controller.stats["extraction_seconds"] = time.perf_counter() - started
    controller.stats["states"] = len(states)
    controller.stats["transitions"] = count
    if minimize:
        controller = minimize_controller(controller)
    controller.stats["estimated_bytes"] = size = controller.estimated_bytes()
    if max_bytes is not None and size > max_bytes:
        raise TooManyStates(f"the explicit controller's JSON would take about {size / 2**20:.1f} MB, more than the "
                            f"{max_bytes / 2**20:.0f} MB allowed: {len(controller.states)} states, "
                            f"{controller.stats['transitions']} transitions", len(controller.states))
    return controller


def _check_memory(listed: int, max_memory_mb: float | None) -> None:
    """Stop listing transitions as soon as those listed would not fit beside what the process holds."""
    needed = resident_mb() + listed * 3 * BYTES_PER_TRANSITION / 2**20  # a cube, a list entry, a tuple
    if max_memory_mb is not None and needed > max_memory_mb:
        raise TooManyStates(f"listing the controller's transitions would need more memory than the "
                            f"{max_memory_mb:.0f} MB allowed (about {needed:.0f} MB for the {listed} listed so far)")


def _check_caps(states: int, transitions: int, max_states: int | None, max_transitions: int | None,
                max_bytes: int | None) -> None:
    """Stop the walk as soon as the machine found so far passes a cap (states, transitions, file size)."""
    if max_states is not None and states > max_states:
        raise TooManyStates(f"the explicit controller would have more than {max_states} states: {states} found so far",
                            states)
    if max_transitions is not None and transitions > max_transitions:
        raise TooManyStates(f"the controller would have more than {max_transitions} transitions", states)
    if max_bytes is not None and transitions * MIN_BYTES_PER_TRANSITION > max_bytes:
        raise TooManyStates(f"the explicit controller's JSON would take more than the {max_bytes / 2**20:.0f} MB "
                            f"allowed: {transitions} transitions found so far", states)


def _by_wait(strategy: SymbolicStrategy, transitions, goal: int) -> list[tuple[object, int | None]]:
    """``transitions`` split by the liveness assumption the strategy's move waits for (None: progress)."""
    bdd = strategy.bdd
    pieces, rest = [], transitions
    for i, waits in enumerate(strategy.waits[goal]):
        waiting = rest & waits
        if waiting != bdd.false:
            pieces.append((waiting, i))
            rest &= ~waits
    return pieces + [(rest, None)]


def minimize_controller(controller: ExplicitController) -> ExplicitController:
    """Merge bisimilar states: equal values and equivalent transitions (each cube with what its move waits for; goal
    labels ignored).

    Partition refinement: start from blocks of equal values, split a block
    whenever its states reach different blocks on some cube, until stable.
    Each block keeps the goal label of its smallest state. Equal cubes are
    compared as written (a state whose cubes split the inputs otherwise
    stays apart: the result is smaller, not always the smallest).
    """
    started = time.perf_counter()
    states = controller.states
    block_of: dict[int, int] = {}
    by_values: dict[tuple, int] = {}
    for s in states:
        key = tuple(sorted(s.values.items(), key=lambda kv: kv[0]))
        block_of[s.id] = by_values.setdefault(key, len(by_values))
    cubes = {s.id: [(tuple(sorted(t.inputs.items())), t.target, t.waits) for t in controller.transitions.get(s.id, ())]
             for s in states}
    count = len(by_values)
    while True:
        signatures: dict[tuple, int] = {}
        refined = {}
        for s in states:
            signature = (block_of[s.id], frozenset((cube, block_of[t], waits) for cube, t, waits in cubes[s.id]))
            refined[s.id] = signatures.setdefault(signature, len(signatures))
        block_of = refined
        if len(signatures) == count:
            break
        count = len(signatures)
    representative: dict[int, ControllerState] = {}
    for s in states:
        block = block_of[s.id]
        if block not in representative or s.id < representative[block].id:
            representative[block] = s
    new_states = [ControllerState(b, rep.values, rep.goal) for b, rep in sorted(representative.items())]
    new_transitions = {
        b: [Transition(dict(cube), target, waits)
            for cube, target, waits in dict.fromkeys((c, block_of[t], w) for c, t, w in cubes[rep.id])]
        for b, rep in representative.items()
    }
    initial = list(dict.fromkeys(block_of[i] for i in controller.initial_ids))
    merged = ExplicitController(controller.spec, new_states, initial, semantics=controller.semantics,
                                stats=dict(controller.stats), transitions=new_transitions)
    merged.stats["states_before_minimization"] = len(states)
    merged.stats["states"] = len(new_states)
    merged.stats["transitions"] = sum(len(ts) for ts in new_transitions.values())
    merged.stats["minimization_seconds"] = time.perf_counter() - started
    return merged
