"""`semplan import nav2-map`: a floorplan from a map_server occupancy map (YAML and PGM) and named regions."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from semplan.cli import main
from semplan.world import occupancy

RESOLUTION = 0.1
ORIGIN = (-1.0, -2.0)
#: two rooms of 4 m x 3 m side by side, inside a wall 0.2 m thick, with a 1 m gap in the wall between them
REGIONS = """\
robot: {radius: 0.2, start: [1.0, -0.5]}
regions:
  west: {polygon: [[-0.8, -1.8], [3.0, -1.8], [3.0, 0.8], [-0.8, 0.8]]}
  east: {polygon: [[3.0, -1.8], [6.8, -1.8], [6.8, 0.8], [3.0, 0.8]]}
"""


def write_map(folder: Path, *, plain: bool = False, extra: str = "", image: str = "house.pgm") -> Path:
    """An 8 m x 3 m map at 0.1 m: free inside, walls around, the middle wall open from y=-1.5 to y=-0.5, a patch unknown."""
    width, height = 80, 30
    pixels = np.full((height, width), 254, dtype=np.uint8)  # free
    for rows, cols in ((slice(0, 2), slice(0, width)), (slice(-2, None), slice(0, width)),
                       (slice(0, height), slice(0, 2)), (slice(0, height), slice(-2, None)),
                       (slice(0, height), slice(39, 41))):
        pixels[rows, cols] = 0
    pixels[height - 15:height - 5, 39:41] = 254  # the gap: rows counted from the top, y from the bottom
    pixels[3:6, 70:75] = 128  # a patch of unknown (darkness 0.5): x 6.0 to 6.5, y 0.4 to 0.7
    header = f"P{2 if plain else 5}\n# made by the test\n{width} {height}\n255\n".encode()
    body = " ".join(map(str, pixels.ravel())).encode() if plain else pixels.tobytes()
    (folder / image).write_bytes(header + body)
    path = folder / "house.yaml"
    path.write_text(f"image: {image}\nresolution: {RESOLUTION}\norigin: [{ORIGIN[0]}, {ORIGIN[1]}, 0.0]\n"
                    f"negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n{extra}")
    return path


def import_map(tmp_path: Path, map_path: Path, regions: str = REGIONS, *extra: str):
    regions_path = tmp_path / "regions.yaml"
    regions_path.write_text(regions)
    out = tmp_path / "floorplan.yaml"
    result = CliRunner().invoke(main, ["import", "nav2-map", str(map_path), "--regions", str(regions_path), "-o", str(out),
                                       *extra])
    return result, out


@pytest.mark.parametrize("plain", [False, True])
def test_the_walls_come_from_the_occupied_cells_and_the_robot_plans_through_the_gap(tmp_path, plain):
    from semplan.motion.roadmap import Roadmap
    from semplan.world.loader import load_floorplan

    result, out = import_map(tmp_path, write_map(tmp_path, plain=plain), REGIONS, "--json")
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert report["ok"] is True and report["regions"] == ["west", "east"] and report["cells"] == [80, 30] and report["walls"] > 0
    plan = load_floorplan(str(out))
    assert plan.abstraction(1.0, -0.5) == "west" and plan.abstraction(5.0, -0.5) == "east"
    roadmap = Roadmap.build(plan, samples=400, k=10, seed=0)
    path = roadmap.plan((1.0, 0.3), (5.0, 0.3))
    assert path is not None
    # the middle wall stands at x 2.9 to 3.1; the gap is y -1.5 to -0.5 (cells 5 to 15 from the bottom)
    crossing = [p for p in path.points if 2.8 < p[0] < 3.2]
    assert crossing and all(-1.5 < y < -0.5 for _, y in crossing)
    for x, y in ((3.0, 0.3), (-0.95, 0.0), (0.0, 0.95), (6.25, 0.55)):  # the middle wall, the outer walls, the unknown
        assert not roadmap.checker.points_valid(np.array([[x, y]]))[0]
    assert out.read_text().startswith("# Walls from the occupancy map") and "robot: {radius: 0.2" in out.read_text()


def test_wall_boxes_cover_exactly_the_blocked_cells():
    rng = np.random.default_rng(7)
    blocked = rng.random((23, 31)) < 0.3
    grid = occupancy.OccupancyMap("m.yaml", 0.5, (10.0, 20.0), blocked)
    painted = np.zeros_like(blocked)
    for x0, y0, x1, y1 in grid.wall_boxes():
        c0, c1 = round((x0 - 10) / 0.5), round((x1 - 10) / 0.5)
        r0, r1 = 23 - round((y1 - 20) / 0.5), 23 - round((y0 - 20) / 0.5)
        assert not painted[r0:r1, c0:c1].any()  # no two boxes overlap
        painted[r0:r1, c0:c1] = True
    assert (painted == blocked).all()


@pytest.mark.parametrize("extra_map, regions, message", [
    ("", REGIONS + "walls: []\n", "walls come from the occupancy map"),
    ("mode: raw\n", REGIONS, "raw mode"),
    ("", REGIONS.replace("start: [1.0, -0.5]", "start: [1.0, -0.5, 3]"), "regions.yaml:1:"),
])
def test_a_mistake_is_an_input_error_at_its_line(tmp_path, extra_map, regions, message):
    result, out = import_map(tmp_path, write_map(tmp_path, extra=extra_map), regions)
    assert result.exit_code == 2 and message in result.output, result.output
    assert not out.exists()


def test_a_rotated_origin_and_a_png_are_refused_at_their_line(tmp_path):
    map_path = write_map(tmp_path)
    map_path.write_text(map_path.read_text().replace("origin: [-1.0, -2.0, 0.0]", "origin: [-1.0, -2.0, 0.5]"))
    result, _ = import_map(tmp_path, map_path)
    assert result.exit_code == 2 and "house.yaml:3:" in result.output and "rotated" in result.output
    map_path.write_text(map_path.read_text().replace("house.pgm", "house.png"))
    result, _ = import_map(tmp_path, map_path)
    assert result.exit_code == 2 and "house.yaml:1:" in result.output and "not a PGM image" in result.output


def test_a_cut_off_or_oversized_image_is_refused_before_it_is_read(tmp_path, monkeypatch):
    map_path = write_map(tmp_path)
    image = tmp_path / "house.pgm"
    image.write_bytes(image.read_bytes()[:-10])
    result, _ = import_map(tmp_path, map_path)
    assert result.exit_code == 2 and "the PGM is cut off" in result.output
    write_map(tmp_path)
    monkeypatch.setattr(occupancy, "MAX_CELLS", 1000)
    result, _ = import_map(tmp_path, map_path)
    assert result.exit_code == 2 and "80 x 30 cells is more than the 1,000 read" in result.output
    image.write_bytes(b"GIF89a")
    result, _ = import_map(tmp_path, map_path)
    assert result.exit_code == 2 and "not a PGM image" in result.output


def test_a_map_image_that_is_not_a_regular_file_is_refused(tmp_path):
    map_path = write_map(tmp_path, image="fifo.pgm")
    (tmp_path / "fifo.pgm").unlink()
    import os

    os.mkfifo(tmp_path / "fifo.pgm")
    result, _ = import_map(tmp_path, map_path)
    assert result.exit_code == 2 and "fifo.pgm" in result.output


def test_a_speckled_map_past_the_box_cap_is_refused_saying_what_to_do(monkeypatch):
    from semplan.errors import SemplanError

    speckled = np.random.default_rng(3).random((40, 40)) < 0.5
    monkeypatch.setattr(occupancy, "MAX_WALL_BOXES", 50)
    with pytest.raises(SemplanError, match="more than 50 wall boxes; clean the map of speckles"):
        occupancy.OccupancyMap("m.yaml", 0.05, (0.0, 0.0), speckled).wall_boxes()


def drop_sections(text: str, keys: tuple[str, ...]) -> str:
    """A floorplan's text without the top-level sections ``keys`` (each runs to the next top-level key)."""
    kept, dropping = [], False
    for line in text.splitlines(keepends=True):
        if line[:1].isalpha():
            dropping = line.split(":")[0] in keys
        if not dropping:
            kept.append(line)
    return "".join(kept)


