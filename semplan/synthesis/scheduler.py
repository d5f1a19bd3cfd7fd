"""Which goal the strategy pursues next: pending goals served in the cheapest order, urgent ones first.

A GR(1) strategy pursues its goals round-robin with a counter. Every state of
the winning region is winning for every goal, so the goal pursued may be
chosen afresh at any step without giving up the win, as long as every goal is
still served infinitely often. The scheduler keeps a *round*: the goals not
met since the round began (``pending``). It commits to one pending goal and
keeps it until a step meets it, with two bounded exceptions:

* **urgency**: a goal whose condition has just become true (the inputs alone
  met it at the last step, whatever the robot did, and do not now: a door
  opened, dirt appeared) is pending again and served first; each goal at most
  once a round;
* **no idling**: when the committed goal's move is a wait on an environment
  assumption and another pending goal, not yet tried since a goal was last met,
  can make progress, that one is pursued instead; when none can, the robot
  waits where the look-ahead has least left to drive.

Between two goals met there are at most ``len(pending)`` switches of the
second kind, a round re-opens each goal at most once, and the moves the
scheduler takes besides the strategy's (an urgent goal's move one step early,
a move nearer while waiting) are safe, stay in the winning region and are
finitely many per round, so every round ends and every goal is met infinitely
often: the play is winning whenever the counter strategy's is
(docs/synthesis.md, "Which goal next").

Which pending goal comes first is decided by a cost: the strategy's own moves
are played out ahead (the world cooperating: doors open when opened, a grab
succeeds, see ``SymbolicStrategy.expected_inputs``), their steps priced by
``travel`` (the runtime's: metres on the roadmap from where the robot stands),
and the order of all
pending goals with the least total cost is taken, exactly up to
``EXACT_ORDER_GOALS`` pending goals and nearest-first beyond. Without a cost
the order is the listing order from the last goal served, as the counter's.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol

from semplan.logic.expr import Value
from semplan.synthesis.controller import ControllerState

#: up to this many pending goals the order is the cheapest of all orders (memoized over end states); more: nearest first
EXACT_ORDER_GOALS = 8
#: a look-ahead gives up after this many steps (the goal counts as unreachable in the look-ahead)
PLAYOUT_STEPS = 200
#: look-aheads kept for asking again, the least recently asked dropped first: each holds a state and its inputs
#: (some 30 KB in a 225-room building), and a run asks new ones at every step it orders goals from
LEG_CACHE = 1024
#: the key of a variable a mapping does not give
ABSENT = object()

class Travel(Protocol):
    """The runtime's travel model (semplan.motion.travel.TravelCost): the robot's pose now, and what a step costs."""

    pose: object

    def start(self) -> tuple[float, float]: ...

    def step(self, pose, before: Mapping[str, Value], after: Mapping[str, Value]) -> tuple[float, tuple[float, float]]: ...


@dataclass(frozen=True)
class Leg:
    """A look-ahead: pursuing one goal from a state until a step meets it; ``inputs`` are the next ones after ``end``."""

    cost: float
    end: ControllerState
    inputs: Mapping[str, Value]
    met: frozenset[int]
    #: where the robot stands at ``end``
    pose: tuple[float, float]


class LegCache:
    """Look-aheads by (state, inputs, goal, pose), at most ``limit`` of them, the least recently asked dropped
    first. A look-ahead is a function of its key, so one dropped and asked again comes out the same."""

    def __init__(self, limit: int | None = None):
        self.limit = LEG_CACHE if limit is None else limit
        self._legs: OrderedDict[tuple, Leg | None] = OrderedDict()

    def __len__(self) -> int:
        return len(self._legs)

    def get(self, key: tuple) -> tuple[bool, Leg | None]:
        """(found, the look-ahead); a look-ahead found is now the most recently asked."""
        if key not in self._legs:
            return False, None
        self._legs.move_to_end(key)
        return True, self._legs[key]

    def put(self, key: tuple, leg: Leg | None) -> None:
        self._legs[key] = leg
        if len(self._legs) > self.limit:
            self._legs.popitem(last=False)


class GoalScheduler:
    """A :class:`~semplan.synthesis.controller.Strategy` around a strategy with re-targetable goals, for one run.

    The wrapped strategy must offer, besides the protocol, ``goals``,
    ``retarget``, ``goals_met``, ``goals_met_anyway``, ``goals_free_after``,
    ``conditional_goals``, ``waiting_on``, ``expected_inputs``,
    ``anticipate`` and ``safe_move`` (the symbolic strategy does; an explicit
    machine holds only the goals its counter reaches and offers none).
    """

    def __init__(self, strategy, travel: Travel | None = None, order: list[int] | None = None):
        self.strategy = strategy
        #: a fixed order of service (goals in turn, cycling), instead of the cheapest: for measuring the cheapest against
        self.order = order
        self.spec = strategy.spec
        self._names = tuple(v.name for v in strategy.spec.variables)
        self.travel = travel
        self.count = len(strategy.goals)
        self.pending: set[int] = set(range(self.count))
        #: goals switched away from (waiting) since a goal was last met
        self.tried: set[int] = set()
        #: goals re-opened as urgent in this round, and regions moved to while waiting in it
        self.reopened: set[int] = set()
        self.repositioned: set[str] = set()
        self.location = next((v for v in strategy.spec.variables if v.role == "location"), None)
        #: the goals with a condition, and those whose condition holds at the next state (served before the others)
        self.conditional = strategy.conditional_goals()
        self.active: frozenset[int] = frozenset()
        self._legs = LegCache()
        #: ((state id, inputs) asked, the assumption the chosen move waits for), for ``waiting_on``
        self._last_move: tuple | None = None
        #: (values, goal) -> the number of a state this run returned
        self._numbers: dict[tuple, int] = {}
        #: steps taken, and after how many steps each round ended (for reports and benchmarks)
        self.steps = 0
        self.round_ends: list[int] = []
        #: the goals in the order their rounds met them
        self.served: list[int] = []

    # -- the Strategy protocol ---------------------------------------------------

    def attach(self, robot) -> None:
        """The run's robot, whose pose the travel model starts its look-aheads from (the runtime calls this)."""
        if self.travel is not None:
            self.travel.pose = robot.pose

    def initial(self, inputs: Mapping[str, Value]) -> ControllerState | None:
        state = self.strategy.initial(inputs)
        if state is None:
            return None
        self.active = self.conditional - self.strategy.goals_free_after(inputs)
        return self._numbered(self.strategy.retarget(state, self._cheapest(state, inputs)))

    def reenter(self, values: Mapping[str, Value], mode: int) -> ControllerState | None:
        state = self.strategy.reenter(values, mode)
        return None if state is None else self._numbered(state)

    def forget_states(self) -> None:
        self._numbers.clear()
        forget = getattr(self.strategy, "forget_states", None)
        if forget is not None:
            forget()

    def _frozen(self, values: Mapping[str, Value]) -> tuple:
        """``values`` as a key: in the spec's order of variables, a tuple of the values alone (a state of 453
        variables is 4 KB so, 29 KB as sorted pairs)."""
        return tuple(values.get(name, ABSENT) for name in self._names)

    def _numbered(self, state: ControllerState) -> ControllerState:
        """``state`` numbered as the run met it: the look-ahead's states (the wrapped strategy numbers them too)
        take no numbers, so a run's states are numbered alike whatever strategy form the scheduler wraps."""
        number = self._numbers.setdefault((self._frozen(state.values), state.goal), len(self._numbers))
        return ControllerState(number, state.values, state.goal)

    def waiting_on(self, state: ControllerState, inputs: Mapping[str, Value]) -> int | None:
        """What the move last chosen from ``state`` on ``inputs`` waits for (the goal it pursued may have changed)."""
        if self._last_move is not None and self._last_move[0] == (state.id, self._frozen(inputs)):
            return self._last_move[1]
        return self.strategy.waiting_on(state, inputs)

    def successor(self, state: ControllerState, inputs: Mapping[str, Value]) -> ControllerState | None:
        strategy, asked = self.strategy, state
        own_move = strategy.successor(state, inputs)
        if own_move is None:  # the inputs break the environment's safety (or no move)
            return None
        free_here, free_next = strategy.goals_free_after(state.values), strategy.goals_free_after(inputs)
        self.active = self.conditional - free_next
        due = set(free_here - free_next) - self.reopened
        following, waits = None, None
        if due:  # conditions the next inputs raise: served before the rest of the round, from the next state on
            self.reopened |= due
            self.pending |= due
            state = strategy.retarget(state, self._cheapest(state, inputs, among=self.active | due))
            if state.goal in due:
                following = strategy.anticipate(state, inputs, state.goal)
        open_goals = self._open(strategy.goals_met_anyway(state) - due)
        if following is None:
            if state.goal not in open_goals:
                state = strategy.retarget(state, self._cheapest(state, inputs, among=open_goals))
            following = own_move if state is asked else strategy.successor(state, inputs)
            if following is None:
                return None
            waits = strategy.waiting_on(state, inputs)
            if waits is not None:
                switched = self._instead_of_waiting(state, inputs, open_goals)
                if switched is not None:
                    state, following, waits = *switched, None
                else:
                    following = self._nearer_while_waiting(state, inputs, following)
        self._last_move = ((asked.id, self._frozen(inputs)), waits)
        # the step leaves a state where a goal just due was met by its inputs alone: that does not serve it
        self._after(strategy.goals_met(state, following) - due)
        goal = state.goal if state.goal in self.pending else self._cheapest(following, inputs)
        return self._numbered(strategy.retarget(following, goal))

    def _open(self, anyway: frozenset[int]) -> set[int]:
        """The goals worth pursuing from a state whose step meets ``anyway`` regardless: pending ones, else the next round's."""
        return (self.pending - anyway) or (set(range(self.count)) - anyway) or set(range(self.count))

    # -- the round -------------------------------------------------------------------

    def _after(self, met: frozenset[int]) -> None:
        """A step met ``met``: those goals are done for this round; the step that ends a round counts for the next too."""
        self.steps += 1
        if met & self.pending:
            self.tried.clear()
            self.served.extend(sorted(met & self.pending))
        self.pending -= met
        if not self.pending:  # the round is over: every goal was met in it
            self.round_ends.append(self.steps)
            self.pending = set(range(self.count)) - met or set(range(self.count))
            self.reopened.clear()
            self.repositioned.clear()

    def _instead_of_waiting(self, state: ControllerState, inputs, open_goals: set[int]):
        """Another open goal, not tried since a goal was last met, whose move is progress: (state, following) or None."""
        strategy = self.strategy
        self.tried.add(state.goal)
        for goal in self._by_cost(state, inputs, [k for k in open_goals if k not in self.tried]):
            other = strategy.retarget(state, goal)
            if strategy.waiting_on(other, inputs) is None:
                following = strategy.successor(other, inputs)
                if following is not None:
                    return other, following
        return None

    def _nearer_while_waiting(self, state: ControllerState, inputs, following: ControllerState) -> ControllerState:
        """While only waiting is left, wait where the goal is nearest: a safe move into another region from which the
        look-ahead (the world helping) has less left to drive, when the whole way is no longer than waiting where
        the strategy would (the travel done now is travel it would do after the wait anyway).

        In GR(1) steps the corridor and the kitchen can be equally near a goal
        that needs the kitchen and something the world must do first (one step
        does both), but not in time. At most one such move per region and
        round, so the strategy's own moves follow after finitely many.
        """
        location = self.location
        if self.travel is None or location is None or len(self.repositioned) >= len(location.domain.values):
            return following
        strategy, goal, pose = self.strategy, state.goal, self.travel.start()

        def way(candidate: ControllerState) -> tuple[float, float]:
            """Metres of the step to ``candidate``, and what the look-ahead has left to drive from there."""
            price, there = self.travel.step(pose, state.values, candidate.values)
            ahead = strategy.expected_inputs(candidate, inputs)
            leg = None if ahead is None else self._leg(candidate, ahead, goal, there)
            return price, float("inf") if leg is None else leg.cost

        step, best_left = way(following)
        best, budget = following, step + best_left + 1e-6
        for region in location.domain.values:
            if region in (following.values[location.name], state.values[location.name]) or region in self.repositioned:
                continue
            candidate = ControllerState(-1, {**following.values, location.name: region}, goal)
            if not strategy.safe_move(state, candidate):
                continue
            step, remaining = way(candidate)
            if remaining < best_left - 1e-6 and step + remaining <= budget:
                best, best_left = candidate, remaining
        if best is not following:
            self.repositioned.add(best.values[location.name])
        return best

    # -- the order -------------------------------------------------------------------

    def _cheapest(self, state: ControllerState, inputs, among: set[int] | None = None) -> int:
        """The pending goal (of ``among``, when given) that the cheapest order of the pending goals serves first."""
        choices = sorted(self.pending if among is None else (among & self.pending) or among)
        choices = sorted(set(choices) & self.active) or choices  # a condition that holds is served first
        if self.order is not None:
            done = len(self.served)
            return next((k for k in self.order[done:] + self.order if k in choices), choices[0])
        if self.travel is None or len(choices) == 1:
            return min(choices, key=lambda k: (k - state.goal) % self.count)
        pose = self.travel.start()
        if len(self.pending) <= EXACT_ORDER_GOALS:
            best, memo = None, {}
            for goal in choices:
                leg = self._leg(state, inputs, goal, pose)
                if leg is None:
                    continue
                rest = self._rest(leg.end, leg.inputs, frozenset(self.pending) - leg.met - {goal}, leg.pose, memo)
                if best is None or leg.cost + rest < best[0]:
                    best = (leg.cost + rest, goal)
            if best is not None:
                return best[1]
        return self._by_cost(state, inputs, choices)[0]

    def _rest(self, state: ControllerState, inputs, remaining: frozenset[int], pose, memo: dict) -> float:
        """The least cost of serving every goal of ``remaining`` from ``state`` (Held and Karp over end states)."""
        if not remaining:
            return 0.0
        key = (self._frozen(state.values), remaining, pose)
        if key not in memo:
            best = float("inf")
            for goal in remaining:
                leg = self._leg(state, inputs, goal, pose)
                if leg is not None and leg.cost < best:
                    rest = self._rest(leg.end, leg.inputs, remaining - leg.met - {goal}, leg.pose, memo)
                    best = min(best, leg.cost + rest)
            memo[key] = best
        return memo[key]

    def _by_cost(self, state: ControllerState, inputs, goals) -> list[int]:
        """``goals`` ordered by the cost of reaching each from ``state`` (unreachable ones last, in listing order)."""
        if self.travel is None:
            return sorted(goals, key=lambda k: (k - state.goal) % self.count)
        pose = self.travel.start()

        def price(goal: int) -> float:
            leg = self._leg(state, inputs, goal, pose)
            return float("inf") if leg is None else leg.cost

        return sorted(goals, key=lambda k: (price(k), (k - state.goal) % self.count))

    def _leg(self, state: ControllerState, inputs, goal: int, pose) -> Leg | None:
        """Play the strategy ahead from ``state`` (the robot at ``pose``) pursuing ``goal`` until a step meets it (memoized)."""
        key = (self._frozen(state.values), self._frozen(inputs), goal, pose)
        found, leg = self._legs.get(key)
        if found:
            return leg
        strategy = self.strategy
        here, seen, total, met = strategy.retarget(state, goal), inputs, 0.0, frozenset()
        leg = None
        for _ in range(PLAYOUT_STEPS):
            following = strategy.successor(here, seen)
            if following is None:
                break
            price, pose = self.travel.step(pose, here.values, following.values)
            total += price
            step_met = strategy.goals_met(here, following)
            met |= step_met
            here = strategy.retarget(following, goal)
            seen = strategy.expected_inputs(here, seen)
            if seen is None:
                break
            if goal in step_met:
                leg = Leg(total, here, seen, met, pose)
                break
        self._legs.put(key, leg)
        return leg
