"""Start-up: a command imports only what it uses (issue 11; the timings are in bench/latency.py)."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from semplan.motion.halton import ScrambledHalton

HOUSE = Path(__file__).resolve().parent.parent / "maps" / "house.yaml"
HEAVY = ("scipy", "shapely", "numpy", "dd", "networkx", "lark", "yaml")


def imported_after(code: str) -> set[str]:
    """The top-level packages a fresh interpreter has loaded after running ``code``."""
    probe = code + "\nimport sys, json\nprint(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))"
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return set(json.loads(done.stdout.splitlines()[-1]))


def test_importing_the_command_line_loads_no_solver_geometry_or_numerics():
    assert imported_after("import semplan.cli") & set(HEAVY) == set()


def test_help_loads_no_solver_geometry_or_numerics():
    code = "from semplan.cli import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n    pass"
    assert imported_after(code) & set(HEAVY) == set()


def test_fmt_loads_the_grammar_but_no_compiler_geometry_or_solver(tmp_path):
    spec = tmp_path / "s.spec"
    spec.write_text("sensor s\nalways s\n", encoding="utf-8")
    code = f"from semplan.cli import main\ntry:\n    main(['fmt', '--check', {str(spec)!r}])\nexcept SystemExit:\n    pass"
    loaded = imported_after(code)
    assert "lark" in loaded
    assert loaded & {"scipy", "shapely", "numpy", "dd", "networkx", "yaml"} == set()


def test_check_syntax_lists_actions_without_a_primitive_without_loading_the_simulator(tmp_path):
    spec = tmp_path / "s.spec"
    spec.write_text("sensor s\naction wave\nif s then wave\n", encoding="utf-8")
    code = f"from semplan.cli import main\ntry:\n    main(['check', 'syntax', {str(spec)!r}])\nexcept SystemExit:\n    pass"
    probe = code + "\nimport sys\nprint('semplan.execution.primitives' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert "no built-in primitive for wave" in done.stdout
    assert done.stdout.splitlines()[-1] == "False"


def test_solving_loads_dd_without_networkx_and_networkx_still_imports_afterwards():
    # dd would import networkx (for pictures semplan never draws): a quarter second of every solve
    assert "networkx" not in imported_after("import semplan.synthesis.solver")
    assert "networkx" in imported_after("import semplan.synthesis.solver, networkx")


def test_keeping_networkx_out_does_not_cost_the_cudd_backend():
    """Were dd to need networkx after all, the import would fail into the slow pure-Python fallback."""
    pytest.importorskip("dd.cudd", reason="this installation has no dd.cudd wheel")
    probe = "import warnings\nwarnings.simplefilter('error')\nfrom semplan.synthesis import encoding\nprint(encoding.BACKEND)"
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "cudd"


def test_building_and_querying_a_roadmap_imports_no_scipy():
    """The core installs without scipy (issue 24): the roadmap's neighbours and routes need none of it."""
    code = ("from semplan.world.loader import load_floorplan\nfrom semplan.motion.roadmap import Roadmap\n"
            f"plan = load_floorplan({str(HOUSE)!r})\nroadmap = Roadmap.build(plan, samples=300)\n"
            "assert roadmap.plan_to_region(plan.robot.start, 'kitchen', {'bedroom_door'}) is None\n"
            "assert roadmap.plan_to_region(plan.robot.start, 'kitchen') is not None")
    assert "scipy" not in imported_after(code)


def test_halton_points_are_seeded_and_continue_the_sequence():
    assert np.array_equal(ScrambledHalton(3).random(50), ScrambledHalton(3).random(50))
    assert not np.array_equal(ScrambledHalton(3).random(50), ScrambledHalton(4).random(50))
    sampler = ScrambledHalton(7)
    assert np.array_equal(np.concatenate([sampler.random(20), sampler.random(30)]), ScrambledHalton(7).random(50))


@pytest.mark.parametrize("seed", [0, 1, 12345])
def test_halton_points_stratify_every_base(seed):
    """The first b**m points put one coordinate in each interval of width b**-m: what makes the samples even."""
    for column, base, m in ((0, 2, 10), (1, 3, 6)):
        first = ScrambledHalton(seed).random(base ** m)[:, column]
        assert first.min() >= 0.0 and first.max() < 1.0
        assert sorted(np.floor(first * base ** m).astype(int)) == list(range(base ** m))


def _check_syntax_with_cache_home(tmp_path, cache_home: str) -> subprocess.CompletedProcess:
    spec = tmp_path / "s.spec"
    spec.write_text("sensor s\naction beep\nif s then beep\n", encoding="utf-8")
    code = f"from semplan.cli import main\nmain(['check', 'syntax', {str(spec)!r}])"
    env = {**os.environ, "XDG_CACHE_HOME": cache_home}
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path)


def test_the_analysed_grammar_is_cached_in_the_users_cache_folder(tmp_path):
    cache = tmp_path / "cache"
    first = _check_syntax_with_cache_home(tmp_path, str(cache))
    assert first.returncode == 0, first.stderr
    assert (cache / "semplan" / "grammar-parser.lark-cache").is_file()
    assert stat.S_IMODE((cache / "semplan").stat().st_mode) == 0o700
    again = _check_syntax_with_cache_home(tmp_path, str(cache))
    assert again.returncode == 0 and again.stdout == first.stdout


@pytest.mark.parametrize("cache_home", ["relative/cache", "/proc/semplan-no-cache"])
def test_without_a_usable_cache_folder_the_grammar_is_built_each_time(tmp_path, cache_home):
    result = _check_syntax_with_cache_home(tmp_path, cache_home)
    assert result.returncode == 0, result.stderr
    assert not (tmp_path / "relative").exists()
