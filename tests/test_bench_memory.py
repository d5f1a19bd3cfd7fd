"""bench/memory.py: its robot of Python handlers runs a building's task as the simulated house does, and each
phase is reported with what it holds."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parents[1] / "bench"
sys.path.insert(0, str(BENCH))
import memory  # noqa: E402
from house_family import grid, write_building  # noqa: E402


def test_simulate_and_run_of_a_small_building_do_its_task_phase_by_phase(tmp_path):
    spec = write_building(grid(2, 2), tmp_path)
    ctrl, robot = spec.with_suffix(".ctrl"), memory.robot_file(spec)
    subprocess.run([sys.executable, "-m", "semplan", "synth", str(spec), "-o", str(ctrl)], check=True, capture_output=True)
    for kind in ("simulate", "run"):
        done = subprocess.run([sys.executable, str(BENCH / "memory.py"), "--steps", "30", "--samples", "200",
                               "--phases", kind, str(spec), str(ctrl), str(robot)],
                              capture_output=True, text=True, cwd=tmp_path, check=True)
        phases = [json.loads(line) for line in done.stdout.splitlines()]
        names = [p["phase"] for p in phases]
        assert names[:4] == ["start (imports)", "load spec and map", "load controller (.ctrl)", "build roadmap"]
        assert names[4].startswith(f"{kind} 30 steps") and "task done" in names[4], names[4]
        assert "look-ahead legs" in phases[4]["held"] and "trace" in phases[4]["held"]
        assert all(p["peak"] >= p["rss"] > 0 for p in phases)
