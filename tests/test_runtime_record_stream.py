"""``run --record`` streams the recording (issue 21, item 7): SIGTERM ends a run as Ctrl-C does, and a run killed
outright leaves the steps it had finished, which ``replay`` shows as a recording cut off (exit 2)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main

ROOT = Path(__file__).resolve().parents[1]
BEER = str(ROOT / "specs" / "beer.spec")

#: the toy robot of tests/toyrobot.py, opening doors at once and never finishing a move: the steps up to the bedroom
#: door's opening are recorded whole, then the run waits in its first move until it is stopped
ROBOT = ((ROOT / "tests" / "toyrobot.yaml").read_text().replace("MAP", str(ROOT / "maps" / "house.yaml"))
         .replace("move: toyrobot:open_door", "move: toyrobot:slow").replace("open: toyrobot:slow", "open: toyrobot:open_door"))


@pytest.fixture
def stalled_run(tmp_path):
    """A ``semplan run --record`` stuck in its second step; yields (process, recording, mark); killed at the end."""
    robot = tmp_path / "toy.yaml"
    robot.write_text(ROBOT)
    record, mark = tmp_path / "run.mcap", tmp_path / "moving"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "tests"), os.environ.get("PYTHONPATH", "")]),
           "TOYROBOT_MARK": str(mark)}
    proc = subprocess.Popen([sys.executable, "-m", "semplan", "run", BEER, "--robot", str(robot), "--record", str(record),
                             "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT, env=env)
    try:
        for _ in range(1200):
            if mark.exists() or proc.poll() is not None:
                break
            threading.Event().wait(0.05)
        assert mark.exists(), proc.communicate()[1] if proc.poll() is not None else "the run never started to move"
        yield proc, record, mark
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.communicate(timeout=20)


def replay(record: Path, *args: str):
    return CliRunner().invoke(main, ["replay", str(record), *args])


def test_sigterm_stops_the_run_as_ctrl_c_does_and_completes_the_recording(stalled_run):
    proc, record, mark = stalled_run
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 143, out + err
    assert "Traceback" not in err
    trace = json.loads(out)["trace"]
    assert trace["stop"] == "interrupted" and "SIGTERM" in trace["stop_message"]
    assert "the running action was cancelled" in trace["stop_message"]
    assert Path(str(mark) + ".stopped").exists(), "the robot was not stopped"
    replayed = replay(record, "--json")
    data = json.loads(replayed.output)
    assert "cut_off" not in data and data["trace"]["stop"] == "interrupted"
    assert data["trace"]["steps"] == trace["steps"]


def test_a_run_killed_outright_leaves_the_steps_it_finished(stalled_run):
    proc, record, _ = stalled_run
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=30)
    replayed = replay(record, "--json")
    assert replayed.exit_code == 2, replayed.output
    data = json.loads(replayed.output)
    assert data["ok"] is False and "cut off" in data["cut_off"]
    steps = data["trace"]["steps"]
    assert [s["step"] for s in steps] == list(range(len(steps)))  # every step before the stalled move, none torn
    assert ["open bedroom_door"] in [s["actions"] for s in steps]
    table = replay(record)
    assert table.exit_code == 2 and "Traceback" not in table.output
    assert "open" in table.output and "cut off" in table.output
    pictures = replay(record, "--render", str(record.with_suffix(".svg")))
    assert pictures.exit_code == 2 and "no picture" in pictures.output


def test_a_recording_that_fills_the_disk_keeps_its_steps_and_says_so(tmp_path):
    """RLIMIT_FSIZE fails a write past 16000 bytes (schemas, attachments and two steps) as a full disk does: the run ends, the recording keeps what fit."""
    import resource

    def small_disk():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (16000, 16000))

    record = tmp_path / "run.mcap"
    result = subprocess.run([sys.executable, "-m", "semplan", "simulate", BEER, "--samples", "600", "--record", str(record)],
                            capture_output=True, text=True, preexec_fn=small_disk, timeout=300)
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
    assert f"cannot write {record}: File too large; it holds the first" in result.stderr
    kept = int(result.stderr.split("it holds the first ")[1].split()[0])
    replayed = replay(record, "--json")
    assert replayed.exit_code == 2 and len(json.loads(replayed.output)["trace"]["steps"]) == kept > 0
