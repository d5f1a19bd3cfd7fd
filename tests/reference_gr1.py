"""An explicit-state GR(1) solver written from the definition, used only by tests.

It shares no code with :mod:`semplan.synthesis` or :mod:`semplan.logic.bitblast`:
finite domains are enumerated value by value (so a comparison on an enumeration
or an integer is evaluated directly, never through bits) and every formula is
evaluated with :func:`semplan.logic.expr.evaluate`. Clarity over speed; the
state space is capped so a mistake cannot hang a test.

The game, as the solver documents it (slugs' game):

* a state assigns every variable; from state ``s`` the environment picks next
  inputs ``x'``, then the system picks next outputs ``y'``;
* the system can force a set ``T`` of transitions from ``s`` when
  ``for all x' exists y': not env_safety(s, x'y') or (sys_safety(s, x'y') and (s, x'y') in T)``
  (``cpre``): a step that breaks an environment assumption is won by the system,
  an environment with no allowed move loses, a system with no answer loses;
* liveness formulas may mention the next state, so every liveness formula is a
  set of transitions (one without primed leaves depends on the source only); a
  side with no liveness formula has the single goal ``true``;
* the winning states are the three nested fixpoints of Bloem et al.,
  ``W = nu Z. and_j mu Y. or_i nu X. cpre((G_j and Z') or Y' or (not A_i and X'))``;
* initial conditions, ``default``: every input valuation that some state allowed
  by ``env_init`` has can be completed by outputs into a state allowed by both
  initial conditions that is winning; ``robotics``: every state allowed by both
  initial conditions is winning.
"""

from __future__ import annotations

from itertools import product

import numpy as np

from semplan.logic.expr import Expr, Value, evaluate, has_primed, variables_of
from semplan.logic.gr1 import BoolDomain, EnumDomain, GR1Spec, IntDomain, Variable

#: refuse games with more states than 10 boolean bits give
MAX_STATES = 1 << 10


def domain_values(v: Variable) -> tuple[Value, ...]:
    if isinstance(v.domain, BoolDomain):
        return (False, True)
    if isinstance(v.domain, EnumDomain):
        return v.domain.values
    if isinstance(v.domain, IntDomain):
        return tuple(range(v.domain.low, v.domain.high + 1))
    raise TypeError(f"unknown domain {v.domain!r}")


def all_assignments(variables: tuple[Variable, ...]) -> list[dict[str, Value]]:
    names = [v.name for v in variables]
    return [dict(zip(names, values)) for values in product(*(domain_values(v) for v in variables))]


