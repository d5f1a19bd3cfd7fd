"""The header of a ``.ctrl`` file, checked field by field (issue 21 item 11).

The spec's digest covers the rules, not the header: a damaged or hostile
``goal_count`` of 10^9 built 2*10^9 root names (5.7 GB, MemoryError) before
anything looked at it. Each command runs under a CPU limit, so a header that
makes the reader work for minutes fails the test instead of hanging it.
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
from pathlib import Path

import pytest

from semplan.spec import compile_file
from semplan.synthesis.ctrl_file import parse_controller

ROOT = Path(__file__).resolve().parents[1]
BEER = ROOT / "specs" / "beer.spec"
CPU_SECONDS = 30


def _limited():
    resource.setrlimit(resource.RLIMIT_CPU, (CPU_SECONDS, CPU_SECONDS))


def semplan(*args):
    code = "from semplan.cli import main; main()"
    return subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True, text=True,
                          preexec_fn=_limited, cwd=ROOT)


@pytest.fixture(scope="module")
def document(tmp_path_factory) -> dict:
    path = tmp_path_factory.mktemp("ctrl") / "beer.ctrl"
    assert semplan("synth", BEER, "-o", path).returncode == 0
    return json.loads(path.read_text(encoding="utf-8"))


def _damaged(document: dict, tmp_path: Path, change) -> Path:
    data = json.loads(json.dumps(document))
    change(data)
    path = tmp_path / "damaged.ctrl"
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


def _set(key, value):
    def change(data):
        data[key] = value
    return change


def _one_more_bit(data):
    data["bits"]["groups"]["location"].append("location@3")
    data["bits"]["outputs"].insert(3, "location@3")


DAMAGE = {
    "a billion goals": (_set("goal_count", 1_000_000_000), "goal_count is 1000000000, but the spec has 3 goals"),
    "a goal too few": (_set("goal_count", 2), "goal_count is 2, but the spec has 3 goals"),
    "a billion assumptions": (_set("assumption_count", 1_000_000_000), "assumption_count is 1000000000, but the spec has"),
    "a count that is true": (_set("goal_count", True), "goal_count is true, not a count"),
    "a count that is a string": (_set("goal_count", "3"), "goal_count is \"3\", not a count"),
    "a constant that is a string": (_set("constants", {"winning": "false"}), "constant winning is \"false\", not bool"),
    "a goal that is no text": (_set("goals", [1, 2, 3]), "a goal is 1, not str"),
    "a bit too many": (_one_more_bit, "the bit groups are not those of the variables' domains"),
}


@pytest.mark.parametrize("damage", DAMAGE)
@pytest.mark.parametrize("command", [("simulate", BEER, "--controller"), ("check", "controller", BEER)])
def test_a_damaged_ctrl_header_is_an_input_error_that_says_which_field(document, tmp_path, damage, command):
    change, message = DAMAGE[damage]
    result = semplan(*command, _damaged(document, tmp_path, change))
    assert result.returncode == 2, (result.returncode, result.stderr[-2000:])
    assert "Traceback" not in result.stderr
    assert message in result.stderr


@pytest.mark.parametrize("key, message", [("goal_count", "but the file has 3 goals"),
                                          ("assumption_count", "assumption_count is 1000000000: the file holds")])
def test_without_a_spec_the_counts_are_bounded_by_the_file_itself(document, tmp_path, key, message):
    """The file's own goals and BDDs bound its counts when no spec is given to compare with (in a process of
    its own, under a memory limit too: the unchecked count filled gigabytes)."""
    path = _damaged(document, tmp_path, _set(key, 1_000_000_000))
    code = ("import json, sys\n"
            "from semplan.errors import SemplanError\n"
            "from semplan.synthesis.ctrl_file import parse_controller\n"
            "try:\n"
            "    parse_controller(json.loads(open(sys.argv[1]).read()), None, source=sys.argv[1])\n"
            "except SemplanError as error:\n"
            "    sys.exit(str(error))\n")

    def limited():
        _limited()
        resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))

    result = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True, preexec_fn=limited)
    assert result.returncode == 1 and "Traceback" not in result.stderr, result.stderr[-2000:]
    assert message in result.stderr


def test_an_undamaged_header_loads(document):
    strategy = parse_controller(document, compile_file(str(BEER)), source="beer.ctrl")
    assert len(strategy.relations) == 3
