"""From the symbolic strategy to an explicit Mealy machine, and its minimization.

Only the states reachable under the strategy are built. From each state the
environment's possible next inputs are read off the BDD of its allowed moves
(``pick_iter`` over the next input bits), never by looping over all 2^n input
valuations, and the strategy gives one successor for each.
"""

from __future__ import annotations

import resource
import time
from collections import deque

from semplan.synthesis.controller import DEFAULT_MAX_STATES, ControllerState, ExplicitController
from semplan.synthesis.encoding import primed
from semplan.synthesis.fixpoints import and_exists
from semplan.synthesis.strategy import SymbolicStrategy


#: what one explicit state costs in memory, roughly: a decoded value per variable plus its successor list
BYTES_PER_VALUE = 120
BYTES_PER_TRANSITION = 100


class TooManyStates(Exception):
    """The explicit controller would exceed the state limit or the memory budget the caller set."""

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
                   max_memory_mb: float | None = None, allowed=None) -> list:
    """Per goal, the states reachable under the strategy with that goal pending (symbolic BFS).

    Stops with :class:`TooManyStates` as soon as more than ``max_states`` are
    found, or when the machine of the states found so far would not fit in
    ``max_memory_mb`` beside what the process holds already. ``allowed``
    (over next inputs) restricts the environment's moves further.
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
        count = sum(int(r.count(len(current))) for r in reach)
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
    whose bit L is the value of the variable at level L.

    Memoized per node and built with list comprehensions, so the cost is about
    one machine operation per assignment and level instead of a Python call
    per assignment (``pick_iter``).
    """
    memo: dict[int, list[int]] = {}
    true, false = bdd.true, bdd.false

    def level(node) -> int:
        return width if node == true or node == false else node.level

    def free(masks: list[int], low: int, high: int) -> list[int]:
        for lev in range(low, high):
            bit = 1 << lev
            masks = masks + [m | bit for m in masks]
        return masks

    def below(node) -> list[int]:
        if node == false:
            return []
        if node == true:
            return [0]
        key = int(node)
        found = memo.get(key)
        if found is None:
            lev = node.level
            low, high = node.low, node.high
            if node.negated:  # CUDD complement edge: the children belong to the regular node
                low, high = ~low, ~high
            bit = 1 << lev
            found = free(below(low), lev + 1, level(low)) + [
                m | bit for m in free(below(high), lev + 1, level(high))]
            memo[key] = found
        return found

    return free(below(u), 0, level(u))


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


