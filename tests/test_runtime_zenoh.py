"""`semplan run` against a robot in another process over Zenoh on loopback, MCAP recordings and replay.

Every process here has a timeout and is killed when its test ends, so no test can hang.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main

ROOT = Path(__file__).resolve().parents[1]
BEER = str(ROOT / "specs" / "beer.spec")
HOUSE = str(ROOT / "maps" / "house.yaml")
DOOR_CLOSED = str(ROOT / "scenarios" / "beer-door-closed.yaml")
#: the children's environment: no session configuration of the developer's shell (ZENOH_SESSION_CONFIG_URI) leaks in
ENV = {**{k: v for k, v in os.environ.items() if k != "ZENOH_SESSION_CONFIG_URI"},
       "PYTHONPATH": os.pathsep.join([str(ROOT / "tests"), os.environ.get("PYTHONPATH", "")])}
#: what a run and a simulation must agree on, step by step (times differ: wall clock against virtual clock)
SAME = ("step", "controller_state", "goal", "location", "actual_region", "actions", "sensors", "words", "outcomes",
        "regions_crossed", "events")


def free_endpoint() -> str:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{probe.getsockname()[1]}"


class Process:
    """A child process whose first line of output says it is ready; killed when the test ends."""

    def __init__(self, args: list[str], ready_within: float = 30.0, env: dict | None = None):
        self.proc = subprocess.Popen(args, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     env=env or ENV, cwd=ROOT, text=True)
        line: list[str] = []
        reader = threading.Thread(target=lambda: line.append(self.proc.stdout.readline()), daemon=True)
        reader.start()
        reader.join(ready_within)
        if not line or not line[0]:
            self.kill()
            pytest.fail(f"{args} did not start: {self.proc.stderr.read() if self.proc.poll() is not None else 'no output'}")

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait(10)


@pytest.fixture
def processes():
    started: list[Process] = []
    yield started
    for process in started:
        process.kill()


def serve(processes, endpoint: str, *extra: str) -> Process:
    args = [sys.executable, "-m", "semplan", "robot", "serve", HOUSE, "--endpoint", endpoint, "--samples", "800", *extra]
    processes.append(Process(args))
    return processes[-1]


def robot_file(tmp_path: Path, endpoint: str, timeouts: str = "call: 3", map_path: str = HOUSE) -> str:
    text = (ROOT / "robots" / "house-zenoh.yaml").read_text()
    text = text.replace("tcp/127.0.0.1:7448", endpoint).replace("../maps/house.yaml", map_path)
    text = text.replace("  call: 5\n  action: 120\n", "".join(f"  {line.strip()}\n" for line in timeouts.split(";")))
    path = tmp_path / "robot.yaml"
    path.write_text(text)
    return str(path)


def run(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "semplan", "run", BEER, *args], capture_output=True, text=True,
                          env=ENV, cwd=ROOT, timeout=timeout)


def test_beer_over_zenoh_takes_the_steps_of_simulate_and_records_them(processes, tmp_path):
    endpoint = free_endpoint()
    serve(processes, endpoint, "--scenario", DOOR_CLOSED)
    map_copy = tmp_path / "house.yaml"
    shutil.copy(HOUSE, map_copy)
    record = tmp_path / "run.mcap"
    result = run("--robot", robot_file(tmp_path, endpoint, map_path=str(map_copy)), "--json", "--record", str(record))
    assert result.returncode == 0, result.stdout + result.stderr
    ran = json.loads(result.stdout)["trace"]

    simulated = CliRunner().invoke(main, ["simulate", BEER, "--scenario", DOOR_CLOSED, "--samples", "800", "--json"])
    expected = json.loads(simulated.output)["trace"]
    assert ran["stop"] == expected["stop"] == "settled"
    assert [{k: s[k] for k in SAME} for s in ran["steps"]] == [{k: s[k] for k in SAME} for s in expected["steps"]]
    assert ran["final_world"] == expected["final_world"] and ran["openings"] == expected["openings"]

    from mcap.reader import make_reader

    with open(record, "rb") as stream:
        reader = make_reader(stream)
        schemas = {channel.topic: schema.encoding for schema, channel, _ in reader.iter_messages()}
        stream.seek(0)
        steps = [json.loads(m.data) for _, channel, m in make_reader(stream).iter_messages(topics=["/semplan/steps"])]
        stream.seek(0)
        actions = [json.loads(m.data) for _, _, m in make_reader(stream).iter_messages(topics=["/semplan/actions"])]
    assert set(schemas) >= {"/semplan/controller", "/semplan/actions", "/semplan/sensors", "/semplan/pose", "/semplan/floorplan"}
    assert {schemas[t] for t in schemas if t.startswith("/semplan/")} == {"jsonschema"}  # Foxglove's channels are protobuf
    assert steps == ran["steps"]
    assert [a["words"] for a in actions] == [o["words"] for s in ran["steps"] for o in s["outcomes"]]

    map_copy.unlink()  # the replay reads the recording alone
    svg = tmp_path / "replay.svg"
    replayed = CliRunner().invoke(main, ["replay", str(record), "--json", "--render", str(svg)])
    assert replayed.exit_code == 0, replayed.output
    assert json.loads(replayed.output)["trace"] == ran
    assert svg.read_text().startswith("<svg")
    table = CliRunner().invoke(main, ["replay", str(record)])
    assert "settled" in table.output and "grab beer" in table.output


@pytest.fixture(scope="module")
def beer():
    from semplan.spec import compile_file
    from semplan.synthesis.solver import synthesize

    return synthesize(compile_file(BEER), counterstrategy=False).strategy


def run_here(strategy, robot_path: str, **options):
    """The runtime in this process (a second process costs seconds of start-up), the robot in the other one."""
    from semplan.runtime.config import load_robot
    from semplan.runtime.handlers import HandlerRobot
    from semplan.runtime.loop import Runtime
    from semplan.world.loader import load_floorplan

    config = load_robot(robot_path)
    robot = HandlerRobot(config, load_floorplan(HOUSE))
    try:
        timeouts = {k: v for k, v in config.timeouts.items() if k != "call"}
        return Runtime(strategy, robot, timeouts=timeouts, **options).run()
    finally:
        robot.close()


def test_a_robot_process_that_dies_mid_run_is_reported_and_the_run_stops(processes, tmp_path, beer):
    endpoint = free_endpoint()
    processes.append(Process([sys.executable, str(ROOT / "tests" / "fragile_house.py"), endpoint, "4"]))
    trace = run_here(beer, robot_file(tmp_path, endpoint, "call: 1"))
    assert trace.stop == "robot-fault"
    assert "is the robot process running?" in trace.stop_message
    assert len(trace.steps) == 3


def test_a_robot_that_answers_late_has_its_action_timed_out_and_cancelled(processes, tmp_path, beer):
    endpoint = free_endpoint()
    serve(processes, endpoint, "--speedup", "0.01")  # every action takes 100 times longer than it should
    trace = run_here(beer, robot_file(tmp_path, endpoint, "call: 3; action: 0.3"), max_steps=2)
    first = trace.steps[0].outcomes[0]
    assert not first.success and first.note == "timed out after 0.3 s and was cancelled", first


def test_ctrl_c_cancels_the_action_stops_the_robot_and_completes_the_recording(tmp_path):
    mark = tmp_path / "started"
    text = (ROOT / "tests" / "toyrobot.yaml").read_text().replace("MAP", HOUSE)
    robot = tmp_path / "toy.yaml"
    robot.write_text(text)
    record = tmp_path / "run.mcap"
    proc = subprocess.Popen([sys.executable, "-m", "semplan", "run", BEER, "--robot", str(robot), "--record", str(record),
                             "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
                            env={**ENV, "TOYROBOT_MARK": str(mark)})
    try:
        for _ in range(600):
            if mark.exists() or proc.poll() is not None:
                break
            threading.Event().wait(0.05)
        assert mark.exists(), proc.stderr.read() if proc.poll() is not None else "the run never started its action"
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)
    assert proc.returncode == 130, out + err
    trace = json.loads(out)["trace"]
    assert trace["stop"] == "interrupted" and "the running action was cancelled" in trace["stop_message"]
    assert Path(str(mark) + ".stopped").exists(), "the robot was not stopped"
    replayed = CliRunner().invoke(main, ["replay", str(record), "--json"])
    assert json.loads(replayed.output)["trace"]["stop"] == "interrupted"
