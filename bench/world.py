"""Benchmark of the world layer: loading (with validation), the abstraction function, free points.

For each map the loader runs a few times; then seeded uniform points over the
map's bounds are located by the R-tree index and by a plain scan over every
region (the definition), which must agree. Besides the given maps, generated
grids of N rooms (``--grid``) measure how loading grows with the map: every
room is 4 m square with a 1 m gap in each inner wall, a third of the gaps are
doors, and every tenth room has an area nested in it. Times are wall-clock.

    python bench/world.py [--points 20000] [--seed 0] [--grid 100,400,1000] [maps/house.yaml ...]
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table
from shapely.geometry import Point

from semplan.world.loader import load_floorplan

REPO = Path(__file__).resolve().parent.parent


def grid_map(rooms: int) -> str:
    """The YAML of a square-ish grid of ``rooms`` rooms (the last row may be short) joined by wall gaps."""
    side = math.ceil(math.sqrt(rooms))
    cells = [(i % side, i // side) for i in range(rooms)]
    present = set(cells)
    lines = ["robot: {radius: 0.25, start: [2.0, 2.0]}", "regions:"]
    for x, y in cells:
        lines.append(f"  r{x}_{y}: {{box: [{4 * x}, {4 * y}, {4 * x + 4}, {4 * y + 4}]}}")
        if (x + y * side) % 10 == 0:
            lines.append(f"  a{x}_{y}: {{box: [{4 * x + 2.5}, {4 * y + 2.5}, {4 * x + 3.5}, {4 * y + 3.5}]}}")
    walls, doors = [], []
    for x, y in cells:
        for dx, dy in ((1, 0), (0, 1)):
            # the wall on the cell's right (dx) or top (dy) side, from one corner to the other
            x0, y0 = (4 * x + 4, 4 * y) if dx else (4 * x, 4 * y + 4)
            ux, uy = (0, 1) if dx else (1, 0)
            if (x + dx, y + dy) not in present:
                walls.append(((x0, y0), (x0 + 4 * ux, y0 + 4 * uy)))
                continue
            walls.append(((x0, y0), (x0 + 1.5 * ux, y0 + 1.5 * uy)))
            walls.append(((x0 + 2.5 * ux, y0 + 2.5 * uy), (x0 + 4 * ux, y0 + 4 * uy)))
            if (x + y) % 3 == 0:
                doors.append((f"d{x}_{y}_{'e' if dx else 'n'}", (x, y), (x + dx, y + dy),
                              ((x0 + 1.5 * ux, y0 + 1.5 * uy), (x0 + 2.5 * ux, y0 + 2.5 * uy))))
        if x == 0:
            walls.append(((0, 4 * y), (0, 4 * y + 4)))
        if y == 0:
            walls.append(((4 * x, 0), (4 * x + 4, 0)))
    lines.append("walls:")
    lines += [f"  - {{points: [[{a[0]}, {a[1]}], [{b[0]}, {b[1]}]], thickness: 0.1}}" for a, b in walls]
    if doors:
        lines.append("doors:")
        for name, (ax, ay), (bx, by), (p, q) in doors:
            lines.append(f"  {name}: {{joins: [r{ax}_{ay}, r{bx}_{by}], opening: [[{p[0]}, {p[1]}], [{q[0]}, {q[1]}]]}}")
    return "\n".join(lines) + "\n"


def by_scan(plan, x: float, y: float) -> str | None:
    """The abstraction rule evaluated against every region, with no index."""
    covering = [(r.polygon.area, i, r.name) for i, r in enumerate(plan.regions) if r.polygon.covers(Point(x, y))]
    return min(covering)[2] if covering else None


def seconds(fn, repeat: int = 1) -> float:
    start = time.perf_counter()
    for _ in range(repeat):
        fn()
    return (time.perf_counter() - start) / repeat


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("maps", nargs="*", default=sorted(str(p) for p in (REPO / "maps").glob("*.yaml")))
    parser.add_argument("--points", type=int, default=20000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--grid", default="100,400,1000", help="room counts of generated grid maps (empty: none)")
    args = parser.parse_args()
    folder = tempfile.TemporaryDirectory(prefix="semplan-bench-")
    for rooms in (int(n) for n in args.grid.split(",") if n):
        path = Path(folder.name) / f"grid{rooms}.yaml"
        path.write_text(grid_map(rooms), encoding="utf-8")
        args.maps.append(str(path))

    table = Table(title=f"world layer, {args.points} seeded points per map (seed {args.seed})")
    for column in ("map", "regions", "load ms", "A(x,y) µs indexed", "A(x,y) µs scan", "agree", "free points ms"):
        table.add_column(column, justify="right")
    for path in args.maps:
        plan = load_floorplan(path)
        load = seconds(lambda: load_floorplan(path), repeat=5 if len(plan.regions) < 100 else 1)
        xmin, ymin, xmax, ymax = np.array([r.polygon.bounds for r in plan.regions]).T
        rng = np.random.default_rng(args.seed)
        xs = rng.uniform(xmin.min() - 0.5, xmax.max() + 0.5, args.points)
        ys = rng.uniform(ymin.min() - 0.5, ymax.max() + 0.5, args.points)
        indexed: list[str | None] = []
        scanned: list[str | None] = []
        t_index = seconds(lambda: indexed.extend(plan.abstraction(x, y) for x, y in zip(xs, ys)))
        t_scan = seconds(lambda: scanned.extend(by_scan(plan, x, y) for x, y in zip(xs, ys)))
        fresh = load_floorplan(path)
        t_free = seconds(lambda: [fresh.free_point_in_region(n) for n in fresh.region_names])
        table.add_row(
            Path(path).name, str(len(plan.regions)), f"{load * 1e3:.1f}",
            f"{t_index / args.points * 1e6:.1f}", f"{t_scan / args.points * 1e6:.1f}",
            "yes" if indexed == scanned else "NO", f"{t_free * 1e3:.1f}",
        )
    Console().print(table)


if __name__ == "__main__":
    main()