def extract_explicit(strategy: SymbolicStrategy, minimize: bool = False, max_states: int | None = DEFAULT_MAX_STATES,
                     max_transitions: int | None = None, max_memory_mb: float | None = None, allowed=None,
                     every_start: bool = False) -> ExplicitController:
    """The explicit controller of the states reachable under ``strategy`` (optionally minimized).

    Capped by default, as everything that can grow exponentially: at most
    ``max_states`` states (None: no limit) and ``max_memory_mb`` of memory
    (None: half of what is free now; ``math.inf``: no limit), else
    :class:`TooManyStates`.

    The reachable states are found symbolically first; then one enumeration
    per goal of the strategy's (deterministic) moves from those states under
    the environment's safety lists every transition, and a breadth-first walk
    numbers the states from the initial ones.

    ``allowed`` (a BDD over next inputs) keeps only the environment's moves
    into those inputs, and the initial states with them. ``every_start``
    starts from every allowed initial state, not only the lazy one per
    initial input (what readers of slugs' files expect).
    """
    started = time.perf_counter()
    if max_memory_mb is None:
        max_memory_mb = default_memory_mb()
    game, bdd = strategy.game, strategy.bdd
    order = game.inputs + game.outputs
    was_reordering = game.reordering
    try:
        width = 2 * len(order)
        start = strategy.initial_states if every_start else initial_set(strategy)
        if allowed is not None:
            start &= game.unprime(allowed)
        reach = reachable_sets(strategy, start, max_states, max_memory_mb, allowed)
        env_allows = strategy.env_allows if allowed is None else strategy.env_allows & allowed
        game.set_reordering(False)  # the level of each bit must stay put while masks are read
        split = MaskSplitter(bdd, order)
        moves = [(reach[j] & env_allows & relation, next_goal, j) for j, pieces in enumerate(strategy.moves())
                 for relation, next_goal in pieces]
        if max_transitions is not None or max_memory_mb is not None:
            count = sum(int(m.count(width)) for m, _, _ in moves)
            needed = resident_mb() + count * 3 * BYTES_PER_TRANSITION / 2**20  # a mask, a list entry, a tuple
            if max_transitions is not None and count > max_transitions:
                raise TooManyStates(f"the controller would have {count} transitions (limit {max_transitions})")
            if max_memory_mb is not None and needed > max_memory_mb:
                raise TooManyStates(f"listing the controller's {count} transitions would need about {needed:.0f} MB, "
                                    f"more than the {max_memory_mb:.0f} MB allowed", sum(int(r.count(width // 2)) for r in reach))
        moves_of: dict[tuple, list[tuple]] = {}
        for transitions, next_goal, goal in moves:
            for piece, waits_on in _by_wait(strategy, transitions, goal):
                for m in minterm_masks(bdd, piece, width):
                    src, dst = split(m)
                    moves_of.setdefault((src, goal), []).append((dst, next_goal, waits_on))
        no_next = bdd.cube({primed(name): False for name in order})
        starts = sorted(split(m)[0] for m in minterm_masks(bdd, start & no_next, width))
    finally:
        game.set_reordering(was_reordering)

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

    initial_ids = [state_id((m, 0)) for m in starts]
    successors: dict[int, list[int]] = {}
    waits: dict[int, dict[int, int]] = {}
    while queue:
        key = queue.popleft()
        here = ids[key]
        successors[here] = []
        for dst, next_goal, waits_on in moves_of.get(key, ()):
            there = state_id((dst, next_goal))
            successors[here].append(there)
            if waits_on is not None:
                waits.setdefault(here, {})[there] = waits_on

    decode = strategy.encoding.decode
    states = [ControllerState(i, decode({name: bool(mask >> k & 1) for k, name in enumerate(order)}), goal)
              for i, (mask, goal) in enumerate(keys)]
    controller = ExplicitController(strategy.spec, states, initial_ids, successors, strategy.semantics, waits=waits)
    controller.stats["extraction_seconds"] = time.perf_counter() - started
    controller.stats["states"] = len(states)
    if minimize:
        controller = minimize_controller(controller)
    return controller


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
    """Merge bisimilar states: equal values and equivalent successors, each with what its move waits for (goal labels
    ignored).

    Partition refinement: start from blocks of equal values, split a block
    whenever its states reach different sets of blocks, until stable. Each
    block keeps the goal label of its smallest state.
    """
    started = time.perf_counter()
    states = controller.states
    block_of: dict[int, int] = {}
    by_values: dict[tuple, int] = {}
    for s in states:
        key = tuple(sorted(s.values.items(), key=lambda kv: kv[0]))
        block_of[s.id] = by_values.setdefault(key, len(by_values))
    count = len(by_values)
    while True:
        signatures: dict[tuple, int] = {}
        refined = {}
        for s in states:
            labels = controller.waits.get(s.id, {})
            signature = (block_of[s.id], frozenset((block_of[t], labels.get(t)) for t in controller.successors.get(s.id, ())))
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
    new_successors = {
        b: list(dict.fromkeys(block_of[t] for t in controller.successors.get(rep.id, ())))
        for b, rep in representative.items()
    }
    new_waits = {b: {block_of[t]: i for t, i in controller.waits[rep.id].items()}
                 for b, rep in representative.items() if controller.waits.get(rep.id)}
    initial = list(dict.fromkeys(block_of[i] for i in controller.initial_ids))
    merged = ExplicitController(controller.spec, new_states, initial, new_successors, controller.semantics,
                                dict(controller.stats), new_waits)
    merged.stats["states_before_minimization"] = len(states)
    merged.stats["states"] = len(new_states)
    merged.stats["minimization_seconds"] = time.perf_counter() - started
    return merged
