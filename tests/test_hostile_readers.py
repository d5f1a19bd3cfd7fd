"""Every reader under hostile input (issue 21, items 8, 12 and 13): alias bombs, huge numbers, absurd rates and counts.

Work is bounded without a timer: the commands run in a subprocess under a CPU
limit (RLIMIT_CPU), and the YAML walk counts the nodes it visits.
"""

from __future__ import annotations

import resource
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from semplan.errors import SemplanError
from semplan.world.yamlnodes import MAX_REPEATED_VALUES, YamlSource, _Shape

ROOT = Path(__file__).resolve().parents[1]
#: CPU seconds a bounded command may take here; the unbounded ones took minutes
CPU_SECONDS = 20


def _bomb(levels: int = 10, width: int = 9) -> str:
    """``levels`` lists of ``width`` aliases of the one before: width**levels values in a few hundred bytes."""
    lines = [f"a0: &a0 [{', '.join(['x'] * width)}]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * width)}]" for i in range(1, levels)]
    return "\n".join(lines) + "\n"


def _limited():
    resource.setrlimit(resource.RLIMIT_CPU, (CPU_SECONDS, CPU_SECONDS))


def semplan(*args, cwd=None):
    """A whole process under the CPU limit: a command that loops is killed (SIGXCPU) and fails the test."""
    code = "from semplan.cli import main; main()"
    return subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True, text=True,
                          preexec_fn=_limited, cwd=cwd)


@pytest.fixture
def house(tmp_path):
    for folder in ("specs", "maps", "scenarios"):
        shutil.copytree(ROOT / folder, tmp_path / folder)
    return tmp_path


def _error_of(result, *words: str) -> str:
    assert result.returncode == 2, (result.returncode, result.stderr[-2000:])
    assert "Traceback" not in result.stderr
    for word in words:
        assert word in result.stderr, result.stderr
    return result.stderr


# ---- item 8: YAML alias bombs


def test_the_yaml_walk_visits_each_node_once_however_the_aliases_nest():
    levels, width = 30, 9  # 9**30 values written out
    shape = _Shape(yaml.compose(_bomb(levels, width), Loader=yaml.SafeLoader))
    references = levels * width + 2 * levels  # the items of the lists, the keys and values of the mapping
    assert shape.visits == 1 + references


@pytest.mark.parametrize("command", [
    ("check", "map", "{bomb}"),
    ("simulate", "specs/beer.spec", "--scenario", "{bomb}"),
    ("campaign", "specs/beer.spec", "--faults", "{bomb}", "--runs", "2"),
    ("run", "specs/beer.spec", "--robot", "{bomb}"),
])
def test_an_alias_bomb_is_an_error_at_its_anchor_in_every_reader(house, command):
    bomb = house / "bomb.yaml"
    bomb.write_text(_bomb(), encoding="utf-8")
    assert bomb.stat().st_size < 600
    result = semplan(*(part.format(bomb=bomb) for part in command), cwd=house)
    _error_of(result, "aliases repeat values until the document holds 4,412,961,516 values", "bomb.yaml:9:")


def test_an_alias_bomb_in_a_map_the_language_server_reads_is_bounded(house):
    (house / "maps" / "house.yaml").write_text(_bomb(), encoding="utf-8")
    code = (
        "import sys; from semplan.lsp import analysis;"
        "table = analysis.symbol_table(open(sys.argv[1]).read(), sys.argv[1], analysis.FloorplanCache());"
        "print('regions' if table.lookup('kitchen') else 'no map')"
    )
    result = subprocess.run([sys.executable, "-c", code, str(house / "specs" / "beer.spec")], capture_output=True,
                            text=True, preexec_fn=_limited)
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.strip() == "no map"


def test_a_value_that_contains_itself_is_an_error():
    with pytest.raises(SemplanError, match="contains itself through an alias") as caught:
        YamlSource("loop.yaml", "a: &x [1, *x]\n").compose()
    assert caught.value.diagnostics[0].span.line == 1


def test_aliases_that_repeat_a_modest_part_of_a_file_are_read():
    """A polygon written once and used by two regions, and as many repeats as the cap allows."""
    repeats = MAX_REPEATED_VALUES // 13  # the polygon is 13 values: the list, 4 points, 8 numbers

    def uses(count: int) -> str:
        return "shape: &p [[0, 0], [1, 0], [1, 1], [0, 1]]\nuses: [" + ", ".join(["*p"] * count) + "]\n"

    assert YamlSource("ok.yaml", uses(repeats)).compose() is not None
    with pytest.raises(SemplanError, match="aliases repeat values"):
        YamlSource("too-many.yaml", uses(repeats + 1)).compose()
