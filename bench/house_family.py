"""A family of buildings for scale benchmarks: R x C grids of 4 m rooms, and an office floor.

Grid: a door in every interior wall of a row and down the first column (so
every room is reachable and there are R*C - 1 doors). Office floor: a corridor
of open segments with an office above and below each, each office behind a
door. Both have a cabinet with a parcel in the far room; the task is "bring
the parcel to the first room, patrol the four corners". The spec writes the
two house rules of every door out by hand (what item 4 of issue 10 replaces
with quantified rules), so the same generator measures specs of today's
language.

    python bench/house_family.py 3 4 out/        # writes out/house_3x4.yaml and .spec
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

ROOM = 4.0
DOOR = 1.0


@dataclass(frozen=True)
class Building:
    name: str
    rows: int
    cols: int
    #: (room, room) pairs joined by a door, and pairs joined by an open passage
    doors: tuple[tuple[int, int], ...]
    passages: tuple[tuple[int, int], ...] = ()

    @property
    def rooms(self) -> int:
        return self.rows * self.cols

    def room(self, index: int) -> str:
        return f"r{index + 1}"

    def cell(self, index: int) -> tuple[int, int]:
        return divmod(index, self.cols)

    def corners(self) -> list[int]:
        last_row = (self.rows - 1) * self.cols
        return list(dict.fromkeys([0, self.cols - 1, last_row, last_row + self.cols - 1]))


def grid(rows: int, cols: int) -> Building:
    """Doors along every row and down the first column."""
    at = lambda r, c: r * cols + c  # noqa: E731
    doors = [(at(r, c), at(r, c + 1)) for r in range(rows) for c in range(cols - 1)]
    doors += [(at(r, 0), at(r + 1, 0)) for r in range(rows - 1)]
    return Building(f"house_{rows}x{cols}", rows, cols, tuple(doors))


def office(segments: int) -> Building:
    """Three rows: offices, corridor, offices; 2 * segments doors, open corridor."""
    at = lambda r, c: r * segments + c  # noqa: E731
    doors = [(at(0, c), at(1, c)) for c in range(segments)] + [(at(2, c), at(1, c)) for c in range(segments)]
    passages = [(at(1, c), at(1, c + 1)) for c in range(segments - 1)]
    return Building(f"office_{2 * segments}", 3, segments, tuple(doors), tuple(passages))


def _shared_wall(b: Building, a: int, c: int) -> tuple[tuple[float, float], tuple[float, float]]:
    (ra, ca), (rc, cc) = b.cell(a), b.cell(c)
    if ra == rc:  # side by side: a vertical wall at x = max col
        x = max(ca, cc) * ROOM
        return (x, ra * ROOM), (x, (ra + 1) * ROOM)
    y = max(ra, rc) * ROOM
    return (ca * ROOM, y), ((ca + 1) * ROOM, y)


def floorplan_yaml(b: Building) -> str:
    width, height = b.cols * ROOM, b.rows * ROOM
    lines = [f"name: {b.name}", "units: m", "robot:", "  radius: 0.2", "  speed: 0.5",
             f"  start: [{ROOM / 2}, {ROOM / 2}]", "regions:"]
    for i in range(b.rooms):
        r, c = b.cell(i)
        lines.append(f"  {b.room(i)}: {{box: [{c * ROOM}, {r * ROOM}, {(c + 1) * ROOM}, {(r + 1) * ROOM}]}}")
    lines += ["walls:", f"  - {{name: outer, points: [[0, 0], [{width}, 0], [{width}, {height}], [0, {height}]], "
              "thickness: 0.1, closed: true}"]
    door_pairs = {tuple(sorted(p)) for p in b.doors}
    open_pairs = {tuple(sorted(p)) for p in b.passages}
    door_lines = []
    for i in range(b.rooms):
        r, c = b.cell(i)
        for j in ([i + 1] if c + 1 < b.cols else []) + ([i + b.cols] if r + 1 < b.rows else []):
            if (i, j) in open_pairs:
                continue
            (x0, y0), (x1, y1) = _shared_wall(b, i, j)
            if (i, j) not in door_pairs:
                lines.append(f"  - {{points: [[{x0}, {y0}], [{x1}, {y1}]], thickness: 0.1}}")
                continue
            mx, my = (x0 + x1) / 2, (y0 + y1) / 2
            dx, dy = (x1 - x0) / ROOM * DOOR / 2, (y1 - y0) / ROOM * DOOR / 2
            lines.append(f"  - {{points: [[{x0}, {y0}], [{mx - dx}, {my - dy}]], thickness: 0.1}}")
            lines.append(f"  - {{points: [[{mx + dx}, {my + dy}], [{x1}, {y1}]], thickness: 0.1}}")
            door_lines.append((i, j, (mx - dx, my - dy), (mx + dx, my + dy)))
    lines.append("doors:")
    for k, (i, j, p, q) in enumerate(door_lines):
        lines.append(f"  d{k + 1}: {{joins: [{b.room(i)}, {b.room(j)}], opening: [[{p[0]}, {p[1]}], [{q[0]}, {q[1]}]], "
                     "initially: open}")
    far = b.room(b.rooms - 1)
    lines += ["containers:", f"  cabinet: {{region: {far}, initially: closed, holds: [parcel]}}",
              "objects:", "  parcel: {in: cabinet}"]
    return "\n".join(lines) + "\n"


def door_names(b: Building) -> list[tuple[str, str, str]]:
    """(door, room, room) in the order floorplan_yaml names them."""
    pairs = sorted(tuple(sorted(p)) for p in b.doors)
    return [(f"d{k + 1}", b.room(i), b.room(j)) for k, (i, j) in enumerate(pairs)]


def spec_text(b: Building, map_name: str) -> str:
    doors = door_names(b)
    far = b.room(b.rooms - 1)
    lines = [f"# {b.name}: bring the parcel to the first room, patrol the four corners (generated)",
             f'map "{map_name}"', "",
             "action " + ", ".join([f"open {d}" for d, _, _ in doors] + ["open cabinet", "grab parcel"]),
             "sensor has_parcel", ""]
    for d, a, c in doors:
        lines.append(f"after the robot opens {d}, {d} is open")
        lines.append(f"never open {d} unless in any of ({a}, {c})")
    lines += ["after the robot opens cabinet, cabinet is open",
              f"never open cabinet unless in {far}", "",
              "initially not has_parcel",
              "assume if has_parcel then next has_parcel",
              "infinitely often, if the robot grabs parcel while cabinet is open, has_parcel",
              f"never grab parcel unless in {far} and cabinet is open",
              "if has_parcel then never grab parcel",
              f"when in {far} and cabinet is open and not has_parcel, grab parcel",
              f"infinitely often (has_parcel and in {b.room(0)})",
              "patrol " + ", ".join(b.room(i) for i in b.corners())]
    return "\n".join(lines) + "\n"


def write_building(b: Building, folder: Path) -> Path:
    """Write ``<name>.yaml`` and ``<name>.spec`` into ``folder``; returns the spec's path."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{b.name}.yaml").write_text(floorplan_yaml(b), encoding="utf-8")
    spec = folder / f"{b.name}.spec"
    spec.write_text(spec_text(b, f"{b.name}.yaml"), encoding="utf-8")
    return spec


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit("usage: house_family.py ROWS COLS FOLDER")
    print(write_building(grid(int(sys.argv[1]), int(sys.argv[2])), Path(sys.argv[3])))
