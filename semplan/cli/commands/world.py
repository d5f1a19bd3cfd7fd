"""Floorplan commands: ``check map`` validates a map and shows what the loader derived;
``map locate`` answers the abstraction function for one point."""

from __future__ import annotations

import sys

import click
from rich.table import Table

from semplan.cli.common import EXIT_NEGATIVE, FiniteFloat, console, emit_json, err_console, json_option, user_errors
from semplan.world import Floorplan, load_floorplan

floorplan_argument = click.argument("floorplan", type=click.Path(dir_okay=False))


def floorplan_json(plan: Floorplan) -> dict:
    """What the loader derived, in plain JSON types (geometry as coordinate lists)."""
    return {
        "path": plan.path,
        "robot": {"radius": plan.robot.radius, "speed": plan.robot.speed, "start": list(plan.robot.start)},
        "regions": [
            {
                "name": r.name, "kind": r.kind, "parent": r.parent, "area": round(r.polygon.area, 6),
                "polygon": [list(p) for p in r.polygon.exterior.coords[:-1]],
                "free_point": list(plan.free_point_in_region(r.name)),
            }
            for r in plan.regions
        ],
        "doors": [
            {"name": d.name, "joins": list(d.joins), "initially_open": d.initially_open,
             "opening": [list(p) for p in d.opening.coords]}
            for d in plan.doors
        ],
        "containers": [
            {"name": c.name, "region": c.region, "initially_open": c.initially_open, "holds": list(c.holds)}
            for c in plan.containers
        ],
        "objects": [
            {"name": o.name, "location": o.location, "position": list(o.position) if o.position else None}
            for o in plan.objects
        ],
        "obstacles": [{"name": o.name, "kind": o.kind} for o in plan.obstacles],
        "adjacency": [{"a": e.a, "b": e.b, "door": e.door} for e in plan.adjacency],
    }


def _print_summary(plan: Floorplan) -> None:
    regions = Table(title="regions")
    for column in ("name", "kind", "inside", "area m²", "free point"):
        regions.add_column(column)
    for r in plan.regions:
        x, y = plan.free_point_in_region(r.name)
        regions.add_row(r.name, r.kind, r.parent or "", f"{r.polygon.area:.2f}", f"({x:.2f}, {y:.2f})")
    console.print(regions)

    links = Table(title="adjacency")
    for column in ("region", "region", "through"):
        links.add_column(column)
    doors = {d.name: d for d in plan.doors}
    for e in plan.adjacency:
        through = "nesting" if plan.region(e.b).parent == e.a or plan.region(e.a).parent == e.b else "open passage"
        if e.door:
            through = f"door {e.door} ({'open' if doors[e.door].initially_open else 'closed'} at start)"
        links.add_row(e.a, e.b, through)
    console.print(links)

    things = Table(title="containers and objects")
    for column in ("name", "what", "where", "holds"):
        things.add_column(column)
    for c in plan.containers:
        state = "open" if c.initially_open else "closed"
        things.add_row(c.name, f"container ({state})", c.region, ", ".join(c.holds))
    for o in plan.objects:
        where = o.location + (f" at ({o.position[0]:g}, {o.position[1]:g})" if o.position else "")
        things.add_row(o.name, "object", where, "")
    console.print(things)
    x, y = plan.robot.start
    console.print(
        f"robot: radius {plan.robot.radius:g} m, speed {plan.robot.speed:g} m/s, "
        f"starts at ({x:g}, {y:g}) in {plan.abstraction(x, y)}"
    )


def register(main: click.Group, check: click.Group) -> None:
    @check.command("map")
    @floorplan_argument
    @json_option
    @user_errors
    def check_map(floorplan: str, as_json: bool) -> None:
        """Validate a floorplan YAML file and show its regions, adjacency and contents.

        Exit 0 when the map is valid, 2 with a positioned error otherwise.
        """
        from semplan.world.adjacency import adjacent_only_through

        plan = load_floorplan(floorplan)
        warnings = [
            f"{a} and {b} are adjacent only through {' or '.join(thirds) or 'no way a robot fits'}:"
            " a move the controller chooses between them fails, as it may not enter a third region"
            for a, b, thirds in adjacent_only_through(plan)
        ]
        if as_json:
            emit_json({"ok": True, "warnings": warnings, "floorplan": floorplan_json(plan)})
            return
        _print_summary(plan)
        for warning in warnings:
            err_console.print(f"{floorplan}: warning: {warning}", markup=False, highlight=False, soft_wrap=True)
        console.print(f"{floorplan}: ok")

    @main.group("map")
    def map_group() -> None:
        """Ask questions of a floorplan."""

    @map_group.command("locate", context_settings={"ignore_unknown_options": True})
    @floorplan_argument
    @click.argument("x", type=FiniteFloat())
    @click.argument("y", type=FiniteFloat())
    @json_option
    @user_errors
    def locate(floorplan: str, x: float, y: float, as_json: bool) -> None:
        """Print the region the point (X, Y) is in: the smallest region containing it.

        Exit 1 when the point is outside every region. Negative coordinates
        may be written as they are: `map locate house.yaml -1 3`.
        """
        region = load_floorplan(floorplan).abstraction(x, y)
        if as_json:
            emit_json({"ok": True, "point": [x, y], "region": region})
        else:
            console.print(region if region is not None else f"({x:.12g}, {y:.12g}) is outside every region")
        if region is None:
            sys.exit(EXIT_NEGATIVE)
