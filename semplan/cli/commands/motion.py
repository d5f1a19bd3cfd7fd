"""``semplan path``: ask the roadmap for one collision-free path, as the simulator would."""

from __future__ import annotations

import math
import sys

import click
from rich.table import Table

from semplan.cli.common import EXIT_NEGATIVE, console, emit_json, json_option, user_errors
from semplan.errors import Diagnostic, SemplanError


def _place(floorplan, text: str, option: str) -> tuple[tuple[float, float] | None, str | None]:
    """``X,Y`` as a point, otherwise the name of a region of ``floorplan``.

    These come from the command line, not a file, so the errors carry no span.
    """
    if "," in text:
        try:
            x, y = (float(part) for part in text.split(","))
        except ValueError:
            raise SemplanError(f"{option} {text}: neither X,Y nor a region name") from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise SemplanError(f"{option} {text}: the coordinates must be finite numbers")
        return (x, y), None
    if text not in floorplan.region_names:
        raise SemplanError(Diagnostic(
            f"{option} {text}: {floorplan.path} has no such region", hint=f"regions: {', '.join(floorplan.region_names)}"
        ))
    return None, text


def register(main: click.Group, check: click.Group) -> None:
    @main.command("path")
    @click.argument("floorplan", type=click.Path(dir_okay=False))
    @click.option("--from", "origin", required=True, metavar="X,Y|REGION", help="Start point, or a region (its free point).")
    @click.option("--to", "target", required=True, metavar="X,Y|REGION", help="Goal point, or a region to drive into.")
    @click.option("--closed", multiple=True, metavar="DOOR", help="A closed door (repeat for several); closed containers do not block.")
    @click.option("--samples", type=click.IntRange(0, None), default=2000, show_default=True, help="Halton samples in the roadmap.")
    @click.option("--seed", type=int, default=0, show_default=True, help="Scrambling seed of the Halton samples.")
    @click.option("-k", "neighbours", type=click.IntRange(1, None), default=12, show_default=True, help="Nearest neighbours per node.")
    @json_option
    @user_errors
    def path_command(floorplan, origin, target, closed, samples, seed, neighbours, as_json):
        """Plan a collision-free path on FLOORPLAN with the PRM the simulator uses.

        Points are `X,Y` in map units; a region name stands for the free point
        the simulator drives to. Every door is open unless named by --closed,
        whatever the map's initial state. Exit 0 with the waypoints, 1 when no path
        exists (a closed door, a sealed room, a point in an obstacle), 2 on
        bad input.
        """
        from semplan.motion import ProblemDefinition, Roadmap
        from semplan.world.loader import load_floorplan

        plan = load_floorplan(floorplan)
        start_point, start_region = _place(plan, origin, "--from")
        goal_point, goal_region = _place(plan, target, "--to")
        unknown = sorted(set(closed) - set(plan.openables))
        if unknown:
            raise SemplanError(Diagnostic(
                f"--closed {', '.join(unknown)}: {plan.path} has no such door or container",
                hint=f"doors and containers: {', '.join(plan.openables) or 'none'}",
            ))
        roadmap = Roadmap.build(plan, samples=samples, k=neighbours, seed=seed)
        start = start_point or roadmap.region_goal(start_region)
        closed_doors = frozenset(closed)
        problem = ProblemDefinition(tuple(start), goal=goal_point, goal_region=goal_region, closed_doors=closed_doors)
        found = roadmap.solve(problem)
        why = roadmap.why_no_path(problem) if found is None else None
        reason = why.message if why else None
        if as_json:
            emit_json({
                "ok": True,
                "found": found is not None,
                "reason": reason,
                "why": why.to_json() if why else None,
                "start": list(start),
                "goal": list(goal_point or roadmap.region_goal(goal_region)),
                "goal_region": goal_region,
                "closed": sorted(closed_doors),
                "roadmap": {"samples": samples, "seed": seed, "k": neighbours, "nodes": len(roadmap.nodes), "edges": len(roadmap.edges)},
                "path": found.to_json() if found else None,
            })
        elif found is None:
            closed_text = f" with {', '.join(sorted(closed_doors))} closed" if closed_doors else ""
            console.print(f"no path from {origin} to {target}{closed_text}" + (f": {reason}" if reason else ""),
                          markup=False)
        else:
            table = Table(title=f"path from {origin} to {target}: {found.length:.3f} m")
            for column in ("#", "x", "y", "region", "along"):
                table.add_column(column, justify="right")
            for i, ((x, y), along) in enumerate(zip(found.points, found.cumulative)):
                table.add_row(str(i), f"{x:.3f}", f"{y:.3f}", plan.abstraction(x, y) or "-", f"{along:.3f}")
            console.print(table)
        if found is None:
            sys.exit(EXIT_NEGATIVE)
