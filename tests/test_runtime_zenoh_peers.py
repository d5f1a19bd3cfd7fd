"""The robot's Zenoh channel against other peers: one run at a time (the lease), a house reset for each run,
who may connect (Zenoh's user-password authentication and access control), and hostile or broken messages
on both sides, each answered or reported without a traceback. Loopback only.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import pytest
import zenoh
from click.testing import CliRunner
from test_runtime_zenoh import BEER, DOOR_CLOSED, HOUSE, ROOT, SAME, Process, free_endpoint, robot_file, run_here
from test_runtime_zenoh import beer  # noqa: F401 (a fixture)

from semplan.cli import main
from semplan.errors import SemplanError
from semplan.execution import load_scenario
from semplan.execution.sim import SimRobot
from semplan.runtime.config import load_robot
from semplan.runtime.robot import RobotBusy, RobotFault, WallClock
from semplan.runtime.schema import MAX_DEPTH, MAX_MESSAGE_BYTES, MAX_PATH_POINTS, check_message, encode
from semplan.runtime.zenoh_link import RobotServer, ZenohLink, ZenohSettings, beyond_loopback, session_config

SECURE = ROOT / "robots" / "secure"
PREFIX = "semplan/robot"
DEEP = b"[" * 100_000 + b"]" * 100_000


@contextmanager
def served(house, roadmap, *, scenario: str | None = None, lease: float = 10.0, config_file: str | None = None,
           tls: bool = False):
    """The simulated house served in this process; yields its endpoint."""
    endpoint = free_endpoint().replace("tcp/", "tls/") if tls else free_endpoint()
    robot = SimRobot(house, roadmap, load_scenario(scenario) if scenario else None)
    server = RobotServer(robot, ZenohSettings(listen=(endpoint,), config_file=config_file), lease=lease)
    try:
        yield endpoint
    finally:
        server.close()


@contextmanager
def peer(endpoint: str, config_file: str | None = None):
    """A bare Zenoh peer connected to ``endpoint``: a hostile or careless client."""
    session = zenoh.open(session_config(ZenohSettings(connect=(endpoint,), config_file=config_file)))
    try:
        for _ in range(300):
            if list(session.info.peers_zid()):
                break
            time.sleep(0.01)
        yield session
    finally:
        session.close()


def ask(session, key: str, payload: bytes | str, timeout: float = 3.0) -> tuple[str, dict] | None:
    """The first reply to one query: ("ok", data) or ("error", data); None when nothing answers."""
    for _ in range(20):  # the robot's queryables may not have reached a fresh peer yet
        for reply in session.get(key, payload=payload, timeout=timeout):
            if reply.ok is not None:
                return "ok", json.loads(reply.ok.payload.to_bytes())
            return "error", json.loads(reply.err.payload.to_bytes())
        time.sleep(0.05)
    return None


def take_lease(session, run: str = "hostile") -> dict:
    answer = ask(session, f"{PREFIX}/lease", encode("lease", op="acquire", run=run))
    assert answer is not None and answer[0] == "ok", answer
    return answer[1]


def link_to(endpoint: str, config_file: str | None = None, call_timeout: float = 3.0) -> ZenohLink:
    return ZenohLink(ZenohSettings(connect=(endpoint,), config_file=config_file), WallClock(), call_timeout)


def request(op: str = "start", run: str = "hostile", **fields) -> str:
    return encode("request", op=op, id=fields.pop("id", "a1"), run=run, **fields)


# -- one run at a time ---------------------------------------------------------------


def test_a_second_run_is_refused_while_the_first_holds_the_lease(house, roadmap):
    with served(house, roadmap) as endpoint:
        first = link_to(endpoint)
        try:
            with pytest.raises(RobotBusy) as refused:
                link_to(endpoint)
            assert "this robot is driven by another run" in str(refused.value)
            with peer(endpoint) as stranger:  # nor may anyone without the lease command it or read its world
                for key, payload in [(f"{PREFIX}/actions/move/kitchen", request()), (f"{PREFIX}/stop", encode("stop", run="x")),
                                     (f"{PREFIX}/world", encode("world_request", run="x"))]:
                    kind, data = ask(stranger, key, payload)
                    assert kind == "error" and data["busy"] and "driven by another run" in data["error"], (key, data)
            assert first.read("has_beer") is False
        finally:
            first.close()
        link_to(endpoint).close()  # a closed run gave the lease back at once


def test_a_run_that_goes_silent_loses_the_lease_after_its_timeout(house, roadmap):
    with served(house, roadmap, lease=3.0) as endpoint:
        with peer(endpoint) as killed:  # takes the lease and never renews it, as a killed run
            take_lease(killed)
            with pytest.raises(RobotBusy):
                link_to(endpoint)
            second = None
            for _ in range(100):
                try:
                    second = link_to(endpoint)
                    break
                except RobotBusy:
                    time.sleep(0.1)
            assert second is not None, "the lease never lapsed"
            try:
                kind, data = ask(killed, f"{PREFIX}/actions/move/kitchen", request())
                assert kind == "error" and "driven by another run" in data["error"]
            finally:
                second.close()


def test_run_refused_by_a_robot_in_use_exits_2_saying_so(house, roadmap, tmp_path):
    with served(house, roadmap) as endpoint, peer(endpoint) as other:
        take_lease(other)
        result = CliRunner().invoke(main, ["run", BEER, "--robot", robot_file(tmp_path, endpoint)])
    assert result.exit_code == 2, result.output
    assert "the robot refuses this run" in result.output and "driven by another run" in result.output
    assert "Traceback" not in result.output


def test_a_second_run_on_a_served_house_finds_it_as_the_first_did(house, roadmap, beer, tmp_path):
    with served(house, roadmap, scenario=DOOR_CLOSED) as endpoint:
        robot = robot_file(tmp_path, endpoint)
        first, second = run_here(beer, robot), run_here(beer, robot)
    assert first.stop == second.stop == "settled", second.stop_message
    steps = [[{k: s[k] for k in SAME} for s in trace.to_json()["steps"]] for trace in (first, second)]
    assert steps[0] == steps[1]


# -- who may connect -------------------------------------------------------------------


def test_the_documented_restricted_channel_refuses_strangers_and_serves_the_operator(house, roadmap, tmp_path):
    with served(house, roadmap, config_file=str(SECURE / "robot.json5")) as endpoint:
        with pytest.raises(RobotFault) as refused:
            link_to(endpoint, call_timeout=1.0)
        assert "does it accept this session" in str(refused.value)
        wrong = tmp_path / "wrong.json5"
        wrong.write_text('{transport: {auth: {usrpwd: {user: "operator", password: "guess"}}}}')
        with pytest.raises(RobotFault) as refused:
            link_to(endpoint, str(wrong), call_timeout=1.0)
        assert "does it accept this session" in str(refused.value)

        watcher = tmp_path / "watcher.json5"
        watcher.write_text('{transport: {auth: {usrpwd: {user: "watcher", password: "example-watcher-password"}}}}')
        with peer(endpoint, str(watcher)) as session:  # access control: the watcher reads the sensors, commands nothing
            seen = []
            session.declare_subscriber(f"{PREFIX}/sensors/*", lambda sample: seen.append(sample))
            assert ask(session, f"{PREFIX}/lease", encode("lease", op="acquire", run="w"), timeout=0.3) is None
            assert seen

        result = CliRunner().invoke(main, ["run", BEER, "--robot", robot_file(tmp_path, endpoint), "--zenoh-config",
                                           str(SECURE / "run.json5"), "--json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["trace"]["stop"] == "settled"


def make_certificates(folder: Path, ca: str = "ca") -> None:
    """A certificate authority and, signed by it, the robot's and the run's certificates for 127.0.0.1 (docs/robots.md)."""
    folder.mkdir(exist_ok=True)
    (folder / "san.cnf").write_text("subjectAltName=IP:127.0.0.1,DNS:localhost\n")

    def openssl(*args: str) -> None:
        subprocess.run(["openssl", *args], cwd=folder, check=True, capture_output=True, timeout=60)

    openssl("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", f"{ca}.key", "-out", f"{ca}.pem", "-days", "2",
            "-subj", "/CN=semplan example CA")
    for name in ("robot", "run"):
        openssl("req", "-newkey", "rsa:2048", "-nodes", "-keyout", f"{name}.key", "-out", f"{name}.csr", "-subj", f"/CN={name}")
        openssl("x509", "-req", "-in", f"{name}.csr", "-CA", f"{ca}.pem", "-CAkey", f"{ca}.key", "-CAcreateserial",
                "-out", f"{name}.pem", "-days", "2", "-extfile", "san.cnf")


@pytest.mark.skipif(shutil.which("openssl") is None, reason="making the example's certificates needs openssl")
def test_the_documented_tls_channel_serves_only_runs_with_a_certificate_of_its_authority(house, roadmap, tmp_path):
    for name in ("tls-robot.json5", "tls-run.json5"):
        shutil.copy(SECURE / name, tmp_path / name)
    make_certificates(tmp_path / "certs")
    stranger = tmp_path / "stranger"  # the same file names, another authority
    stranger.mkdir()
    shutil.copy(SECURE / "tls-run.json5", stranger / "tls-run.json5")
    make_certificates(stranger / "certs")
    no_certificate = tmp_path / "no-certificate.json5"
    no_certificate.write_text('{transport: {link: {tls: {root_ca_certificate: "certs/ca.pem"}}}}')

    with served(house, roadmap, config_file=str(tmp_path / "tls-robot.json5"), tls=True) as endpoint:
        assert endpoint.startswith("tls/127.0.0.1:")
        for refused in (None, no_certificate, stranger / "tls-run.json5"):
            with pytest.raises(RobotFault) as fault:
                link_to(endpoint, refused and str(refused), call_timeout=1.0)
            assert "does it accept this session" in str(fault.value), refused
        result = CliRunner().invoke(main, ["run", BEER, "--robot", robot_file(tmp_path, endpoint), "--zenoh-config",
                                           str(tmp_path / "tls-run.json5"), "--json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["trace"]["stop"] == "settled"


def test_a_zenoh_configuration_that_is_wrong_is_an_input_error_with_its_place(tmp_path):
    broken = tmp_path / "broken.json5"
    broken.write_text('{\n  transport: {auth: {usrpwd: {usr: "a"}}},\n}\n')
    with pytest.raises(SemplanError) as caught:
        session_config(ZenohSettings(config_file=str(broken)))
    assert f"{broken}:2:" in str(caught.value) and "unknown field `usr`" in str(caught.value)

    missing = tmp_path / "missing.json5"
    missing.write_text('{\n  transport: {link: {tls: {\n    root_ca_certificate: "certs/ca.pem"}}},\n}\n')
    with pytest.raises(SemplanError) as caught:
        session_config(ZenohSettings(config_file=str(missing)))
    assert f"{missing}:3:27: error: transport/link/tls/root_ca_certificate names {tmp_path / 'certs/ca.pem'}, which is not" \
        in str(caught.value)

    raises_the_cap = tmp_path / "cap.json5"
    raises_the_cap.write_text('{\n  transport: {link: {rx: {max_message_size: 999999999}}},\n}\n')
    result = CliRunner().invoke(main, ["robot", "serve", HOUSE, "--zenoh-config", str(raises_the_cap)])
    assert result.exit_code == 2 and f"{raises_the_cap}:2:" in result.output, result.output
    assert "sets 'transport/link/rx/max_message_size' to 999999999, above semplan's cap" in result.output
    lowers_it = tmp_path / "lower.json5"
    lowers_it.write_text('{ transport: {link: {rx: {max_message_size: 65536}}} }')
    assert session_config(ZenohSettings(config_file=str(lowers_it))).get_json("transport/link/rx/max_message_size") == "65536"

    a_router = tmp_path / "router.json5"
    a_router.write_text('{\n  // the session\n  mode: "router",\n}\n')
    result = CliRunner().invoke(main, ["robot", "serve", HOUSE, "--zenoh-config", str(a_router)])
    assert result.exit_code == 2 and f"{a_router}:3:3: error: mode 'router' is not one" in result.output, result.output
    assert '3 |   mode: "router",\n         ^' in result.output and "zenohd" in result.output


def test_listening_beyond_loopback_is_warned_of():
    assert not any(map(beyond_loopback, ["tcp/127.0.0.1:7447", "tcp/[::1]:7447", "tcp/localhost:7447", "unixsock-stream//tmp/s"]))
    assert all(map(beyond_loopback, ["tcp/0.0.0.0:7447", "tcp/[::]:7447", "tls/robot.example:7447", "udp/10.0.0.5:7447"]))
    result = CliRunner().invoke(main, ["robot", "serve", "no-such-map.yaml", "--endpoint", "tcp/0.0.0.0:7448"])
    assert "tcp/0.0.0.0:7448 listens beyond loopback" in result.output, result.output
    assert "restrict it with --zenoh-config" in result.output and result.exit_code == 2


def test_an_endpoint_or_prefix_that_is_not_one_is_an_input_error(tmp_path):
    for endpoint in ("garbage", "tcp/", "tcp/127.0.0.1", "tcp/127.0.0.1:99999"):
        result = CliRunner().invoke(main, ["robot", "serve", HOUSE, "--endpoint", endpoint])
        assert result.exit_code == 2 and "is not a Zenoh endpoint" in result.output, (endpoint, result.output)
        assert "Traceback" not in result.output
    for prefix in ("", "a//b", "a$b", "robot/*", "my robot"):
        result = CliRunner().invoke(main, ["robot", "serve", HOUSE, "--prefix", prefix])
        assert result.exit_code == 2 and "is not a key prefix" in result.output, (prefix, result.output)
    robot = Path(robot_file(tmp_path, free_endpoint()))
    robot.write_text(robot.read_text().replace("prefix: semplan/robot", "prefix: semplan//robot"))
    with pytest.raises(SemplanError) as caught:
        load_robot(str(robot))
    assert "'semplan//robot' is not a key prefix" in str(caught.value) and f"{robot}:" in str(caught.value)
    robot = Path(robot_file(tmp_path, "tcp/127.0.0.1"))  # in a robot file, the error points at the endpoint
    line = next(n for n, text in enumerate(robot.read_text().splitlines(), 1) if "tcp/127.0.0.1" in text)
    with pytest.raises(SemplanError) as caught:
        load_robot(str(robot))
    assert f"{robot}:{line}:" in str(caught.value) and "the address needs a host and a port" in str(caught.value)


# -- hostile peers of the served robot ---------------------------------------------------


@pytest.mark.parametrize(
    ("key", "payload", "said"),
    [
        ("actions/move/nowhere", request(), "the simulated house has no region 'nowhere'"),
        ("actions/fly", request(), "the simulated house has no action 'fly'"),
        ("actions/move/kitchen", request(op="status", id="unknown"), "no action unknown"),
        ("actions/move/kitchen", DEEP, f"nests arrays and objects more than {MAX_DEPTH} deep"),
        ("actions/move/kitchen", b"{not json", "the payload is not JSON"),
        ("actions/move/kitchen", b'{"version": 1, "op": "start", "id": "a", "run": "hostile", "step": 1e999}', "not a finite"),
        ("actions/move/kitchen", encode("request", op="start", id="a1"), "lacks 'run'"),
        ("actions/move/kitchen", request(run="someone else"), "driven by another run"),
        ("actions/a/b/c", request(), "not an action key"),
        ("lease", DEEP, "more than"),
        ("world", b"", "the payload is not JSON"),
        ("stop", b"[]", "expected a JSON object"),
    ],
)
def test_every_bad_request_gets_an_error_reply_saying_why(house, roadmap, capfd, key, payload, said):
    with served(house, roadmap) as endpoint, peer(endpoint) as session:
        take_lease(session)
        answer = ask(session, f"{PREFIX}/{key}", payload)
        assert answer is not None and answer[0] == "error", answer
        assert said in answer[1]["error"], answer
        assert ask(session, f"{PREFIX}/actions/move/kitchen", request(id="after"))[0] == "ok"  # and it still serves
    assert "Traceback" not in capfd.readouterr().err


def test_a_served_house_starts_the_timed_actions_its_map_declares_and_no_other_verb(house, roadmap):
    """A served house sees no spec, so the verbs it may start are its primitives and its map's ``actions:``."""
    robot = SimRobot(dataclasses.replace(house, action_seconds={"whistle": 2.0}), roadmap)
    robot.check_action("whistle", None)
    robot.check_action("grab", "beer")
    with pytest.raises(RobotFault, match="the simulated house has no action 'fly'"):
        robot.check_action("fly", None)


