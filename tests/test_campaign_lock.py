"""Two campaigns on one ``--out`` (issue 21, item 6): the second is refused while the first runs, nothing is doubled."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from semplan.campaign.results import ResultStore
from semplan.campaign.runner import plan_chunks
from semplan.errors import SemplanError

ROOT = Path(__file__).resolve().parents[1]
RUNS = 8


def campaign(out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "semplan", "campaign", str(ROOT / "specs" / "beer.spec"),
            "--faults", str(ROOT / "scenarios" / "faults-household.yaml"), "--runs", str(RUNS), "--chunk", "2",
            "--workers", "1", "--samples", "600", "--steps", "40", "--worst", "0", "--out", str(out), "--json", *extra]


def _wait_for_header(first: subprocess.Popen, out: Path) -> None:
    """Until the first campaign has written its header line (it holds the lock from before that)."""
    for _ in range(1200):
        if out.exists() and out.read_bytes().endswith(b"\n"):
            return
        assert first.poll() is None, first.communicate()
        time.sleep(0.1)
    pytest.fail("the first campaign wrote no header in 120 s")


def test_a_second_resume_is_refused_while_the_first_campaign_runs(tmp_path):
    out = tmp_path / "r.jsonl"
    first = subprocess.Popen(campaign(out), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for_header(first, out)
        os.kill(first.pid, signal.SIGSTOP)  # it holds --out, whatever the machine's speed
        try:
            second = subprocess.run(campaign(out, "--resume"), capture_output=True, text=True, timeout=300)
        finally:
            os.kill(first.pid, signal.SIGCONT)
        assert second.returncode == 2, second
        message = json.loads(second.stdout)["diagnostics"][0]
        assert "being written by another campaign" in message["message"] and str(out) in message["message"]
        assert "Traceback" not in second.stderr
        first_out, first_err = first.communicate(timeout=300)
    finally:
        if first.poll() is None:
            first.kill()
            first.wait()
    assert first.returncode in (0, 1), first_err
    runs = [json.loads(line)["run"] for line in out.read_text().splitlines()[1:]]
    assert sorted(runs) == list(range(RUNS))  # every run once: the second campaign appended nothing
    resumed = subprocess.run(campaign(out, "--resume"), capture_output=True, text=True, timeout=300)
    assert resumed.returncode in (0, 1), resumed.stderr  # the file is still a good one to resume
    assert json.loads(resumed.stdout)["timing"]["computed_runs"] == 0


def test_the_lock_is_released_when_the_store_is_closed(tmp_path):
    out = tmp_path / "r.jsonl"
    chunks = plan_chunks(4, 2)
    with ResultStore({"key": "k"}, chunks, str(out)):
        with pytest.raises(SemplanError, match="being written by another campaign"):
            ResultStore({"key": "k"}, chunks, str(out), resume=True)
    with ResultStore({"key": "k"}, chunks, str(out), resume=True) as again:
        assert again.done == set()
    assert out.read_text().count("\n") == 1  # the refused store wrote no second header


@pytest.mark.parametrize("kind", ["fifo", "too-big"])
def test_resume_reads_back_only_a_regular_file_under_the_size_cap(tmp_path, monkeypatch, kind):
    out = tmp_path / "r.jsonl"
    if kind == "fifo":
        os.mkfifo(out)  # nobody reads it: appending to it would block once its buffer is full
    else:
        out.write_text('{"format": "semplan-campaign-results"}\n' + "x" * 20_000)
        monkeypatch.setenv("SEMPLAN_MAX_INPUT_MB", "0.01")
    with pytest.raises(SemplanError, match={"fifo": "not a regular file", "too-big": "larger than the limit"}[kind]):
        ResultStore({"key": "k"}, plan_chunks(4, 2), str(out), resume=True)
