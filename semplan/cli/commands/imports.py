"""``semplan import nav2-map``: a floorplan from a Nav2 occupancy map and named regions (docs/robots.md, ROS 2)."""

from __future__ import annotations

import click

from semplan.cli.common import console, emit_json, json_option, user_errors


def register(main: click.Group, check: click.Group) -> None:
    @main.group("import")
    def import_group() -> None:
        """Make semplan's files from other tools' files."""

    @import_group.command("nav2-map")
    @click.argument("map_path", metavar="MAP.yaml", type=click.Path(dir_okay=False))
    @click.option("--regions", "regions_path", required=True, type=click.Path(dir_okay=False),
                  help="Floorplan YAML without walls: robot, regions (polygons in the map frame), doors, ...")
    @click.option("-o", "--output", "output_path", required=True, type=click.Path(dir_okay=False),
                  help="The floorplan to write (YAML).")
    @json_option
    @user_errors
    def nav2_map(map_path, regions_path, output_path, as_json):
        """Write a floorplan whose walls are MAP.yaml's occupied and unknown cells (map_server's YAML and PGM),
        with the regions, robot, doors and objects of --regions.

        The floorplan is checked as `check map` checks one before it is written.
        """
        from semplan.cli.outputs import write_output
        from semplan.errors import read_user_file
        from semplan.world.loader import parse_floorplan
        from semplan.world.occupancy import floorplan_text, load_occupancy_map

        occupancy = load_occupancy_map(map_path)
        text = floorplan_text(occupancy, read_user_file(regions_path, kind="regions file"), regions_path)
        plan = parse_floorplan(text, regions_path)
        walls = text.count("{name: map_")
        header = (f"# Walls from the occupancy map {map_path} ({occupancy.blocked.shape[1]} x {occupancy.blocked.shape[0]} "
                  f"cells of {occupancy.resolution:g} m); the rest from {regions_path}.\n"
                  f"# Made by: semplan import nav2-map\n")
        write_output(output_path, header + text, (map_path, regions_path))
        if as_json:
            emit_json({"ok": True, "output": output_path, "walls": walls, "regions": [r.name for r in plan.regions],
                       "cells": list(occupancy.blocked.shape[::-1]), "resolution": occupancy.resolution})
        else:
            console.print(f"wrote {output_path}: {walls} wall boxes from {map_path}, regions {', '.join(r.name for r in plan.regions)}")
