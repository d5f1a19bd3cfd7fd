"""Zenoh sessions as a ROS 2 network has them: through a router, with rmw_zenoh's settings or as clients, from the
robot file's `zenoh:`, a configuration file or ZENOH_SESSION_CONFIG_URI, in that order. Loopback only; every process
has a timeout and is killed when its test ends.
"""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import threading
from pathlib import Path

import pytest
from click.testing import CliRunner
from test_runtime_zenoh import BEER, DOOR_CLOSED, ENV, HOUSE, ROOT, SAME, Process, free_endpoint, processes  # noqa: F401

from semplan.cli import main
from semplan.errors import SemplanError
from semplan.runtime.config import load_robot
from semplan.runtime.robot import RobotFault
from semplan.runtime.zenoh_link import (
    CONFIG_ENV,
    DEFAULT_ENDPOINT,
    ZenohSettings,
    connected_to,
    exposure,
    listened_on,
    open_session,
    session_config,
)

#: rmw_zenoh's session settings (DEFAULT_RMW_ZENOH_SESSION_CONFIG.json5): a peer that connects to the router,
#: listens on a port the system picks, scouts by gossip and not by multicast (the router here is on a free port)
RMW_SESSION = """{{
  mode: "peer",
  connect: {{ endpoints: ["{router}"] }},
  listen: {{ endpoints: ["tcp/127.0.0.1:0"] }},
  scouting: {{ multicast: {{ enabled: false }}, gossip: {{ enabled: true }} }},
}}
"""
#: the robot file's session lines, which these tests leave to a configuration file
SESSION_LINES = ("  mode: peer\n", "  connect: [tcp/127.0.0.1:7448]", "  scouting: {multicast: false, gossip: true}")


@pytest.fixture(autouse=True)
def no_session_file_of_the_shell(monkeypatch):
    monkeypatch.delenv(CONFIG_ENV, raising=False)


def router(processes) -> str:  # noqa: F811 (a fixture)
    """A Zenoh router process on a free loopback port, as rmw_zenohd is one; its endpoint."""
    endpoint = free_endpoint()
    processes.append(Process([sys.executable, str(ROOT / "tests" / "zenoh_router.py"), endpoint]))
    return endpoint


def robot_file(tmp_path: Path, zenoh_lines: str = "") -> str:
    """robots/house-zenoh.yaml with its session lines replaced by ``zenoh_lines`` (none: the configuration file says)."""
    lines = [line for line in (ROOT / "robots" / "house-zenoh.yaml").read_text().splitlines(keepends=True)
             if not line.startswith(tuple(key.rstrip("\n") for key in SESSION_LINES))]
    text = "".join(lines).replace("../maps/house.yaml", HOUSE).replace("  prefix: semplan/robot\n",
                                                                        "  prefix: semplan/robot\n" + zenoh_lines)
    path = tmp_path / "robot.yaml"
    path.write_text(text)
    return str(path)


def simulated_steps() -> list[dict]:
    result = CliRunner().invoke(main, ["simulate", BEER, "--scenario", DOOR_CLOSED, "--samples", "800", "--json"])
    return [{k: s[k] for k in SAME} for s in json.loads(result.output)["trace"]["steps"]]


