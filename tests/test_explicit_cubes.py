"""Explicit controllers grouped by input cubes: the same machine as one successor per input valuation, smaller; the
byte cap; check controller on hand-corrupted cubes; version 1 files still read."""

from __future__ import annotations

import itertools
import json
import subprocess
import sys
from pathlib import Path

import pytest

from semplan.errors import SemplanError
from semplan.logic.expr import Iff, Var
from semplan.logic.gr1 import Clause, GR1Spec, Variable
from semplan.spec import compile_file
from semplan.synthesis.controller import ExplicitController, Transition, domain_values
from semplan.synthesis.explicit import TooManyStates, extract_explicit
from semplan.synthesis.solver import synthesize
from semplan.synthesis.symbolic_verifier import verify_explicit
from semplan.synthesis.verifier import verify

ROOT = Path(__file__).resolve().parents[1]
SMALL = ["beer", "patrol", "guard", "fetch-two"]

#: a latch and six sensors nothing reads: 2^6 input valuations, one state
FREE = GR1Spec(
    variables=(Variable("s", "sys"),) + tuple(Variable(f"e{i}", "env") for i in range(6)),
    sys_init=(Clause(Var("s"), text="s at first"),),
    sys_safety=(Clause(Iff(Var("s"), Var("s", True)), text="s never changes"),),
    sys_liveness=(Clause(Var("s"), text="s"),),
    name="latch with free sensors",
)


def valuations(spec: GR1Spec) -> list[dict]:
    names = [v.name for v in spec.inputs]
    return [dict(zip(names, combo)) for combo in itertools.product(*(domain_values(v) for v in spec.inputs))]


def lockstep(spec: GR1Spec, strategy, machine: ExplicitController) -> int:
    """Run the machine beside the symbolic strategy on every input valuation from every state both reach: the same
    values, goals and waits at every step (and the same refusals). Returns the pairs of states visited."""
    every = valuations(spec)
    queue = []
    for inputs in every:
        a, b = strategy.initial(inputs), machine.initial(inputs)
        assert (a is None) == (b is None), inputs
        if a is not None:
            queue.append((a, b))
    seen = set()
    while queue:
        a, b = queue.pop()
        key = (tuple(sorted(a.values.items())), a.goal, b.id)
        if key in seen:
            continue
        seen.add(key)
        assert dict(a.values) == dict(b.values) and a.goal == b.goal, (a, b)
        for inputs in every:
            x, y = strategy.successor(a, inputs), machine.successor(b, inputs)
            assert (x is None) == (y is None), (a, b, inputs)
            if x is not None:
                assert strategy.waiting_on(a, inputs) == machine.waiting_on(b, inputs), (a, inputs)
                queue.append((x, y))
    return len(seen)


@pytest.mark.parametrize("name", SMALL)
def test_the_grouped_machine_answers_every_input_as_the_strategy_does(name):
    spec = compile_file(str(ROOT / "specs" / f"{name}.spec"))
    strategy = synthesize(spec, counterstrategy=False).strategy
    machine = extract_explicit(strategy)
    assert lockstep(spec, strategy, machine) >= len(machine.states)
    again = ExplicitController.from_json(json.loads(json.dumps(machine.to_json())), spec)
    assert again.transitions == machine.transitions


def test_free_inputs_are_dont_cares_not_copies():
    strategy = synthesize(FREE, counterstrategy=False).strategy
    machine = extract_explicit(strategy)
    assert [s.values for s in machine.states] == [{"s": True}]
    assert machine.transitions == {0: [Transition({}, 0)]}
    concrete = machine.concrete()
    assert len(concrete.states) == 64 and {len(ts) for ts in concrete.successors.values()} == {64}
    assert lockstep(FREE, strategy, machine) == 64
    assert verify(FREE, machine).ok and verify_explicit(FREE, machine).ok


def test_cubes_of_a_state_are_disjoint_and_cover_what_the_environment_allows():
    """Every input valuation the environment may choose has exactly one matching transition, from every state."""
    spec = compile_file(str(ROOT / "specs" / "clean.spec"))
    machine = extract_explicit(synthesize(spec, counterstrategy=False).strategy)
    concrete = machine.concrete()
    assert machine.stats["transitions"] * 4 < sum(len(ts) for ts in concrete.successors.values())
    report = verify_explicit(spec, machine)
    assert report.ok, report.failures
    for ts in list(machine.transitions.values())[:40]:
        for one, other in itertools.combinations(ts, 2):
            assert any(one.inputs[k] != v for k, v in other.inputs.items() if k in one.inputs), (one, other)


