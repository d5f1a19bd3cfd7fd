"""A floorplan from a Nav2 occupancy map (map_server's YAML and PGM image) and a file of named regions.

The regions file is floorplan YAML without walls (``robot``, ``regions`` in the
map frame, and if wanted ``doors``, ``containers``, ``objects``,
``furniture``); the walls come from the map: every cell that is occupied, or
unknown, is an obstacle, and the cells are merged into as few boxes as rows
and columns allow (runs of a row, stacked over the rows where they repeat).
The floorplan is the regions file's text with a ``walls:`` list added at its
end, so a mistake in the regions is reported at its own line.

Occupancy follows map_server: a pixel's darkness ``(maxval - value) / maxval``
(its lightness with ``negate: 1``) above ``occupied_thresh`` is occupied,
below ``free_thresh`` free, unknown in between.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from semplan.errors import SemplanError, read_user_bytes, read_user_file
from semplan.world.yamlnodes import YamlSource

MAP_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode")
#: the most cells of a map read (4000 x 4000 at 5 cm is 200 m square)
MAX_CELLS = 16_000_000
#: the most wall boxes a map may make; a noisy map makes many, and every one costs the planner
MAX_WALL_BOXES = 20_000


@dataclass(frozen=True)
class OccupancyMap:
    path: str
    resolution: float
    #: the map frame's coordinates of the lower-left corner of the lower-left cell
    origin: tuple[float, float]
    #: obstacle cells (occupied or unknown), row 0 at the top of the image as map_server reads it
    blocked: np.ndarray

    def wall_boxes(self) -> list[tuple[float, float, float, float]]:
        """The obstacle cells as boxes [x0, y0, x1, y1] in the map frame, merged along rows and then down columns."""
        height = self.blocked.shape[0]
        boxes: list[tuple[int, int, int, int]] = []  # column from, column to, first row, last row + 1
        open_runs: dict[tuple[int, int], int] = {}
        for row in range(height + 1):
            runs = set(_runs(self.blocked[row])) if row < height else set()
            for run in [r for r in open_runs if r not in runs]:
                boxes.append((*run, open_runs.pop(run), row))
                if len(boxes) > MAX_WALL_BOXES:
                    raise SemplanError(f"{self.path}: the map's obstacles make more than {MAX_WALL_BOXES:,} wall boxes; "
                                       f"clean the map of speckles, or save it at a coarser resolution")
            for run in runs:
                open_runs.setdefault(run, row)
        ox, oy, res = self.origin[0], self.origin[1], self.resolution
        return [(ox + c0 * res, oy + (height - r1) * res, ox + c1 * res, oy + (height - r0) * res)
                for c0, c1, r0, r1 in sorted(boxes, key=lambda b: (b[2], b[0]))]


def _runs(row: np.ndarray) -> list[tuple[int, int]]:
    """[start, end) of each run of True in ``row``."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], row.astype(np.int8), [0]))))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist()))


def load_occupancy_map(path: str) -> OccupancyMap:
    """A map_server YAML and its PGM image, each mistake at its line (or, in the image, its byte)."""
    src = YamlSource(path, read_user_file(path, kind="occupancy map"))
    root = src.compose()
    if root is None:
        raise src.error(None, "the occupancy map is empty", hint="map_server's YAML: image, resolution, origin, ...")
    entries = src.mapping(root, "the occupancy map", MAP_KEYS, required=("image", "resolution", "origin"))
    image = src.string(entries["image"], "image")
    if not image.lower().endswith(".pgm"):
        raise src.error(entries["image"], f"'{image}' is not a PGM image; semplan reads the PGM that map_saver writes",
                        hint="convert it, e.g. with Pillow: Image.open(png).convert('L').save(pgm)")
    resolution = src.number(entries["resolution"], "resolution")
    if resolution <= 0:
        raise src.error(entries["resolution"], "the resolution is metres per cell, more than 0")
    origin = [src.number(item, "the origin") for item in src.sequence(entries["origin"], "the origin")]
    if len(origin) != 3:
        raise src.error(entries["origin"], "the origin is [x, y, yaw]")
    if origin[2] != 0:
        raise src.error(entries["origin"], "a rotated map (a yaw other than 0 in the origin) is not read",
                        hint="save the map with yaw 0, or rotate its image")
    if "mode" in entries and src.string(entries["mode"], "mode") not in ("trinary", "scale"):
        raise src.error(entries["mode"], "a map in raw mode holds costs, not occupancy; semplan reads trinary and scale maps")
    negate = src.number(entries["negate"], "negate") if "negate" in entries else 0
    if negate not in (0, 1):
        raise src.error(entries["negate"], "negate is 0 or 1")
    thresholds = {}
    for key, default in (("occupied_thresh", 0.65), ("free_thresh", 0.25)):
        thresholds[key] = src.number(entries[key], key) if key in entries else default
        if not 0 <= thresholds[key] <= 1:
            raise src.error(entries[key], f"{key} is a probability from 0 to 1")
    if thresholds["free_thresh"] > thresholds["occupied_thresh"]:
        raise src.error(entries.get("free_thresh", root), "free_thresh is above occupied_thresh")
    image_path = Path(path).parent / image
    values, maxval = read_pgm(read_user_bytes(image_path, src.span(entries["image"]), kind="map image"), str(image_path))
    darkness = values / maxval if negate else (maxval - values) / maxval
    return OccupancyMap(path, float(resolution), (float(origin[0]), float(origin[1])),
                        darkness >= thresholds["free_thresh"])


