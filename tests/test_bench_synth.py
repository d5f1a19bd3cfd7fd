"""bench/synth.py --baseline: how it runs a baseline solver and reads its answer (with a stand-in for slugs)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
import synth  # noqa: E402


def fake_slugs(tmp_path: Path, body: str) -> str:
    script = tmp_path / "slugs"
    script.write_text(f"#!/bin/sh\n{body}\n", encoding="utf-8")
    script.chmod(0o755)
    return str(script)


@pytest.mark.parametrize("verdict", ["realizable", "unrealizable"])
def test_the_verdict_is_read_from_slugs_output(tmp_path, verdict):
    slugs = fake_slugs(tmp_path, f'echo "RESULT: Specification is {verdict}." >&2')
    run = synth.slugs_run(slugs, "any.slugsin", "default", timeout=30)
    assert run["verdict"] == verdict and not run["timeout"]


def test_robotics_semantics_passes_slugs_its_flag(tmp_path):
    slugs = fake_slugs(tmp_path, 'echo "$@" > "$(dirname "$0")/args"; echo "RESULT: Specification is realizable."')
    synth.slugs_run(slugs, "spec.slugsin", "robotics", timeout=30)
    assert (tmp_path / "args").read_text().split() == ["--sysInitRoboticsSemantics", "spec.slugsin"]


def test_a_crash_is_an_error_not_a_verdict(tmp_path):
    run = synth.slugs_run(fake_slugs(tmp_path, "exit 3"), "any.slugsin", "default", timeout=30)
    assert run["verdict"] == "error (exit 3)"


def test_a_slow_run_is_stopped_at_the_timeout(tmp_path):
    run = synth.slugs_run(fake_slugs(tmp_path, "exec sleep 30"), "any.slugsin", "default", timeout=0.5)
    assert run["verdict"] == "timeout" and run["seconds"] < 10


def test_peak_memory_is_the_commands_own():
    # this test process holds far more than 40 MB; a forked child would report that copy
    small = synth.run_process(["true"], timeout=30)
    assert small["peak_mb"] < 40
    big = synth.run_process([sys.executable, "-S", "-c", "b = bytearray(300 * 2**20); b[::4096] = b'x' * len(b[::4096])"],
                            timeout=60)
    assert big["peak_mb"] > 300 and big["code"] == 0


def test_the_summary_names_the_worst_file_and_gives_the_median():
    summary = synth.ratio_summary(["a", "b", "c", "d"], [0.5, 2.0, 0.25, 1.0])
    assert summary.startswith("worst 2.00 (b), median 0.75, geometric mean")
    assert "geometric mean 0.71" in summary