def test_the_byte_cap_stops_extraction_with_what_to_use_instead(tmp_path):
    strategy = synthesize(compile_file(str(ROOT / "specs" / "clean.spec")), counterstrategy=False).strategy
    with pytest.raises(TooManyStates, match=r"JSON would take .*MB allowed"):
        extract_explicit(strategy, max_bytes=200_000)
    out = tmp_path / "clean.json"
    run = subprocess.run([sys.executable, "-m", "semplan", "synth", "specs/clean.spec", "-o", str(out), "--max-bytes", "1"],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 2 and not out.exists()
    message = " ".join(run.stderr.split())
    assert "more than the 1 MB allowed" in message and "write the symbolic controller (-o controller.ctrl" in message
    assert "--max-bytes" in message


def test_the_memory_cap_stops_extraction_too():
    strategy = synthesize(compile_file(str(ROOT / "specs" / "beer.spec")), counterstrategy=False).strategy
    with pytest.raises(TooManyStates, match=r"more memory than the 1 MB allowed"):
        extract_explicit(strategy, max_memory_mb=1)


def test_a_large_machine_under_the_cap_is_a_warning(tmp_path):
    out = tmp_path / "clean.json"
    run = subprocess.run([sys.executable, "-m", "semplan", "synth", "specs/clean.spec", "-o", str(out), "--max-bytes", "4",
                          "--json"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    warnings = json.loads(run.stdout)["warnings"]
    assert len(warnings) == 1 and "the symbolic controller (-o controller.ctrl) stays small" in warnings[0]
    assert abs(out.stat().st_size - json.loads(out.read_text())["stats"]["estimated_bytes"]) < out.stat().st_size / 20
    quiet = subprocess.run([sys.executable, "-m", "semplan", "synth", "specs/beer.spec", "-o", str(tmp_path / "b.json"),
                            "--json"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert json.loads(quiet.stdout)["warnings"] == []


@pytest.fixture(scope="module")
def beer_json(tmp_path_factory):
    path = tmp_path_factory.mktemp("beer") / "beer.json"
    subprocess.run([sys.executable, "-m", "semplan", "synth", "specs/beer.spec", "-o", str(path)], cwd=ROOT, check=True,
                   capture_output=True, timeout=300)
    return json.loads(path.read_text())


def check(tmp_path, document: dict) -> subprocess.CompletedProcess:
    path = tmp_path / "corrupt.json"
    path.write_text(json.dumps(document))
    return subprocess.run([sys.executable, "-m", "semplan", "check", "controller", "specs/beer.spec", str(path)],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)


def test_check_controller_refuses_overlapping_cubes(tmp_path, beer_json):
    document = json.loads(json.dumps(beer_json))
    state = next(s for s in document["states"] if len(s["transitions"]) > 1)
    state["transitions"].append(dict(state["transitions"][0]))
    run = check(tmp_path, document)
    assert run.returncode == 1
    message = " ".join(run.stdout.split())
    target = state["transitions"][0]["to"]
    assert f"from state {state['id']} the transitions to {target} on [" in message and "overlap" in message
    assert "a controller answers each input once" in message


def test_check_controller_refuses_a_missing_input_valuation(tmp_path, beer_json):
    document = json.loads(json.dumps(beer_json))
    state = next(s for s in document["states"] if len(s["transitions"]) > 1)
    state["transitions"].pop()
    run = check(tmp_path, document)
    assert run.returncode == 1
    assert "the controller has no successor for the inputs" in " ".join(run.stdout.split())


def test_a_cube_that_contradicts_its_target_is_an_input_error(tmp_path, beer_json):
    document = json.loads(json.dumps(beer_json))
    by_id = {s["id"]: s for s in document["states"]}
    state, move, name = next((s, t, k) for s in document["states"] for t in s["transitions"] for k in t["inputs"]
                             if isinstance(by_id[t["to"]]["values"].get(k), bool))
    move["inputs"][name] = not by_id[move["to"]]["values"][name]
    run = check(tmp_path, document)
    assert run.returncode == 2
    assert f"state {state['id']} moves on {name}=" in run.stderr and f"to state {move['to']}, which holds {name}=" in run.stderr


#: a version 1 file, as semplan wrote them: per state its successor states, each answering the inputs it holds
VERSION_1 = {
    "format": "semplan-controller", "version": 1, "spec": "latch", "semantics": "default",
    "variables": [{"name": "s", "owner": "sys", "role": "variable", "domain": {"kind": "bool"}},
                  {"name": "e", "owner": "env", "role": "variable", "domain": {"kind": "bool"}}],
    "goals": ["s"],
    "initial": [0, 1],
    "states": [{"id": 0, "goal": 0, "values": {"s": True, "e": False}, "successors": [0, 1]},
               {"id": 1, "goal": 0, "values": {"s": True, "e": True}, "successors": [0, 1]}],
}
LATCH = GR1Spec(variables=(Variable("s", "sys"), Variable("e", "env")), sys_init=FREE.sys_init,
                sys_safety=FREE.sys_safety, sys_liveness=FREE.sys_liveness, name="latch")


def test_version_1_files_still_read():
    machine = ExplicitController.from_json(VERSION_1, LATCH)
    assert machine.transitions[0] == [Transition({"e": False}, 0), Transition({"e": True}, 1)]
    assert machine.successor(machine.state(0), {"e": True}).id == 1
    assert verify_explicit(LATCH, machine).ok and verify(LATCH, machine).ok
    with pytest.raises(SemplanError, match="version 3 is not supported .*reads versions 1, 2"):
        ExplicitController.from_json({**VERSION_1, "version": 3}, LATCH)