def test_a_served_house_flooded_with_requests_stops_on_sigterm_without_tracebacks():
    endpoint = free_endpoint()
    server = Process([sys.executable, "-m", "semplan", "robot", "serve", HOUSE, "--endpoint", endpoint, "--samples", "300"])
    try:
        with peer(endpoint) as session:
            take_lease(session)
            pending = [session.get(f"{PREFIX}/actions/move/kitchen", payload=request(id=f"a{n}"), timeout=5)
                       for n in range(300)]
            pending += [session.get(f"{PREFIX}/actions/move/nowhere", payload=DEEP, timeout=5) for _ in range(20)]
            server.proc.send_signal(signal.SIGTERM)
            _, err = server.proc.communicate(timeout=30)
    finally:
        server.kill()
    assert server.proc.returncode == 0, err
    assert "Traceback" not in err and "Error" not in err, err[-3000:]


# -- hostile robots, seen from the run ---------------------------------------------------------


@contextmanager
def fake_robot(endpoint: str, status: dict | None = None, lease_status: dict | None = None):
    """A robot that grants the lease (``lease_status`` overrides its fields) and answers every action with ``status``;
    yields its session to publish with."""
    session = zenoh.open(session_config(ZenohSettings(listen=(endpoint,))))

    def lease(query):
        granted = {"run": json.loads(query.payload.to_bytes())["run"], "expires_in": 10.0, **(lease_status or {})}
        query.reply(str(query.key_expr), encode("lease_status", **granted))

    def action(query):
        sent = json.loads(query.payload.to_bytes())
        query.reply(str(query.key_expr), json.dumps({"version": 1, "id": sent["id"], "state": "succeeded", **(status or {})}))

    queryables = [session.declare_queryable(f"{PREFIX}/lease", lease), session.declare_queryable(f"{PREFIX}/actions/**", action)]
    try:
        yield session
    finally:
        for queryable in queryables:
            queryable.undeclare()
        session.close()


