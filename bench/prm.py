"""Benchmark of the PRM roadmap: build time, query time and path quality.

For each sample count and seed the roadmap is built on a map (maps/house.yaml
by default) and asked a fixed set of queries: every pair of region centres
and a few other points, under every combination of closed doors.  Each
smoothed path is compared with the exact shortest path from the visibility
graph among the planner's grown obstacles ("length ratio"), and with a lower
bound of the true disc robot's optimum ("vs disc"): the shortest path among
obstacles grown by 64-segment polygons inscribed in the exact disc sum, so
that ratio is never below the true one.  Times are the CPU time of this process (everything here runs on
one thread), so other work on the machine does not inflate them.

    python bench/prm.py [--map maps/house.yaml] [--seeds 5] [--samples 500 2000 6312]
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import time
from pathlib import Path as FsPath

from rich.console import Console
from rich.table import Table

from semplan.motion import Roadmap
from semplan.motion.visibility import VisibilityGraph
from semplan.world.loader import load_floorplan

REPO = FsPath(__file__).resolve().parent.parent
#: points of maps/house.yaml that are not region centres; others maps use only their centres
HOUSE_EXTRA_POINTS = [(1.0, 4.6), (11.0, 7.5), (5.0, 1.0), (6.4, 6.8), (10.6, 4.0), (3.6, 0.4), (8.0, 2.0)]
TARGETS = "targets at 2000 samples: build < 100 ms, query with smoothing < 10 ms, mean length ratio <= 1.001"
#: the same targets, checked on the means of every row
LIMITS = {"build": 100.0, "query": 10.0, "ratio": 1.001}


def query_set(floorplan, extra_points):
    """``(start, goal, closed doors)`` for every pair of points under every set of closed doors."""
    points = [floorplan.free_point_in_region(name) for name in floorplan.region_names] + list(extra_points)
    doors = [d.name for d in floorplan.doors]
    door_sets = [frozenset(c) for r in range(len(doors) + 1) for c in itertools.combinations(doors, r)]
    return [(a, b, closed) for closed in door_sets for a, b in itertools.combinations(points, 2)]


def run(map_path: str, sample_counts: list[int], seeds: int, k: int) -> Table:
    floorplan = load_floorplan(map_path)
    extra = HOUSE_EXTRA_POINTS if FsPath(map_path).resolve() == (REPO / "maps" / "house.yaml").resolve() else []
    queries = query_set(floorplan, extra)
    reference = VisibilityGraph(floorplan)
    optimum = [reference.shortest_path(a, b, closed) for a, b, closed in queries]
    disc = VisibilityGraph(floorplan, exact_disc_bound=True)
    disc_optimum = [disc.shortest_path(a, b, closed) for a, b, closed in queries]
    Roadmap.build(floorplan, samples=100, k=k, seed=0)  # warm the imports and caches out of the timings

    table = Table(title=f"PRM on {map_path}: {len(queries)} queries x {seeds} seeds, k = {k} (CPU time)")
    for column in ("samples", "nodes", "edges", "build ms\nmean", "build ms\nworst", "query ms\nmean",
                   "query ms\nworst", "length ratio\nmean", "length ratio\nworst", "vs disc\nmean", "vs disc\nworst",
                   "reach\nmismatch", "targets"):
        table.add_column(column, justify="right")
    for samples in sample_counts:
        builds, times, ratios, disc_ratios, nodes, edges, missed = [], [], [], [], [], [], 0
        for seed in range(seeds):
            started = time.process_time()
            roadmap = Roadmap.build(floorplan, samples=samples, k=k, seed=seed)
            builds.append(1000 * (time.process_time() - started))
            nodes.append(len(roadmap.nodes))
            edges.append(len(roadmap.edges))
            for (a, b, closed), best, bound in zip(queries, optimum, disc_optimum):
                started = time.process_time()
                path = roadmap.plan(a, b, closed)
                times.append(1000 * (time.process_time() - started))
                if (path is None) != (best is None):
                    missed += 1
                elif path is not None and best.length > 0:
                    ratios.append(path.length / best.length)
                    if bound is not None and bound.length > 0:
                        disc_ratios.append(path.length / bound.length)
        mean_ratio = statistics.fmean(ratios) if ratios else float("nan")
        means = {"build": statistics.fmean(builds), "query": statistics.fmean(times), "ratio": mean_ratio}
        over = [name for name, limit in LIMITS.items() if not means[name] <= limit]
        table.add_row(
            str(samples), f"{statistics.fmean(nodes):.0f}", f"{statistics.fmean(edges):.0f}",
            f"{statistics.fmean(builds):.1f}", f"{max(builds):.1f}",
            f"{statistics.fmean(times):.2f}", f"{max(times):.2f}",
            f"{mean_ratio:.6f}", f"{max(ratios, default=float('nan')):.6f}",
            f"{statistics.fmean(disc_ratios) if disc_ratios else float('nan'):.6f}",
            f"{max(disc_ratios, default=float('nan')):.6f}", str(missed),
            "met" if not over and not missed else "missed: " + ", ".join(over + (["reach"] if missed else [])),
        )
    return table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--map", default=str(REPO / "maps" / "house.yaml"))
    parser.add_argument("--samples", type=int, nargs="+", default=[500, 2000, 6312])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("-k", type=int, default=12)
    args = parser.parse_args()
    console = Console(width=max(Console().width, 160))
    console.print(run(args.map, args.samples, args.seeds, args.k))
    console.print(TARGETS)


if __name__ == "__main__":
    main()
