"""The ``check realizability`` and ``synth`` commands: exit codes, files written, JSON."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main
from semplan.logic.slugsin import read_slugsin
from semplan.synthesis.controller import ExplicitController
from semplan.synthesis.verifier import verify

EXAMPLES = Path(__file__).resolve().parents[1].parent / "shared" / "bench" / "slugs-examples"
pytestmark = pytest.mark.skipif(not EXAMPLES.is_dir(), reason=f"benchmark data {EXAMPLES} is absent")
REALIZABLE = EXAMPLES / "networks.slugsin"
UNREALIZABLE = EXAMPLES / "converted" / "unrealizable_waiter.slugsin"


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def test_check_realizability_exit_codes():
    assert run("check", "realizability", REALIZABLE, "--no-explain").exit_code == 0
    assert run("check", "realizability", UNREALIZABLE, "--no-explain").exit_code == 1
    assert run("check", "realizability", "no-such.slugsin").exit_code == 2


def test_check_realizability_json_names_the_semantics():
    result = run("check", "realizability", EXAMPLES / "semantics_diference.slugsin", "--semantics", "robotics",
                 "--no-explain", "--no-reorder", "--json")
    doc = json.loads(result.output)
    assert doc["semantics"] == "robotics" and doc["realizable"] is (result.exit_code == 0)
    assert doc["stats"]["fixpoint_seconds"] >= 0


def test_synth_writes_a_controller_that_verifies(tmp_path):
    out, dot, slugs = tmp_path / "c.json", tmp_path / "c.dot", tmp_path / "s.json"
    result = run("synth", REALIZABLE, "-o", out, "--dot", dot, "--slugs-json", slugs, "--minimize", "--json")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.output)
    assert doc["realizable"] and sorted(doc["written"]) == sorted(map(str, (out, dot, slugs)))
    spec = read_slugsin(str(REALIZABLE))
    assert verify(spec, ExplicitController.load(str(out), spec)).ok
    assert dot.read_text().startswith("digraph")
    nodes = json.loads(slugs.read_text())["nodes"]
    # the slugs file starts from every allowed initial state, the others from one lazy state per initial input
    assert len(nodes) >= doc["states"] and all(set(n) == {"rank", "state", "trans"} for n in nodes.values())


def test_synth_unrealizable_prints_the_playout_and_writes_the_counterstrategy(tmp_path):
    counter = tmp_path / "cs.json"
    result = run("synth", UNREALIZABLE, "--counterstrategy", counter)
    assert result.exit_code == 1
    assert "how the environment wins" in result.output and "can never reach goal" in result.output
    assert json.loads(counter.read_text())["format"] == "semplan-counterstrategy"


def test_synth_refuses_to_overwrite_its_input(tmp_path):
    spec = tmp_path / "x.slugsin"
    spec.write_text(REALIZABLE.read_text())
    result = run("synth", spec, "-o", spec)
    assert result.exit_code == 2 and spec.read_text() == REALIZABLE.read_text()