class ExplicitGame:
    """The game of a spec on explicit states; state ``xi * len(outputs) + yi`` is ``inputs[xi] | outputs[yi]``."""

    def __init__(self, spec: GR1Spec):
        self.spec = spec
        self.inputs = all_assignments(spec.inputs)
        self.outputs = all_assignments(spec.outputs)
        self.states = [{**x, **y} for x in self.inputs for y in self.outputs]
        if len(self.states) > MAX_STATES:
            raise ValueError(f"{len(self.states)} states: the reference solver is for small specs only")
        self.order = {
            v.name: {value: rank for rank, value in enumerate(v.domain.values)}
            for v in spec.variables
            if isinstance(v.domain, EnumDomain)
        }
        self.env_init = self.state_table(spec.env_init)
        self.sys_init = self.state_table(spec.sys_init)
        self.env_safety = self.transition_table(spec.env_safety)
        self.sys_safety = self.transition_table(spec.sys_safety)
        self.env_liveness = [self.truth_table(c.formula) for c in spec.env_liveness] or [self.all_transitions()]
        self.sys_liveness = [self.truth_table(c.formula) for c in spec.sys_liveness] or [self.all_transitions()]

    # -- truth tables ----------------------------------------------------------

    def all_transitions(self) -> np.ndarray:
        return np.ones((len(self.states), len(self.states)), dtype=bool)

    def truth_table(self, formula: Expr) -> np.ndarray:
        """``table[s, t]``: the formula on the transition from state s to state t.

        The formula is evaluated once per distinct valuation of the variables
        it mentions, then spread over all transitions with those values.
        """
        mentioned = variables_of(formula)
        now_names = sorted(name for name, primed in mentioned if not primed)
        next_names = sorted(name for name, primed in mentioned if primed)
        now_keys = [tuple(state[n] for n in now_names) for state in self.states]
        next_keys = [tuple(state[n] for n in next_names) for state in self.states]
        now_distinct = list(dict.fromkeys(now_keys))
        next_distinct = list(dict.fromkeys(next_keys))
        table = np.array(
            [
                [evaluate(formula, dict(zip(now_names, a)), dict(zip(next_names, b)), self.order) for b in next_distinct]
                for a in now_distinct
            ],
            dtype=bool,
        )
        rows = [now_distinct.index(k) for k in now_keys]
        columns = [next_distinct.index(k) for k in next_keys]
        return table[np.ix_(rows, columns)]

    def transition_table(self, clauses) -> np.ndarray:
        table = self.all_transitions()
        for clause in clauses:
            table &= self.truth_table(clause.formula)
        return table

    def state_table(self, clauses) -> np.ndarray:
        """Initial conditions mention no next state, so any column of their transition table is theirs."""
        if any(has_primed(c.formula) for c in clauses):
            raise ValueError("an initial condition mentions the next state")
        return self.transition_table(clauses)[:, 0].copy()

    # -- the fixpoints -----------------------------------------------------------

    def cpre(self, target: np.ndarray) -> np.ndarray:
        """States from which the system forces the next transition into ``target`` (see module doc)."""
        step_won = ~self.env_safety | (self.sys_safety & target)
        by_input = step_won.reshape(len(self.states), len(self.inputs), len(self.outputs))
        return by_input.any(axis=2).all(axis=1)

    def winning(self) -> np.ndarray:
        """``nu Z. and_j mu Y. or_i nu X. cpre((G_j and Z') or Y' or (not A_i and X'))``, textbook order."""
        z = np.ones(len(self.states), dtype=bool)
        while True:
            new_z = np.ones_like(z)
            for goal in self.sys_liveness:
                new_z &= self.reach_goal(goal, z)
            if (new_z == z).all():
                return z
            z = new_z

    def reach_goal(self, goal: np.ndarray, z: np.ndarray) -> np.ndarray:
        """``mu Y. or_i nu X. cpre((goal and Z') or Y' or (not A_i and X'))``."""
        y = np.zeros_like(z)
        while True:
            reach = (goal & z[np.newaxis, :]) | y[np.newaxis, :]
            new_y = np.zeros_like(z)
            for assumption in self.env_liveness:
                x = np.ones_like(z)
                while True:
                    new_x = self.cpre(reach | (~assumption & x[np.newaxis, :]))
                    if (new_x == x).all():
                        break
                    x = new_x
                new_y |= x
            if (new_y == y).all():
                return y
            y = new_y

    # -- verdicts ----------------------------------------------------------------

    def initial_ok(self, winning: np.ndarray, semantics: str) -> bool:
        both = self.env_init & self.sys_init
        if semantics == "robotics":
            return bool((~both | winning).all())
        if semantics != "default":
            raise ValueError(f"unknown semantics {semantics!r}")
        by_input = (len(self.inputs), len(self.outputs))
        allowed = self.env_init.reshape(by_input).any(axis=1)
        good = (both & winning).reshape(by_input).any(axis=1)
        return bool((~allowed | good).all())

    def index(self, values) -> int:
        """The index of the state with these values (every variable given)."""
        return self.states.index({v.name: values[v.name] for v in self.spec.variables})


def reference_realizable(spec: GR1Spec, semantics: str = "default") -> bool:
    """The verdict of the explicit game: is the spec realizable under ``semantics``?"""
    game = ExplicitGame(spec)
    return game.initial_ok(game.winning(), semantics)


def assert_same_winning_region(game: ExplicitGame, solver) -> None:
    """The solver's whole winning region (not only its verdict) equals the reference's, state by state.

    ``solver`` is a ``semplan.synthesis.solver.Solver`` for the same spec; it is
    passed in so that this module never imports the code it checks.
    """
    symbolic = solver.winning(record=False, stop_early=False).winning
    bdd = solver.game.bdd
    for state, expected in zip(game.states, game.winning()):
        assert (bdd.let(solver.encoding.encode(state), symbolic) == bdd.true) == expected, f"state {state}"