def test_the_house_saved_as_an_occupancy_map_runs_the_beer_task_as_the_drawn_house_does(tmp_path):
    """maps/house.yaml's walls and furniture, rasterized as map_saver would save them (5 cm cells), and its regions,
    doors and objects as the regions file: the imported floorplan synthesizes and simulates the beer task."""
    import shapely
    from shapely.ops import unary_union

    from semplan.world.loader import load_floorplan

    house_path = Path(__file__).resolve().parents[1] / "maps" / "house.yaml"
    house = load_floorplan(str(house_path))
    obstacles = unary_union([o.polygon for o in house.obstacles])
    resolution, (ox, oy), (width, height) = 0.05, (-0.25, -0.25), (250, 170)
    xs, ys = np.meshgrid(ox + (np.arange(width) + 0.5) * resolution, oy + (height - np.arange(height) - 0.5) * resolution)
    pixels = np.where(shapely.contains_xy(obstacles, xs, ys), 0, 254).astype(np.uint8)
    (tmp_path / "house.pgm").write_bytes(f"P5\n{width} {height}\n255\n".encode() + pixels.tobytes())
    map_path = tmp_path / "house-map.yaml"
    map_path.write_text(f"image: house.pgm\nresolution: {resolution}\norigin: [{ox}, {oy}, 0.0]\nnegate: 0\n"
                        "occupied_thresh: 0.65\nfree_thresh: 0.25\n")
    regions = drop_sections(house_path.read_text(), ("walls", "furniture"))
    result, out = import_map(tmp_path, map_path, regions)
    assert result.exit_code == 0, result.output
    imported = load_floorplan(str(out))
    assert [r.name for r in imported.regions] == [r.name for r in house.regions]
    assert {(a.a, a.b, a.door) for a in imported.adjacency} == {(a.a, a.b, a.door) for a in house.adjacency}
    beer = str(Path(__file__).resolve().parents[1] / "specs" / "beer.spec")
    simulated = CliRunner().invoke(main, ["simulate", beer, "--map", str(out), "--samples", "800", "--json"])
    assert simulated.exit_code == 0, simulated.output
    trace = json.loads(simulated.output)["trace"]
    assert trace["steps"][-1]["actual_region"] == "bedroom" and trace["steps"][-1]["sensors"]["has_beer"] is True
