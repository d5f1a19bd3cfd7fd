"""Benchmark of the world layer: loading (with validation), the abstraction function, free points.

For each map the loader runs a few times; then seeded uniform points over the
map's bounds are located by the R-tree index and by a plain scan over every
region (the definition), which must agree. Times are wall-clock.

    python bench/world.py [--points 20000] [--seed 0] [maps/house.yaml ...]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table
from shapely.geometry import Point

from semplan.world.loader import load_floorplan

REPO = Path(__file__).resolve().parent.parent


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
    args = parser.parse_args()

    table = Table(title=f"world layer, {args.points} seeded points per map (seed {args.seed})")
    for column in ("map", "regions", "load ms", "A(x,y) µs indexed", "A(x,y) µs scan", "agree", "free points ms"):
        table.add_column(column, justify="right")
    for path in args.maps:
        plan = load_floorplan(path)
        load = seconds(lambda: load_floorplan(path), repeat=5)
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
