"""MCAP recordings of simulate: the mcap reader finds the steps of --json; replay shows them; bad files are clear errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main

ROOT = Path(__file__).resolve().parents[1]
BEER = str(ROOT / "specs" / "beer.spec")
GRAB_FAILS = str(ROOT / "scenarios" / "beer-grab-fails.yaml")


def simulate(*args: str):
    return CliRunner().invoke(main, ["simulate", BEER, "--scenario", GRAB_FAILS, "--samples", "600", *args])


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    record = tmp_path_factory.mktemp("record") / "beer.mcap"
    result = simulate("--json", "--record", str(record))
    assert result.exit_code == 0, result.output
    return record, json.loads(result.output)["trace"]


def messages(record: Path, topic: str) -> list[tuple[int, dict]]:
    from mcap.reader import make_reader

    with open(record, "rb") as stream:
        return [(m.log_time, json.loads(m.data)) for _, _, m in make_reader(stream).iter_messages(topics=[topic])]


def test_the_recording_holds_the_steps_of_json_on_the_virtual_clock(recorded):
    from mcap.reader import make_reader

    record, trace = recorded
    assert [data for _, data in messages(record, "/semplan/steps")] == trace["steps"]
    controller = messages(record, "/semplan/controller")
    assert [(d["step"], d["state"]) for _, d in controller] == [(s["step"], s["controller_state"]) for s in trace["steps"]]
    starts = [s["time"][0] for s in trace["steps"]]
    with open(record, "rb") as stream:
        epoch = int(next(m for m in make_reader(stream).iter_metadata() if m.name == "semplan").metadata["epoch_ns"])
    assert all(abs((t - epoch) / 1e9 - start) < 1e-3 for (t, _), start in zip(controller, starts))  # the trace rounds to ms
    poses = messages(record, "/semplan/pose")
    assert len(poses) == sum(len(s["path"]) for s in trace["steps"])
    assert [d["values"] for _, d in messages(record, "/semplan/sensors")] == [s["sensors"] for s in trace["steps"]]
    grabs = [d for _, d in messages(record, "/semplan/actions") if d["verb"] == "grab"]
    assert grabs[0]["success"] is False and grabs[-1]["success"] is True
    (_, floorplan), = messages(record, "/semplan/floorplan")
    assert floorplan["yaml"] == (ROOT / "maps" / "house.yaml").read_text()


def test_replay_prints_the_trace_and_draws_it(recorded, tmp_path):
    record, trace = recorded
    result = CliRunner().invoke(main, ["replay", str(record), "--json"])
    assert result.exit_code == 0 and json.loads(result.output)["trace"] == trace
    html = tmp_path / "replay.html"
    table = CliRunner().invoke(main, ["replay", str(record), "--animate", str(html)])
    assert "grasp slipped" in table.output and "task done" in table.output
    assert 'id="scrubber"' in html.read_text()  # the animation page, with its timeline


def test_a_recording_never_replaces_an_input(tmp_path):
    spec = tmp_path / "beer.spec"
    spec.write_text(Path(BEER).read_text().replace('"../maps/house.yaml"', f'"{ROOT / "maps" / "house.yaml"}"')
                    .replace('"house-rules.spec"', f'"{ROOT / "specs" / "house-rules.spec"}"'))
    before = spec.read_text()
    result = CliRunner().invoke(main, ["simulate", str(spec), "--samples", "600", "--steps", "2", "--record", str(spec)])
    assert result.exit_code == 2 and "one of the input files" in result.output
    assert spec.read_text() == before and not list(tmp_path.glob(".*.tmp"))


@pytest.mark.parametrize("content", [b"", b"not an mcap file at all", None])
def test_replay_of_a_file_that_is_no_recording_is_a_clear_error(recorded, tmp_path, content):
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(recorded[0].read_bytes()[:200] if content is None else content)
    result = CliRunner().invoke(main, ["replay", str(bad)])
    assert result.exit_code == 2, result.output
    assert str(bad) in result.output and "Traceback" not in result.output
