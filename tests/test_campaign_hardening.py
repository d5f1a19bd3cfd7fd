"""Campaign hardening: a local cluster listens on loopback only; a bad or silent --scheduler fails fast with its cause."""

from __future__ import annotations

import ipaddress
import json
import os
import socket
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.campaign import driver
from semplan.campaign.driver import dask_client
from semplan.cli import main
from semplan.errors import SemplanError

ROOT = Path(__file__).resolve().parents[1]
BEER = str(ROOT / "specs" / "beer.spec")
FAULTS = str(ROOT / "scenarios" / "faults-household.yaml")


def _process_tree(root: int) -> set[int]:
    """``root`` and every process descended from it (the workers and nannies of a local cluster)."""
    pids, grew = {root}, True
    while grew:
        grew = False
        for entry in filter(str.isdigit, os.listdir("/proc")):
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            if int(entry) not in pids and int(stat.rsplit(")", 1)[1].split()[1]) in pids:
                pids.add(int(entry))
                grew = True
    return pids


def _listening_addresses(root: int) -> set[tuple[str, int]]:
    """(address, port) of every TCP socket in LISTEN state held by a process of ``root``'s tree (from /proc/net)."""
    inodes = set()
    for pid in _process_tree(root):
        try:
            fds = os.listdir(f"/proc/{pid}/fd")
        except OSError:
            continue
        for fd in fds:
            try:
                link = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if link.startswith("socket:["):
                inodes.add(link[len("socket:["):-1])
    found = set()
    for table, size in (("tcp", 4), ("tcp6", 16)):
        for line in Path(f"/proc/net/{table}").read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] == "0A" and fields[9] in inodes:  # 0A: LISTEN
                hex_address, hex_port = fields[1].split(":")
                raw = bytes.fromhex(hex_address)
                # /proc/net prints each 32-bit word in host (little-endian) order
                packed = b"".join(raw[i:i + 4][::-1] for i in range(0, size, 4))
                found.add((str(ipaddress.ip_address(packed)), int(hex_port, 16)))
    return found


def test_nothing_of_a_local_campaign_listens_beyond_loopback():
    before = _listening_addresses(os.getpid())
    with dask_client(None, 1) as client:
        opened = _listening_addresses(os.getpid()) - before
        dashboard = client.cluster.scheduler.http_server.port
    # the scheduler, its HTTP server (the dashboard), the worker and its nanny
    assert len(opened) >= 4 and dashboard in {port for _, port in opened}
    assert all(ipaddress.ip_address(address).is_loopback for address, _ in opened), opened


@pytest.fixture
def silent_port():
    """A loopback port that accepts connections (the kernel's backlog) and never says a word."""
    with socket.socket() as listener:
        listener.bind(("127.0.0.1", 0))
        listener.listen(8)
        yield listener.getsockname()[1]


def _closed_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _scheduler_error(address: str, timeout: float = 0.5) -> str:
    with pytest.raises(SemplanError) as caught:
        with dask_client(address, None, timeout=timeout):
            pass
    return str(caught.value)


def test_a_scheduler_port_that_accepts_and_stays_silent_is_an_error_within_the_timeout(silent_port):
    message = _scheduler_error(f"tcp://127.0.0.1:{silent_port}")
    assert "did not answer within 0.5 s" in message and "does not speak as a Dask scheduler" in message


def test_a_refused_scheduler_says_so_at_once():
    assert "Connection refused" in _scheduler_error(f"tcp://127.0.0.1:{_closed_port()}", timeout=30)


@pytest.mark.parametrize("address, cause", [
    ("foo://x", "unknown address scheme 'foo'"),
    ("tcp://127.0.0.1", "missing port number"),
    ("tls://127.0.0.1:1", "a tls:// scheduler needs Dask's TLS settings"),
])
def test_a_scheduler_address_dask_cannot_use_is_an_input_error(address, cause):
    assert cause in _scheduler_error(address)


def test_a_scheduler_without_workers_says_so():
    from distributed import LocalCluster

    with LocalCluster(n_workers=0, host="127.0.0.1", dashboard_address="127.0.0.1:0") as cluster:
        message = _scheduler_error(cluster.scheduler_address)
    assert f"the Dask scheduler at {cluster.scheduler_address} has no workers" in message


def test_the_campaign_command_reports_a_bad_scheduler_without_a_traceback(silent_port, monkeypatch):
    monkeypatch.setattr(driver, "SCHEDULER_TIMEOUT", 0.5)
    for address, cause in ((f"tcp://127.0.0.1:{silent_port}", "did not answer within 0.5 s"),
                           ("foo://x", "unknown address scheme 'foo'"),
                           ("tls://127.0.0.1:1", "needs Dask's TLS settings")):
        result = CliRunner().invoke(main, ["campaign", BEER, "--faults", FAULTS, "--runs", "2", "--steps", "20",
                                           "--samples", "300", "--scheduler", address])
        assert result.exit_code == 2, result.output
        assert cause in result.output and "Traceback" not in result.output


def test_the_dashboard_address_is_printed_when_asked_for_and_is_on_loopback():
    args = ["campaign", BEER, "--faults", FAULTS, "--runs", "2", "--steps", "20", "--samples", "300", "--workers", "1",
            "--worst", "0", "--json"]
    result = CliRunner().invoke(main, args + ["--dashboard"])
    assert result.exit_code == 0, result.output
    assert "Dask dashboard: http://127.0.0.1:" in result.stderr and json.loads(result.stdout)["ok"]