def controller_problems(game: ExplicitGame, controller, semantics: str) -> list[str]:
    """What is wrong with an explicit controller, judged on the explicit game (empty when nothing is).

    Initial states must satisfy both initial conditions, be winning and cover
    what the semantics asks; from every reachable state each next input the
    environment's safety allows must have a successor; every transition that
    keeps the environment's safety must keep the system's and end in a winning
    state (a transition that breaks the environment's safety ends the game).
    """
    controller = controller.concrete()  # a state per input valuation: the explicit game's states
    winning = game.winning()
    index = {state.id: game.index(state.values) for state in controller.states}
    problems = []
    initial = {index[i] for i in controller.initial_ids}
    for s in sorted(initial):
        if not (game.env_init[s] and game.sys_init[s] and winning[s]):
            problems.append(f"initial state {game.states[s]} is not allowed by both initial conditions or not winning")
    allowed_start = game.env_init & game.sys_init
    if semantics == "robotics":
        wanted = set(np.flatnonzero(allowed_start).tolist())
        if wanted - initial:
            problems.append(f"robotics semantics: {len(wanted - initial)} allowed initial states are missing")
    else:
        outputs = len(game.outputs)
        started_inputs = {s // outputs for s in initial}
        needed_inputs = set(np.flatnonzero(game.env_init.reshape(-1, outputs).any(axis=1)).tolist())
        if needed_inputs - started_inputs:
            problems.append(f"no initial state for inputs {[game.inputs[x] for x in sorted(needed_inputs - started_inputs)]}")
    reachable, frontier = set(controller.initial_ids), list(controller.initial_ids)
    while frontier:
        sid = frontier.pop()
        s = index[sid]
        successors = controller.successors.get(sid, [])
        answered = {index[t] // len(game.outputs) for t in successors}
        allowed = game.env_safety[s].reshape(len(game.inputs), len(game.outputs)).any(axis=1)
        for x in np.flatnonzero(allowed):
            if x not in answered:
                problems.append(f"from {game.states[s]} no answer to inputs {game.inputs[x]}")
        for tid in successors:
            t = index[tid]
            if game.env_safety[s, t] and not (game.sys_safety[s, t] and winning[t]):
                problems.append(f"step {game.states[s]} -> {game.states[t]} breaks a safety guarantee or loses")
            if tid not in reachable:
                reachable.add(tid)
                frontier.append(tid)
    return problems


def play_problems(game: ExplicitGame, strategy, semantics: str, rng, steps: int = 12) -> list[str]:
    """Play ``strategy`` (the ``Strategy`` protocol) against random allowed inputs from ``rng``; what went wrong.

    The start gives the strategy inputs that some allowed start has (under the
    robotics semantics one allowed by both initial conditions) and takes the
    state it picks, which must be allowed by both and winning. Every state
    reached by steps that keep the environment's safety must be winning and
    every such step must keep the system's safety; the play ends early when
    the environment has no allowed input.
    """
    winning = game.winning()
    shape = (len(game.inputs), len(game.outputs))
    allowed_start = game.env_init & game.sys_init if semantics == "robotics" else game.env_init
    starts = np.flatnonzero(allowed_start.reshape(shape).any(axis=1))
    if starts.size == 0:
        return []
    given = game.inputs[rng.choice(starts.tolist())]
    state = strategy.initial(given)
    if state is None:
        return [f"no initial state for {given}"]
    s = game.index(state.values)
    if any(state.values[name] != value for name, value in given.items()) or not (
        game.env_init[s] and game.sys_init[s] and winning[s]
    ):
        return [f"initial state {state.values} for {given} is not an allowed winning start there"]
    problems = []
    for _ in range(steps):
        allowed = np.flatnonzero(game.env_safety[s].reshape(shape).any(axis=1))
        if allowed.size == 0:
            break
        inputs = game.inputs[rng.choice(allowed.tolist())]
        following = strategy.successor(state, inputs)
        if following is None:
            problems.append(f"no answer from {state.values} to allowed inputs {inputs}")
            break
        t = game.index(following.values)
        if any(following.values[name] != value for name, value in inputs.items()):
            problems.append(f"the answer {following.values} does not carry the inputs {inputs}")
        if not game.env_safety[s, t]:
            break  # the system's answer broke the environment's rule: the play is won
        if not (game.sys_safety[s, t] and winning[t]):
            problems.append(f"step {state.values} -> {following.values} breaks a safety guarantee or loses")
            break
        state, s = following, t
    return problems