def test_deep_sensor_messages_are_a_fault_of_the_robot_not_tracebacks(capfd):
    endpoint = free_endpoint()
    with fake_robot(endpoint) as robot:
        link = link_to(endpoint)
        try:
            for _ in range(50):
                robot.put(f"{PREFIX}/sensors/has_beer", DEEP)
            with pytest.raises(RobotFault) as fault:
                link.read("has_beer")
            assert f"nests arrays and objects more than {MAX_DEPTH} deep" in str(fault.value)
        finally:
            link.close()
    assert "Traceback" not in capfd.readouterr().err


@pytest.mark.parametrize(
    ("status", "said"),
    [
        ({"path": [[0.0, 1.0, 2.0]] * (MAX_PATH_POINTS + 1)}, "'path' = [[0.0, 1.0, 2.0], [0.0, 1.0, 2.0]"),
        ({"path": [[0.0, 1.0]]}, "does not fit"),
        ({"path": [[0.0, 1.0, 2.0]], "regions_entered": ["kitchen"], "entered_at": [5]}, "do not index its path"),
    ],
)
def test_a_status_past_the_caps_is_a_fault_of_the_robot(status, said):
    endpoint = free_endpoint()
    with fake_robot(endpoint, status):
        link = link_to(endpoint)
        try:
            with pytest.raises(RobotFault) as fault:
                link.start("move", "kitchen")
            assert said in str(fault.value)
        finally:
            link.close()


