"""Pursuit-evasion on an n x n grid with every move enumerated: transitions as flat disjunctions of cubes.

The game is the moving-obstacle / evasion game of the GR(1) literature (the
``EvasionOnGrid`` and ``moving_obstacle`` examples shipped with slugs, Ehlers
and Raman, CAV 2016; the robot-and-obstacle workspaces of Kress-Gazit,
Fainekos and Pappas, IEEE T-RO 2009): an obstacle (the environment) and a
robot (the system) each move to a neighbouring cell or stay, the obstacle
never steps onto the robot, the robot never steps onto the obstacle's next
cell, the obstacle returns to the centre infinitely often and the robot
visits two opposite corners infinitely often.

What this family adds is the *shape* in which tools that enumerate a grid
(LTLMoP's region adjacency over bit-encoded regions, the same paper) write
such a game: each coordinate is a binary number of ``ceil(log2 n)`` boolean
bits, and every rule is a flat disjunction of full cubes, one cube per
allowed (cell, next cell) pair, with no shared subformula and no
comparator. A 32 x 32 grid is 20 bits and about 1.4 MB of slugsin; 48 x 48
about 3.5 MB.
"""

from __future__ import annotations

from semplan.logic.expr import Expr, Not, Var, conj, disj
from semplan.logic.gr1 import Clause, GR1Spec, Variable

from . import Family, Instance

#: each player's two coordinates, named by their bits: ox0.., oy0.. for the obstacle, rx0.., ry0.. for the robot
OBSTACLE, ROBOT = ("ox", "oy"), ("rx", "ry")


def _cube(player: tuple[str, str], cell: tuple[int, int], width: int, primed: bool) -> list[Expr]:
    """The literals saying ``player`` stands on ``cell`` (fresh nodes, so the writer shares none of them)."""
    literals: list[Expr] = []
    for axis, value in zip(player, cell):
        for bit in range(width):
            var = Var(f"{axis}{bit}", primed)
            literals.append(var if value >> bit & 1 else Not(var))
    return literals


def _moves(player: tuple[str, str], n: int, width: int) -> Expr:
    """Every (cell, next cell) pair of one step or a stay, as one flat disjunction of cubes."""
    cubes = []
    for x in range(n):
        for y in range(n):
            for dx, dy in ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)):
                if 0 <= x + dx < n and 0 <= y + dy < n:
                    cubes.append(conj(_cube(player, (x, y), width, False)
                                      + _cube(player, (x + dx, y + dy), width, True)))
    return disj(cubes)


def _meet(a: tuple[str, str], a_primed: bool, b: tuple[str, str], b_primed: bool, n: int, width: int) -> Expr:
    """Both players on one cell, every cell enumerated."""
    return disj(conj(_cube(a, (x, y), width, a_primed) + _cube(b, (x, y), width, b_primed))
                for x in range(n) for y in range(n))


def _at(player: tuple[str, str], cell: tuple[int, int], width: int) -> Expr:
    return conj(_cube(player, cell, width, False))


def pursuit(n: int) -> Instance:
    width = max(1, (n - 1).bit_length())
    variables = tuple(Variable(f"{axis}{bit}", owner) for player, owner in ((OBSTACLE, "env"), (ROBOT, "sys"))
                      for axis in player for bit in range(width))
    centre, low, high = (n // 2, n // 2), (0, 0), (n - 1, n - 1)
    spec = GR1Spec(
        variables,
        env_init=(Clause(_at(OBSTACLE, centre, width), text="the obstacle starts in the centre"),),
        sys_init=(Clause(_at(ROBOT, low, width), text="the robot starts in a corner"),),
        env_safety=(Clause(_moves(OBSTACLE, n, width), text="the obstacle moves one cell or stays"),
                    Clause(Not(_meet(OBSTACLE, True, ROBOT, False, n, width)),
                           text="the obstacle never steps onto the robot")),
        sys_safety=(Clause(_moves(ROBOT, n, width), text="the robot moves one cell or stays"),
                    Clause(Not(_meet(ROBOT, True, OBSTACLE, True, n, width)),
                           text="the robot never steps onto the obstacle's next cell")),
        env_liveness=(Clause(_at(OBSTACLE, centre, width), text="the obstacle returns to the centre"),),
        sys_liveness=(Clause(_at(ROBOT, low, width), text="visit the lower left corner"),
                      Clause(_at(ROBOT, high, width), text="visit the upper right corner")),
        name=f"pursuit_dnf_{n}x{n}",
    )
    return Instance(spec)


FAMILY = Family(pursuit, sizes=(16, 24, 28, 32, 40, 48), quick_sizes=(4, 8))
