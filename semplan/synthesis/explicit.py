"""From the symbolic strategy to an explicit Mealy machine, and its minimization.

Only the states reachable under the strategy are built. From each state the
environment's possible next inputs are read off the BDD of its allowed moves
(``pick_iter`` over the next input bits), never by looping over all 2^n input
valuations, and the strategy gives one successor for each.
"""

from __future__ import annotations

import time
from collections import deque

from semplan.synthesis.controller import ControllerState, ExplicitController
from semplan.synthesis.encoding import primed
from semplan.synthesis.fixpoints import and_exists
from semplan.synthesis.strategy import SymbolicStrategy


class TooManyStates(Exception):
    """The explicit controller would exceed the state limit the caller set."""


def initial_set(strategy: SymbolicStrategy):
    """Where an explicit controller starts, as a BDD over current bits.

    Default semantics: one lazy initial state per input valuation the
    environment may start with. Robotics semantics: every state allowed by both
    initial conditions (the robot does not choose where it starts).
    """
    if strategy.semantics == "robotics":
        return strategy.initial_states
    return strategy.lazy_initial_states


def reachable_sets(strategy: SymbolicStrategy, start, max_states: int | None = None) -> list:
    """Per goal, the states reachable under the strategy with that goal pending (symbolic BFS).

    Stops with :class:`TooManyStates` as soon as more than ``max_states`` are found.
    """
    game, bdd = strategy.game, strategy.bdd
    moves = strategy.moves()
    goals = len(moves)
    current = game.inputs + game.outputs
    reach = [bdd.false] * goals
    frontier = [bdd.false] * goals
    reach[0] = frontier[0] = start
    while any(f != bdd.false for f in frontier):
        found = [bdd.false] * goals
        for j in range(goals):
            if frontier[j] == bdd.false:
                continue
            here = frontier[j] & strategy.env_allows
            for relation, next_goal in moves[j]:
                found[next_goal] |= game.unprime(and_exists(here, relation, current))
        frontier = [f & ~r for f, r in zip(found, reach)]
        reach = [r | f for r, f in zip(reach, frontier)]
        if max_states is not None:
            count = sum(int(r.count(len(current))) for r in reach)
            if count > max_states:
                raise TooManyStates(f"the controller would have more than {max_states} states ({count} found so far)")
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


def extract_explicit(strategy: SymbolicStrategy, minimize: bool = False, max_states: int | None = None,
                     max_transitions: int | None = None) -> ExplicitController:
    """The explicit controller of the states reachable under ``strategy`` (optionally minimized).

    The reachable states are found symbolically first; then one enumeration
    per goal of the strategy's (deterministic) moves from those states under
    the environment's safety lists every transition, and a breadth-first walk
    numbers the states from the initial ones.
    """
    started = time.perf_counter()
    game, bdd = strategy.game, strategy.bdd
    order = game.inputs + game.outputs
    goals = len(strategy.relations)
    was_reordering = game.reordering
    try:
        width = 2 * len(order)
        start = initial_set(strategy)
        reach = reachable_sets(strategy, start, max_states)
        game.set_reordering(False)  # the level of each bit must stay put while masks are read
        split = MaskSplitter(bdd, order)
        moves = [(reach[j] & strategy.env_allows & relation, next_goal, j) for j, pieces in enumerate(strategy.moves())
                 for relation, next_goal in pieces]
        if max_transitions is not None:
            count = sum(int(m.count(width)) for m, _, _ in moves)
            if count > max_transitions:
                raise TooManyStates(f"the controller would have {count} transitions (limit {max_transitions})")
        moves_of: dict[tuple, list[tuple]] = {}
        for transitions, next_goal, goal in moves:
            for m in minterm_masks(bdd, transitions, width):
                src, dst = split(m)
                moves_of.setdefault((src, goal), []).append((dst, next_goal))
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
    while queue:
        key = queue.popleft()
        successors[ids[key]] = [state_id(t) for t in moves_of.get(key, ())]

    decode = strategy.encoding.decode
    states = [ControllerState(i, decode({name: bool(mask >> k & 1) for k, name in enumerate(order)}), goal)
              for i, (mask, goal) in enumerate(keys)]
    controller = ExplicitController(strategy.spec, states, initial_ids, successors, strategy.semantics)
    controller.stats["extraction_seconds"] = time.perf_counter() - started
    controller.stats["states"] = len(states)
    if minimize:
        controller = minimize_controller(controller)
    return controller


def minimize_controller(controller: ExplicitController) -> ExplicitController:
    """Merge bisimilar states: equal values and equivalent successors (goal labels ignored).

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
            signature = (block_of[s.id], frozenset(block_of[t] for t in controller.successors.get(s.id, ())))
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
    initial = list(dict.fromkeys(block_of[i] for i in controller.initial_ids))
    merged = ExplicitController(controller.spec, new_states, initial, new_successors, controller.semantics, dict(controller.stats))
    merged.stats["states_before_minimization"] = len(states)
    merged.stats["states"] = len(new_states)
    merged.stats["minimization_seconds"] = time.perf_counter() - started
    return merged
