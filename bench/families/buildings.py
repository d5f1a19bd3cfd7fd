"""Grid buildings of 100-400 rooms in the spec language: three door layouts, a patrol through doors a person may close.

The shape is the grid world of the reactive-synthesis robotics benchmarks
(LTLMoP's and TuLiP's gridworlds: an R x C workspace of cells, each cell a
region, the robot moving to an adjacent cell per step, Wongpiromsarn, Topcu
and Murray, HSCC 2011; Kress-Gazit, Fainekos and Pappas, IEEE T-RO 2009),
with the household part of this project: walls between cells are solid, open
passages or doors. A door is the environment's (a person may close it at any
time, and a closed door blocks the robot: the compiler's house rule); the
robot may open a door it stands next to, and the door is open in the next
step. A few doors, chosen by the seed, are *sensor doors* the robot cannot
open: a person opens each of them infinitely often (a fairness assumption).
The task: start in the first room and visit the four corner rooms and a
seeded few others infinitely often (``patrol``).

Layouts (R = C = ``size``):

* ``doors``: a door in every interior wall (2RC - R - C doors);
* ``spine``: the middle row is a corridor of open passages; every column
  above and below it is a chain of rooms, each behind a door towards the
  corridor (RC - C doors);
* ``tree``: a random spanning tree of doors (seeded Kruskal over the walls)
  plus a tenth of the remaining walls as extra doors; the rest are solid.

Every instance is written with the world declared in the spec (regions,
``connects to``, ``door ... between``), so the ``.spec`` is the whole input.

    python bench/families building-tree 10 -o out/
"""

from __future__ import annotations

import random
from functools import partial

from . import Family, Instance

#: the seed of every random choice (the tree, the extra doors, the sensor doors, the rooms to visit)
SEED = 23
#: sensor doors per building (each adds a liveness assumption) and rooms to visit besides the four corners
SENSOR_DOORS = 2
EXTRA_VISITS = 2
#: the share of the walls left over from the spanning tree that get a door (layout ``tree``)
EXTRA_DOOR_SHARE = 0.1


def room(row: int, col: int) -> str:
    return f"r{row}_{col}"


def interior_walls(rows: int, cols: int) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """Every pair of side-by-side cells, row by row."""
    walls = []
    for r in range(rows):
        for c in range(cols):
            if c + 1 < cols:
                walls.append(((r, c), (r, c + 1)))
            if r + 1 < rows:
                walls.append(((r, c), (r + 1, c)))
    return walls


def layout(kind: str, rows: int, cols: int, rng: random.Random):
    """(doors, passages) of a layout: lists of cell pairs; every room is reachable through them."""
    walls = interior_walls(rows, cols)
    if kind == "doors":
        return walls, []
    if kind == "spine":
        spine = rows // 2
        passages = [w for w in walls if w[0][0] == w[1][0] == spine]
        doors = [w for w in walls if w[0][1] == w[1][1]]  # vertical neighbours: the chains up and down
        return doors, passages
    if kind == "tree":
        parent = {cell: cell for cell in ((r, c) for r in range(rows) for c in range(cols))}

        def root(cell):
            while parent[cell] != cell:
                parent[cell] = parent[parent[cell]]
                cell = parent[cell]
            return cell

        shuffled = walls[:]
        rng.shuffle(shuffled)
        tree, rest = [], []
        for a, b in shuffled:
            ra, rb = root(a), root(b)
            (tree if ra != rb else rest).append((a, b))
            parent[ra] = rb
        extra = rest[: round(EXTRA_DOOR_SHARE * len(rest))]
        return sorted(tree + extra), []
    raise ValueError(f"unknown layout {kind!r} (use doors, spine or tree)")


def building_source(kind: str, rows: int, cols: int, seed: int = SEED, fair: bool = True) -> str:
    """The ``.spec`` of a ``rows`` x ``cols`` building of layout ``kind``; the same text for the same seed.

    ``fair=False`` leaves out the sensor doors' fairness (a person may keep
    them closed), which makes a building whose patrol needs one unrealizable.
    """
    rng = random.Random(f"{kind}-{rows}x{cols}-{seed}")
    doors, passages = layout(kind, rows, cols, rng)
    names = [f"d{k}" for k in range(len(doors))]
    sensors = set(rng.sample(names, min(SENSOR_DOORS, len(names) // 2)))
    corners = list(dict.fromkeys([room(0, 0), room(0, cols - 1), room(rows - 1, cols - 1), room(rows - 1, 0)]))
    others = [room(r, c) for r in range(rows) for c in range(cols) if room(r, c) not in corners]
    visits = corners + sorted(rng.sample(others, min(EXTRA_VISITS, len(others))))
    lines = [f"# building_{kind}_{rows}x{cols} (seed {seed}): written by bench/families/buildings.py",
             "regions " + ", ".join(room(r, c) for r in range(rows) for c in range(cols))]
    lines += [f"{room(*a)} connects to {room(*b)}" for a, b in passages]
    lines += [f"door {name} between {room(*a)} and {room(*b)}" for name, (a, b) in zip(names, doors)]
    openable = [name for name in names if name not in sensors]
    lines.append("the robot starts in r0_0")
    if openable:
        lines += ["action " + ", ".join(f"open {name}" for name in openable),
                  "after the robot opens each door, it is open",
                  "never open each door unless next to it"]
    lines += [f"infinitely often {name} is open" for name in sorted(sensors) if fair]
    lines.append("patrol " + ", ".join(visits))
    return "\n".join(lines) + "\n"


def building(kind: str, size: int, cols: int | None = None) -> Instance:
    """The ``size`` x ``size`` building of layout ``kind`` (``size`` x ``cols`` when ``cols`` is given)."""
    from dataclasses import replace

    from semplan.spec import compile_text

    cols = size if cols is None else cols
    name = f"building_{kind}_{size}x{cols}"
    source = building_source(kind, size, cols)
    return Instance(replace(compile_text(source, f"{name}.spec"), name=name), source)


FAMILIES = {
    "building-doors": Family(partial(building, "doors"), sizes=(10, 12, 15), quick_sizes=(3,)),
    "building-spine": Family(partial(building, "spine"), sizes=(10, 15, 20), quick_sizes=(3,)),
    "building-tree": Family(partial(building, "tree"), sizes=(10, 15, 20), quick_sizes=(3,)),
}