def read_pgm(data: bytes, path: str) -> tuple[np.ndarray, int]:
    """The samples of a binary (P5) or plain (P2) PGM image, and its maxval; at most MAX_CELLS of them."""
    fields: list[bytes] = []
    at = 2
    if data[:2] not in (b"P5", b"P2"):
        raise SemplanError(f"{path}: not a PGM image (it begins {data[:2]!r}, a PGM with P5 or P2)")
    while len(fields) < 3:
        while at < len(data) and (data[at] in b" \t\r\n" or data[at] == ord("#")):
            if data[at] == ord("#"):  # a comment runs to the end of its line
                newline = data.find(b"\n", at)
                at = len(data) if newline < 0 else newline
            at += 1
        start = at
        while at < len(data) and data[at:at + 1].isdigit():
            at += 1
        if start == at:
            raise SemplanError(f"{path}: the PGM header ends at byte {at} before its width, height and maxval")
        fields.append(data[start:at])
    width, height, maxval = (int(f) for f in fields)
    if not 0 < maxval < 65536 or width < 1 or height < 1:
        raise SemplanError(f"{path}: a PGM of {width} x {height} with maxval {maxval} is not an image")
    if width * height > MAX_CELLS:
        raise SemplanError(f"{path}: {width} x {height} cells is more than the {MAX_CELLS:,} read; crop the map, "
                           f"or save it at a coarser resolution")
    if data[:2] == b"P2":
        numbers = data[at:].split()
        if len(numbers) < width * height or not all(n.isdigit() for n in numbers[:width * height]):
            raise SemplanError(f"{path}: the plain PGM holds fewer than its {width * height} samples")
        values = np.array([int(n) for n in numbers[:width * height]], dtype=np.float64)
    else:
        at += 1  # the one whitespace byte after maxval
        size = 2 if maxval > 255 else 1
        if len(data) - at < width * height * size:
            raise SemplanError(f"{path}: the PGM is cut off: {len(data) - at} bytes of samples of {width * height * size}")
        values = np.frombuffer(data, dtype=">u2" if size == 2 else np.uint8, count=width * height, offset=at).astype(np.float64)
    if values.max() > maxval:
        raise SemplanError(f"{path}: a sample above the image's maxval {maxval}")
    return values.reshape(height, width), maxval


def floorplan_text(occupancy: OccupancyMap, regions_text: str, regions_path: str) -> str:
    """The regions file's text with the map's walls added; refused (at its line) when it has walls of its own."""
    src = YamlSource(regions_path, regions_text)
    root = src.compose()
    if root is None:
        raise src.error(None, "the regions file is empty", hint="robot: and regions: of a floorplan, in the map frame")
    for key, key_node, _ in src.entries(root, "the regions file"):
        if key == "walls":
            raise src.error(key_node, "walls come from the occupancy map", hint="put other obstacles under furniture:")
    lines = [f"  - {{name: map_{n}, box: [{', '.join(str(round(v, 6)) for v in box)}]}}"
             for n, box in enumerate(occupancy.wall_boxes(), 1)]
    return regions_text.rstrip("\n") + "\n\nwalls:" + ("\n" + "\n".join(lines) if lines else " []") + "\n"