def test_messages_are_capped_in_size_here_and_in_zenoh():
    with pytest.raises(RobotFault) as fault:
        check_message("status", b" " * (MAX_MESSAGE_BYTES + 1), "k")
    assert "semplan takes at most" in str(fault.value)
    for serves in (True, False):
        config = session_config(ZenohSettings(serves=serves))
        assert json.loads(config.get_json("transport/link/rx/max_message_size")) == MAX_MESSAGE_BYTES


def test_a_lease_granted_to_another_run_or_for_any_length_is_handled(capfd):
    endpoint = free_endpoint()
    with fake_robot(endpoint, lease_status={"run": "someone"}):
        with pytest.raises(RobotBusy) as refused:
            link_to(endpoint)
        assert "granted its lease to run someone, not to this run" in str(refused.value)
    for length in (0.0, 1e300):  # renewed neither in a busy loop nor with a wait too long for a lock
        endpoint = free_endpoint()
        with fake_robot(endpoint, lease_status={"expires_in": length}):
            link = link_to(endpoint)
            time.sleep(0.2)
            assert link._renewer.is_alive()
            link.close()
    assert "Traceback" not in capfd.readouterr().err


def test_a_run_reads_nothing_older_than_the_state_its_lease_was_granted_in():
    endpoint = free_endpoint()
    with fake_robot(endpoint, lease_status={"seq": 5}) as robot:
        link = link_to(endpoint, call_timeout=0.5)
        try:
            robot.put(f"{PREFIX}/sensors/has_beer", encode("sensor", name="has_beer", value=True, seq=4))  # before a reset
            with pytest.raises(RobotFault, match="no reading on semplan/robot/sensors/has_beer"):
                link.read("has_beer")
            robot.put(f"{PREFIX}/sensors/has_beer", encode("sensor", name="has_beer", value=False, seq=5))
            assert link.read("has_beer") is False
        finally:
            link.close()
