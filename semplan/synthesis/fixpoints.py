"""The GR(1) fixpoints of Bloem, Jobstmann, Piterman, Pnueli and Sa'ar (JCSS 2012).

The winning states of the system are

    W = nu Z. /\\_j mu Y. \\/_i nu X. cpre( (J^s_j /\\ Z') \\/ Y' \\/ (~J^e_i /\\ X') )

where ``cpre`` (the paper's "cox") is the controllable predecessor. As in slugs,
liveness formulas may mention the next state, so ``J^s_j`` and ``J^e_i`` are
sets of transitions and the argument of ``cpre`` is a set of transitions too.

The environment wins exactly from the complement, which is the dual fixpoint

    ~W = mu Z. \\/_j nu Y. /\\_i mu X. epre( (~J^s_j \\/ Z') /\\ Y' /\\ (J^e_i \\/ X') )

with ``epre`` the environment's controllable predecessor; it is computed only to
build a counterstrategy.

Speed-ups that keep the mathematics (each argued where it is used):
the Z update runs goal by goal (chaotic iteration), the X fixpoint of goal ``j``,
rank ``r``, assumption ``i`` restarts from its value in the previous Z round,
the Y fixpoint stops once it covers Z, and the caller may stop the Z fixpoint
as soon as Z no longer contains the initial states (Z only shrinks).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from semplan.synthesis.encoding import SymbolicGame, _bdd_module

and_exists = _bdd_module.and_exists


@dataclass
class GoalLayers:
    """What the strategy of one system goal needs from the last Z round.

    ``y[r]`` is the r-th approximant of Y (``y[0]`` is empty) and ``x[r][i]``
    the X fixpoint computed from it for environment assumption ``i``; a state in
    ``x[r][i]`` can force a step into ``y[r]``, into the goal, or into
    ``x[r][i]`` while assumption ``i`` stays false.
    """

    y: list = field(default_factory=list)
    x: list = field(default_factory=list)


@dataclass
class FixpointResult:
    winning: object
    #: per system goal, the layers of the last round (only when recorded)
    layers: list[GoalLayers]
    #: False when stopped early because Z lost an initial state
    complete: bool
    iterations: dict


class Fixpoints:
    """The fixpoint operators over one :class:`SymbolicGame`, with their precomputed parts."""

    def __init__(self, game: SymbolicGame):
        self.game = game
        bdd = game.bdd
        self.bdd = bdd
        env_support = bdd.support(game.env_trans)
        #: env safety that constrains next outputs (allowed by slugs) needs the general cpre
        self._env_reads_outputs = bool(env_support & set(game.outputs_next))
        self.sys_trans_not_env_live = [game.sys_trans & ~j for j in game.env_live]
        #: False when every assumption is true (no X fixpoint iterates; see ``x_fixpoint``)
        self._some_x_iterates = any(moves != bdd.false for moves in self.sys_trans_not_env_live)
        #: per assumption, the moves that stay anywhere while it is false (the stay term for X = true), on first use
        self._stay_anywhere: list = [None] * len(game.env_live)
        self.iterations = {"z": 0, "y": 0, "x": 0}

    # -- predecessors ------------------------------------------------------------

    def sys_moves(self, target_trans):
        """``E y'. sys_trans /\\ target``: for which (state, next input) the system can respond into target."""
        return and_exists(self.game.sys_trans, target_trans, self.game.outputs_next)

    def cpre_from_moves(self, moves):
        """``A x'. env_trans -> moves``, given ``moves`` over current bits and next inputs."""
        game = self.game
        return ~and_exists(game.env_trans, ~moves, game.inputs_next)

    def cpre(self, target_trans):
        """The paper's "cox": states from which the system forces the next transition into ``target_trans``.

        ``A x'. E y'. env_trans -> (sys_trans /\\ target)``: a system that
        falsifies the environment's safety wins that step.
        """
        game = self.game
        if self._env_reads_outputs:
            good = ~game.env_trans | (game.sys_trans & target_trans)
            return self.bdd.forall(game.inputs_next, self.bdd.exist(game.outputs_next, good))
        return self.cpre_from_moves(self.sys_moves(target_trans))

    def epre_moves(self, target_trans):
        """The environment's good moves: (state, next input) allowed by its safety such that
        every system response allowed by the system's safety lies in ``target_trans``."""
        game = self.game
        bdd = self.bdd
        if self._env_reads_outputs:
            return bdd.forall(game.outputs_next, game.env_trans & (~game.sys_trans | target_trans))
        escapes = and_exists(game.sys_trans, ~target_trans, game.outputs_next)
        return game.env_trans & ~escapes

    def epre(self, target_trans):
        """The environment's controllable predecessor: states with a good move (see ``epre_moves``)."""
        return self.bdd.exist(self.game.inputs_next, self.epre_moves(target_trans))

    # -- the system's fixpoints ----------------------------------------------------

    def x_fixpoint(self, reach_trans, reach_moves, i: int, start, unreached, lower):
        """``nu X. cpre(reach \\/ (~J^e_i /\\ X'))`` starting from ``start`` (a superset of the answer).

        ``reach_moves`` is ``sys_moves(reach_trans)``, shared by all assumptions;
        ``reach_trans`` is only read when the environment's safety reads next
        outputs. ``unreached`` is ``env_trans /\\ ~reach_moves``, shared by all
        assumptions of one Y step: with it each step is one and_exists,
        ``~E x'. unreached /\\ ~stay``. ``lower`` is a subset of the answer
        (see ``y_fixpoint``): every iterate contains the answer, so an iterate
        inside ``lower`` is the answer, without the step that would confirm it.
        Without assumption ``i`` (``J^e_i`` true) the operator does not depend
        on X, so the answer is ``cpre(reach)``, which ``lower`` contains.
        """
        game = self.game
        if not self._env_reads_outputs and self.sys_trans_not_env_live[i] == self.bdd.false:
            return lower
        x = start
        while True:
            self.iterations["x"] += 1
            game.fixpoint_step()
            if self._env_reads_outputs:
                new = self.cpre(reach_trans | (~game.env_live[i] & game.prime(x)))
            else:
                new = ~and_exists(unreached, ~self._stay(i, x), game.inputs_next)
            if new == x or new <= lower:
                return new
            x = new

    def _stay(self, i: int, x):
        """``E y'. sys_trans /\\ ~J^e_i /\\ X'``; X = true, where every X fixpoint of the first Z round starts, is cached."""
        if x == self.bdd.true:
            if self._stay_anywhere[i] is None:
                self._stay_anywhere[i] = self.bdd.exist(self.game.outputs_next, self.sys_trans_not_env_live[i])
            return self._stay_anywhere[i]
        return and_exists(self.sys_trans_not_env_live[i], self.game.prime(x), self.game.outputs_next)

    def y_fixpoint(self, j: int, z, previous: GoalLayers | None) -> tuple[object, GoalLayers]:
        """``mu Y. \\/_i nu X. cpre((J^s_j /\\ Z') \\/ Y' \\/ (~J^e_i /\\ X'))``.

        Stops as soon as Y covers ``z``: only ``Z /\\ Y`` is used by the caller and
        Y only grows, so later approximants change nothing inside Z.

        Reusing ``previous`` (the X fixpoints of the same goal in the previous Z
        round) is sound: Z only shrinks, so by monotonicity the old X at rank r,
        assumption i is a post-fixpoint of the new operator, and the greatest
        fixpoint below it is the new X.

        The system's moves into Y grow with Y; since the existential image
        distributes over union, each round adds only the moves into the states
        Y gained (its frontier) instead of recomputing the moves into all of Y.

        Each X fixpoint gets a lower bound: ``cpre(reach)`` (the operator at
        X = false, below the answer by monotonicity; one and_exists shared by
        all assumptions) united with the same assumption's X at the previous
        rank (Y grew, so the operator grew). Most X fixpoints of a Y step
        reach it at their first iterate, which then needs no confirming step.
        """
        game = self.game
        bdd = self.bdd
        goal_trans = game.sys_live[j] & game.prime(z)
        reach_trans = goal_trans
        reach_moves = None if self._env_reads_outputs else self.sys_moves(goal_trans)
        layers = GoalLayers()
        y = bdd.false
        rank = 0
        while True:
            self.iterations["y"] += 1
            game.fixpoint_step()
            xs = []
            new_y = y
            if self._env_reads_outputs:
                unreached, forced = None, self.cpre(reach_trans)
            elif self._some_x_iterates:
                unreached = game.env_trans & ~reach_moves
                forced = ~bdd.exist(game.inputs_next, unreached)
            else:  # no X step needs the conjunction: one and_exists, which never builds it
                unreached, forced = None, self.cpre_from_moves(reach_moves)
            below = layers.x[-1] if layers.x else None
            for i in range(len(game.env_live)):
                start = previous.x[rank][i] if previous is not None and rank < len(previous.x) else bdd.true
                lower = forced if below is None else forced | below[i]
                x = self.x_fixpoint(reach_trans, reach_moves, i, start, unreached, lower)
                xs.append(x)
                new_y = new_y | x
            layers.y.append(y)
            layers.x.append(xs)
            if new_y == y or (z & ~new_y) == bdd.false:
                layers.y.append(new_y)
                return new_y, layers
            if self._env_reads_outputs:
                reach_trans = reach_trans | game.prime(new_y)
            else:
                reach_moves = reach_moves | self.sys_moves(game.prime(new_y & ~y))
            y = new_y
            rank += 1

    def attractor(self, j: int, z) -> list:
        """``mu A. Z /\\ cpre((J^s_j /\\ Z') \\/ A')`` with every approximant: ``a[k]`` forces goal ``j`` in at most k steps.

        These are the states from which the system reaches its goal whatever
        the environment does, without waiting for any environment liveness;
        the strategy serves them first (the eager layers, docs/synthesis.md).
        ``a[0]`` is empty.
        """
        game = self.game
        goal_trans = game.sys_live[j] & game.prime(z)
        ranks = [self.bdd.false]
        while True:
            game.fixpoint_step()
            new = z & self.cpre(goal_trans | game.prime(ranks[-1]))
            if new == ranks[-1]:
                return ranks
            ranks.append(new)

    def z_fixpoint(self, record: bool = True, keep_going: Callable[[object], bool] | None = None) -> FixpointResult:
        """``nu Z. /\\_j Y_j(Z)``, updating Z after each goal (a chaotic iteration).

        Every intermediate Z contains the greatest fixpoint (the operator is
        monotone and Z starts at true), and a round that changes nothing proves Z
        a fixpoint, so the result is the same as the textbook iteration; the
        last round computed every Y_j from the final Z, which the strategy needs.
        ``keep_going(Z)`` returning False stops early (used when Z has already lost
        an initial state, so the answer is "unrealizable"). A goal whose Y was
        computed from the current Z is skipped: Y_j (and its layers) depend on Z
        alone, so often only the goals before Z's last change run again.
        """
        game = self.game
        bdd = self.bdd
        z = bdd.true
        previous: list[GoalLayers | None] = [None] * len(game.sys_live)
        #: the Z each goal's Y was last computed from; Y_j is a function of Z, so an unchanged Z needs no new Y_j
        computed_from: list = [None] * len(game.sys_live)
        while True:
            self.iterations["z"] += 1
            changed = False
            for j in range(len(game.sys_live)):
                if computed_from[j] is not None and computed_from[j] == z:
                    continue
                computed_from[j] = z
                y, layers = self.y_fixpoint(j, z, previous[j])
                previous[j] = layers
                new_z = z & y
                if new_z != z:
                    changed = True
                    z = new_z
                    if keep_going is not None and not keep_going(z):
                        return FixpointResult(z, [], False, dict(self.iterations))
            if not changed:
                return FixpointResult(z, previous if record else [], True, dict(self.iterations))

    # -- the environment's fixpoints (complement) ---------------------------------

    def env_x_fixpoint(self, stay_trans, i: int):
        """``mu X. epre(stay /\\ (J^e_i \\/ X'))``, with every approximant (the env's ranks toward J^e_i)."""
        game = self.game
        ranks = [self.bdd.false]
        while True:
            game.fixpoint_step()
            new = self.epre(stay_trans & (game.env_live[i] | game.prime(ranks[-1])))
            if new == ranks[-1]:
                return ranks
            ranks.append(new)

    def env_y_fixpoint(self, j: int, z_lower):
        """``nu Y. /\\_i mu X. epre((~J^s_j \\/ Z') /\\ Y' /\\ (J^e_i \\/ X'))`` with the X ranks of the last round."""
        game = self.game
        escape = ~game.sys_live[j] | game.prime(z_lower)
        y = self.bdd.true
        while True:
            stay = escape & game.prime(y)
            ranks = [self.env_x_fixpoint(stay, i) for i in range(len(game.env_live))]
            new = self.bdd.true
            for r in ranks:
                new &= r[-1]
            if new == y:
                return y, ranks
            y = new

    def env_z_fixpoint(self):
        """``mu Z. \\/_j nu Y_j``: the environment's winning states as levels.

        Returns ``levels``: a list of ``(z_below, [(y_j, x_ranks_j) per goal])``;
        from a state of level k the environment blocks some goal j with ``y_j``
        unless the system drops to ``z_below`` (a lower level).
        """
        bdd = self.bdd
        z = bdd.false
        levels = []
        while True:
            per_goal = [self.env_y_fixpoint(j, z) for j in range(len(self.game.sys_live))]
            new = z
            for y, _ in per_goal:
                new |= y
            if new == z:
                return z, levels
            levels.append((z, per_goal))
            z = new