def run_process(robot: str, env: dict) -> dict:
    result = subprocess.run([sys.executable, "-m", "semplan", "run", BEER, "--robot", robot, "--json"], capture_output=True,
                            text=True, env=env, cwd=ROOT, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    return json.loads(result.stdout)["trace"]


# -- through a router ----------------------------------------------------------------------


def test_a_run_and_a_served_house_meet_through_a_router_with_rmw_zenohs_settings(processes, tmp_path):  # noqa: F811
    """Both processes read ZENOH_SESSION_CONFIG_URI, as every ROS 2 node of an rmw_zenoh network does."""
    session_file = tmp_path / "session.json5"
    session_file.write_text(RMW_SESSION.format(router=router(processes)))
    env = {**ENV, CONFIG_ENV: str(session_file)}
    serve = [sys.executable, "-m", "semplan", "robot", "serve", HOUSE, "--samples", "800", "--scenario", DOOR_CLOSED, "--json"]
    processes.append(Process(serve, env=env))
    trace = run_process(robot_file(tmp_path), env)
    assert trace["stop"] == "settled"
    assert [{k: s[k] for k in SAME} for s in trace["steps"]] == simulated_steps()


def test_a_run_in_client_mode_reaches_a_house_served_to_the_router(processes, tmp_path):  # noqa: F811
    endpoint = router(processes)
    serve = [sys.executable, "-m", "semplan", "robot", "serve", HOUSE, "--samples", "800", "--scenario", DOOR_CLOSED,
             "--connect", endpoint, "--endpoint", free_endpoint()]
    processes.append(Process(serve))
    trace = run_process(robot_file(tmp_path, f"  mode: client\n  connect: [{endpoint}]\n"), ENV)
    assert trace["stop"] == "settled"
    assert [{k: s[k] for k in SAME} for s in trace["steps"]] == simulated_steps()


@pytest.mark.parametrize("how", ["rmw_zenoh's peers", "clients", "a run and a served robot on semplan's defaults"])
def test_ten_messages_and_ten_query_replies_of_ten_pass_through_a_router(processes, how):  # noqa: F811
    endpoint = router(processes)
    rmw = ZenohSettings(mode="peer", connect=(endpoint,), listen=("tcp/127.0.0.1:0",), multicast=False, gossip=True)
    client = ZenohSettings(mode="client", connect=(endpoint,))
    run, served = ZenohSettings(connect=(endpoint,)), ZenohSettings(connect=(endpoint,), listen=(free_endpoint(),), serves=True)
    talker_settings, listener_settings = {"rmw_zenoh's peers": (rmw, rmw), "clients": (client, client),
                                          "a run and a served robot on semplan's defaults": (run, served)}[how]
    talker, listener = open_session(talker_settings), open_session(listener_settings)
    try:
        heard, every_message = [], threading.Event()

        def hear(sample) -> None:
            heard.append(sample.payload.to_bytes())
            if len(heard) == 10:
                every_message.set()

        listener.declare_subscriber("semplan/test/said", hear)
        listener.declare_queryable("semplan/test/asked", lambda query: query.reply("semplan/test/asked", b"answer"))
        for _ in range(200):  # until the router has told the talker of the listener's queryable
            if any(reply.ok is not None for reply in talker.get("semplan/test/asked", timeout=1.0)):
                break
        else:
            pytest.fail(f"{how}: the queryable never reached the talker through the router")
        replies = sum(reply.ok is not None for _ in range(10) for reply in talker.get("semplan/test/asked", timeout=5.0))
        for n in range(10):
            talker.put("semplan/test/said", str(n))
        every_message.wait(30)
        assert replies == 10 and sorted(heard) == sorted(str(n).encode() for n in range(10)), (how, replies, heard)
    finally:
        talker.close()
        listener.close()


# -- where a setting comes from ------------------------------------------------------------------


def settings_of(config) -> dict:
    return {"mode": json.loads(config.get_json("mode")), "connect": connected_to(config), "listen": listened_on(config),
            "multicast": json.loads(config.get_json("scouting/multicast/enabled")),
            "gossip": json.loads(config.get_json("scouting/gossip/enabled"))}


def test_without_a_word_a_run_connects_to_semplans_own_port_not_the_ros_routers():
    assert DEFAULT_ENDPOINT == "tcp/127.0.0.1:7448"
    assert settings_of(session_config(ZenohSettings())) == {
        "mode": "peer", "connect": [DEFAULT_ENDPOINT], "listen": [], "multicast": False, "gossip": True}
    assert settings_of(session_config(ZenohSettings(serves=True))) == {
        "mode": "peer", "connect": [], "listen": [DEFAULT_ENDPOINT], "multicast": False, "gossip": True}


def test_the_robot_file_overrides_its_configuration_file_which_overrides_the_environments(tmp_path, monkeypatch):
    environments = tmp_path / "environment.json5"
    environments.write_text('{ mode: "client", connect: { endpoints: ["tcp/127.0.0.1:1001"] } }')
    monkeypatch.setenv(CONFIG_ENV, str(environments))
    robot = Path(robot_file(tmp_path))
    assert settings_of(session_config(load_robot(str(robot)).zenoh))["connect"] == ["tcp/127.0.0.1:1001"]

    (tmp_path / "zenoh").mkdir()
    (tmp_path / "zenoh" / "robots.json5").write_text(
        '{ connect: { endpoints: ["tcp/127.0.0.1:1002"] }, scouting: { multicast: { enabled: false }, gossip: { enabled: false } } }')
    robot.write_text(robot.read_text().replace("  prefix: semplan/robot\n", "  prefix: semplan/robot\n  config: zenoh/robots.json5\n"))
    assert settings_of(session_config(load_robot(str(robot)).zenoh)) == {  # the robot file's file, not the environment's
        "mode": "peer", "connect": ["tcp/127.0.0.1:1002"], "listen": [], "multicast": False, "gossip": False}

    robot.write_text(robot.read_text().replace("  config: zenoh/robots.json5\n",
                                               "  config: zenoh/robots.json5\n  mode: client\n  endpoints: [tcp/127.0.0.1:1003]\n"))
    assert settings_of(session_config(load_robot(str(robot)).zenoh)) == {  # the robot file's own keys over its file's
        "mode": "client", "connect": ["tcp/127.0.0.1:1003"], "listen": [], "multicast": False, "gossip": False}

    monkeypatch.setenv(CONFIG_ENV, "")  # set but empty: as unset, as rmw_zenoh reads it
    assert ZenohSettings().file() is None


def test_a_file_that_writes_zenohs_own_default_listen_endpoints_leaves_them_to_semplan(tmp_path):
    zenohs_default = tmp_path / "default.json5"
    zenohs_default.write_text('{ listen: { endpoints: { router: ["tcp/[::]:7447"], peer: ["tcp/[::]:0"] } } }')
    assert listened_on(session_config(ZenohSettings(config_file=str(zenohs_default)))) == []
    assert listened_on(session_config(ZenohSettings(config_file=str(zenohs_default), serves=True))) == [DEFAULT_ENDPOINT]


def test_a_bad_file_named_by_the_environment_says_the_environment_named_it(tmp_path, monkeypatch):
    broken = tmp_path / "session.json5"
    broken.write_text('{\n  mode: "peer",\n  scouting: { gossip: { autoconnect: { peer: "router|peer" } } },\n}\n')
    monkeypatch.setenv(CONFIG_ENV, str(broken))
    result = CliRunner().invoke(main, ["run", BEER, "--robot", robot_file(tmp_path)])
    assert result.exit_code == 2 and f"{broken}: not a Zenoh configuration" in result.output, result.output
    assert f"note: {broken} is the file {CONFIG_ENV} names" in result.output and "Traceback" not in result.output
    monkeypatch.setenv(CONFIG_ENV, str(tmp_path / "missing.json5"))
    result = CliRunner().invoke(main, ["robot", "serve", HOUSE])
    assert result.exit_code == 2 and f"{CONFIG_ENV} names" in result.output, result.output


def test_the_old_scouting_flag_still_switches_both_kinds(tmp_path):
    robot = Path(robot_file(tmp_path, "  endpoints: [tcp/127.0.0.1:7448]\n  scouting: false\n"))
    assert settings_of(session_config(load_robot(str(robot)).zenoh)) == {
        "mode": "peer", "connect": ["tcp/127.0.0.1:7448"], "listen": [], "multicast": False, "gossip": False}


@pytest.mark.parametrize(
    ("lines", "key", "at", "said"),
    [
        ("  mode: router\n", "mode", "router", "'router' is not a Zenoh mode a run's session takes"),
        ("  mode: [peer]\n", "mode", "[peer]", "zenoh mode must be a string"),
        ("  connect: [tcp/127.0.0.1:7448]\n  endpoints: [tcp/127.0.0.1:7448]\n", "endpoints", "[tcp",
         "'endpoints' is the shorthand of 'connect': give one of them"),
        ("  listen: [tcp/127.0.0.1]\n", "listen", "tcp/127.0.0.1]", "'tcp/127.0.0.1' is not a Zenoh endpoint"),
        ("  listen: tcp/127.0.0.1:0\n", "listen", "tcp/127.0.0.1:0", "zenoh endpoints must be a list"),
        ("  scouting: {multicast: false, gosip: true}\n", "scouting", "gosip", "unknown key 'gosip' in zenoh scouting"),
        ("  scouting: {gossip: 1}\n", "scouting", "1}", "gossip scouting must be true or false"),
        ("  scouting: sometimes\n", "scouting", "sometimes", "scouting (true, false, or {multicast: ..., gossip: ...}) must"),
        ("  config: nowhere.json5\n", "config", "nowhere.json5", "the Zenoh configuration file 'nowhere.json5' is not a file"),
    ],
)
def test_a_bad_zenoh_setting_is_an_error_at_its_place_with_a_caret(tmp_path, lines, key, at, said):
    robot = Path(robot_file(tmp_path, lines))
    text = robot.read_text().splitlines()
    line = next(n for n, written in enumerate(text, 1) if written.startswith(f"  {key}:"))
    column = text[line - 1].index(at) + 1
    with pytest.raises(SemplanError) as caught:
        load_robot(str(robot))
    shown = caught.value.render()
    assert f"{robot}:{line}:{column}: error: {said}" in shown, shown
    quoted, caret = shown.splitlines()[1:3]
    assert quoted.endswith(f"{line} | {text[line - 1]}") and caret.index("^") == quoted.index(at, quoted.index("|")), shown


# -- what listens, and a port already taken -----------------------------------------------------------


def test_what_listens_beyond_loopback_is_warned_of_whichever_setting_says_it(tmp_path):
    wide = tmp_path / "wide.json5"
    wide.write_text('{ listen: { endpoints: ["tcp/0.0.0.0:0"] }, scouting: { multicast: { enabled: true } } }')
    for settings in (ZenohSettings(listen=("tcp/[::]:0",)), ZenohSettings(config_file=str(wide))):
        warnings = exposure(settings, session_config(settings))
        assert any("listens beyond loopback" in w for w in warnings), warnings
        assert "restrict it with --zenoh-config" in warnings[0] or f"what {wide} allows" in warnings[0], warnings
    assert any("multicast scouting is on" in w for w in exposure(ZenohSettings(config_file=str(wide)),
                                                                 session_config(ZenohSettings(config_file=str(wide)))))
    assert exposure(ZenohSettings(listen=("tcp/127.0.0.1:0", "tcp/[::1]:0")), session_config(ZenohSettings())) == []

    robot = robot_file(tmp_path, "  listen: [tcp/0.0.0.0:0]\n  connect: [tcp/127.0.0.1:9]\n")
    result = CliRunner().invoke(main, ["run", BEER, "--robot", robot, "--controller", str(tmp_path / "none.json")])
    assert "tcp/0.0.0.0:0 listens beyond loopback" in result.output, result.output


def test_a_port_already_taken_says_so_and_names_the_option_that_moves_it():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        endpoint = f"tcp/127.0.0.1:{taken.getsockname()[1]}"
        with pytest.raises(RobotFault) as fault:
            open_session(ZenohSettings(listen=(endpoint,)))
        assert f"cannot listen on {endpoint}: Address already in use" in str(fault.value)
        assert "--endpoint" in str(fault.value) and "'listen:'" in str(fault.value)
        result = CliRunner().invoke(main, ["robot", "serve", HOUSE, "--samples", "100", "--endpoint", endpoint])
    assert result.exit_code == 2 and "Address already in use" in result.output and "--endpoint" in result.output, result.output
    assert "Traceback" not in result.output


def test_a_client_with_no_router_to_reach_is_an_input_error_saying_where_it_looked(tmp_path):
    nowhere = free_endpoint()
    robot = robot_file(tmp_path, f"  mode: client\n  connect: [{nowhere}]\n")
    result = CliRunner().invoke(main, ["run", BEER, "--robot", robot])
    assert result.exit_code == 2 and f"cannot open a Zenoh session (client, connecting to {nowhere})" in result.output, \
        result.output
    assert "Traceback" not in result.output
