"""Symbolic controller files (.ctrl), the symbolic verifier on them, slugs JSON input, and the caps
of explicit extraction."""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
from pathlib import Path

import pytest

from semplan.errors import SemplanError
from semplan.logic.slugsin import parse_slugsin
from semplan.spec import compile_file
from semplan.synthesis.ctrl_file import canonical, controller_text, parse_controller
from semplan.synthesis.explicit import TooManyStates, extract_explicit
from semplan.synthesis.slugs_json import from_slugs_json, to_slugs_json
from semplan.synthesis.solver import synthesize
from semplan.synthesis.symbolic_verifier import verify_explicit, verify_symbolic

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from house_family import grid, write_building  # noqa: E402

SHIPPED = [p for p in sorted((ROOT / "specs").glob("*.spec")) if not p.name.startswith("unrealizable")]


def strategy_of(path: Path):
    spec = compile_file(str(path))
    return spec, synthesize(spec, counterstrategy=False).strategy


def walk(strategy, steps: int, seed: int) -> list[tuple]:
    """A run under random lawful inputs: (values, goal) per step."""
    rng = random.Random(seed)
    bdd = strategy.bdd
    allowed = bdd.exist(strategy.game.outputs, strategy.env_init)
    bits = bdd.pick(allowed, care_vars=set(strategy.game.inputs))
    state = strategy.initial(strategy.encoding.decode(bits))
    run = [(dict(state.values), state.goal)]
    for _ in range(steps):
        options = list(bdd.pick_iter(strategy.allowed_inputs(strategy._encode(state.values)),
                                     care_vars=set(strategy.game.inputs_next)))
        chosen = rng.choice(options)
        state = strategy.successor(state, strategy.encoding.decode({k[:-1]: v for k, v in chosen.items()}))
        run.append((dict(state.values), state.goal))
    return run


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_ctrl_round_trip_runs_the_same(path):
    spec, strategy = strategy_of(path)
    document = json.loads(controller_text(strategy))
    assert document["format"] == "semplan-symbolic-controller" and document["version"] == 3
    assert len(document["spec_sha256"]) == 64
    loaded = parse_controller(document, spec)
    assert walk(loaded, 25, seed=7) == walk(strategy, 25, seed=7)


def both_controllers(path: Path):
    """The spec, its explicit machine and its ``.ctrl`` document, or why the machine is too large; no BDD outlives this.

    pytest keeps a skipped or failed test's exception in a reference cycle
    with its frames; a BDD reachable from them (a local of the test, or of
    the frames of a ``TooManyStates`` it skips on) is then freed by the
    cycle collector, which may free dd's manager before its nodes ("Still N
    nodes referenced upon shutdown").
    """
    spec, strategy = strategy_of(path)
    try:  # the enumerating verifier is the reference here; it is meant for machines of this size
        controller = extract_explicit(strategy, max_states=5000, max_memory_mb=1500)
    except TooManyStates as exc:
        return f"{path.name}: its explicit machine is too large for the enumerating verifier ({exc})"
    return spec, controller, json.loads(controller_text(strategy))


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_symbolic_and_enumerating_verifiers_agree_on_shipped_specs(path):
    from semplan.synthesis.verifier import verify

    found = both_controllers(path)
    if isinstance(found, str):
        pytest.skip(found)
    spec, controller, document = found
    assert verify(spec, controller).ok
    assert verify_explicit(spec, controller).ok
    assert verify_symbolic(spec, document, "<test>").ok


def test_ctrl_for_other_rules_is_refused_for_running_but_verified():
    spec, strategy = strategy_of(ROOT / "specs" / "beer.spec")
    document = json.loads(controller_text(strategy))
    document["spec_sha256"] = "0" * 64
    with pytest.raises(SemplanError, match="other rules"):
        parse_controller(document, spec)
    report = verify_symbolic(spec, document, "c.ctrl")
    assert report.ok and any("other rules" in f for f in report.failures)


def test_damaged_ctrl_is_an_error_not_a_crash():
    spec, strategy = strategy_of(ROOT / "specs" / "beer.spec")
    document = json.loads(controller_text(strategy))
    first = next(k for k in document["bdd"] if k.isdigit())
    document["bdd"][first] = [0, 12345, "T"]
    with pytest.raises(SemplanError, match="malformed"):
        parse_controller(document, spec)


def synth_ctrl(spec: Path, out: Path, hash_seed: str) -> bytes:
    """``semplan synth SPEC -o out`` in a process of its own, with its own string hashes and memory layout."""
    proc = subprocess.run([sys.executable, "-m", "semplan", "synth", str(spec), "-o", str(out), "--json"], capture_output=True,
                          text=True, timeout=300, env={**os.environ, "PYTHONHASHSEED": hash_seed})
    assert proc.returncode == 0, proc.stderr
    return out.read_bytes()


@pytest.mark.parametrize("name", ["beer.spec", "office-delivery.spec"])
def test_synth_writes_the_same_ctrl_bytes_whatever_the_process(name, tmp_path):
    """dd numbers nodes by address; the file is canonical: nodes 2, 3, ... in dump order, levels sorted by name."""
    spec = ROOT / "specs" / name
    first, second = (synth_ctrl(spec, tmp_path / f"c{run}.ctrl", seed) for run, seed in ((1, "1"), (2, "2")))
    assert first == second
    document = json.loads(first)
    assert canonical(document) == document
    nodes = [k for k in document["bdd"] if k.isdigit()]
    assert nodes == [str(n) for n in range(2, len(nodes) + 2)]  # 1 and -1 are dd's constants
    assert list(document["bdd"]["level_of_var"]) == sorted(document["bdd"]["level_of_var"])
    check = subprocess.run([sys.executable, "-m", "semplan", "check", "controller", str(spec), str(tmp_path / "c1.ctrl"),
                            "--json"], capture_output=True, text=True, timeout=300)
    assert check.returncode == 0 and json.loads(check.stdout)["ok"], check.stdout + check.stderr


def renumbered(document: dict, old: int, new: int) -> dict:
    """The document with node ``old`` called ``new``, in its definition and in every reference to it."""
    def ref(x):
        return x if x in ("T", "F") or abs(x) != old else (new if x > 0 else -new)

    dump = document["bdd"]
    nodes = {(str(new) if key == str(old) else key): [level, ref(low), ref(high)]
             for key, (level, low, high) in ((k, v) for k, v in dump.items() if k.isdigit())}
    bdd = {"level_of_var": dump["level_of_var"], "roots": {n: ref(u) for n, u in dump["roots"].items()}, **nodes}
    return {**document, "bdd": bdd}


def with_node(document: dict, key: str, change) -> dict:
    """The document with node ``key`` replaced by ``change([level, low, high])``."""
    return {**document, "bdd": {**document["bdd"], key: change(document["bdd"][key])}}


def damages(document: dict) -> dict[str, tuple[dict, str]]:
    """Files dd's loader would misread or crash on, with what the error says."""
    nodes = document["bdd"]
    first = next(k for k in nodes if k.isdigit())  # a bit's node: its children are the constants
    inner = next(k for k, node in nodes.items() if k.isdigit() and all(isinstance(c, int) for c in node[1:]))
    return {
        "node 1": (renumbered(document, int(first), 1), "node id '1'"),
        "leading zero": ({**document, "bdd": {(("0" + k) if k == first else k): v for k, v in nodes.items()}}, f"node id '0{first}'"),
        "complemented high": (with_node(document, inner, lambda n: [n[0], n[1], -n[2]]), f"node {inner} is not reduced"),
        "high false": (with_node(document, first, lambda n: [n[0], "T", "F"]), f"node {first} is not reduced"),
        "equal children": (with_node(document, first, lambda n: [n[0], "T", "T"]), f"node {first} is not reduced"),
        "child above": (with_node(document, inner, lambda n: [nodes[str(n[2])][0], n[1], n[2]]),
                        f"node {inner} at level"),
    }


def test_ctrl_nodes_dd_would_misread_are_input_errors():
    spec, strategy = strategy_of(ROOT / "specs" / "beer.spec")
    good = json.loads(controller_text(strategy))
    del strategy
    assert parse_controller(good, spec) is not None
    for name, (document, message) in damages(good).items():
        try:  # not pytest.raises: its saved traceback would keep BDDs alive past their manager
            parse_controller(document, spec, source="c.ctrl")
        except SemplanError as exc:
            said = str(exc)
        else:
            pytest.fail(f"{name}: loaded")
        assert "c.ctrl: malformed symbolic controller file" in said and message in said, (name, said)


def test_ctrl_with_a_node_numbered_1_exits_2_naming_the_file(tmp_path):
    spec = ROOT / "specs" / "beer.spec"
    good = json.loads(synth_ctrl(spec, tmp_path / "good.ctrl", "0"))
    bad = tmp_path / "bad.ctrl"
    bad.write_text(json.dumps(damages(good)["node 1"][0]))
    for command in (["check", "controller", str(spec), str(bad)], ["simulate", str(spec), "--controller", str(bad)]):
        proc = subprocess.run([sys.executable, "-m", "semplan", *command], capture_output=True, text=True, timeout=300)
        assert proc.returncode == 2, proc.stdout + proc.stderr
        assert f"{bad}: malformed symbolic controller file" in " ".join(proc.stderr.split()), proc.stderr
        assert "Traceback" not in proc.stderr and "Still" not in proc.stderr


GAME = """[INPUT]
r
[OUTPUT]
g
[SYS_TRANS]
| ! r' g'
[SYS_LIVENESS]
g
"""


def ctrl_with(document: dict, spec, change) -> dict:
    """The document of a strategy whose BDDs were changed by ``change(strategy)`` (a mutant)."""
    strategy = parse_controller(document, spec)
    change(strategy)
    return json.loads(controller_text(strategy))


def test_symbolic_verifier_rejects_mutants():
    spec = parse_slugsin(GAME, "game.slugsin")
    strategy = synthesize(spec, counterstrategy=False).strategy
    good = json.loads(controller_text(strategy))
    assert verify_symbolic(spec, good, "<good>").ok

    def never_grant(s):  # g stays false: breaks "r' -> g'" whenever r comes
        s.relations[0] = s.relations[0] & ~s.bdd.var("g'") | (~s.bdd.var("g'") & s.bdd.exist({"g'"}, s.relations[0]))

    def no_answer(s):  # no move when r is requested
        s.relations[0] &= ~s.bdd.var("r'")

    def wrong_start(s):
        s.initial_states = s.bdd.false

    broken = {
        never_grant: "system safety",
        no_answer: "environment moves",
        wrong_start: "initial states",
    }
    for change, check in broken.items():
        report = verify_symbolic(spec, ctrl_with(good, spec, change), "<mutant>")
        assert not {c.name: c.ok for c in report.checks}[check], (change.__name__, report.checks)


def test_symbolic_verifier_finds_a_goal_never_reached():
    spec = parse_slugsin(GAME.replace("| ! r' g'", "1"), "lazy.slugsin")
    strategy = synthesize(spec, counterstrategy=False).strategy
    good = json.loads(controller_text(strategy))
    assert verify_symbolic(spec, good, "<good>").ok

    def lazy(s):  # never grant: allowed by safety, misses the goal
        s.relations[0] = s.bdd.exist({"g'"}, s.relations[0]) & ~s.bdd.var("g'")

    report = verify_symbolic(spec, ctrl_with(good, spec, lazy), "<mutant>")
    assert not {c.name: c.ok for c in report.checks}["system goals"]
    assert "never reached" in "\n".join(report.failures)


#: the robot keeps h off: its states with h on are winning but never reached from a start
HIDDEN = """[INPUT]
r
[OUTPUT]
g
h
[SYS_INIT]
! g
! h
[SYS_TRANS]
| ! r' g'
[SYS_LIVENESS]
g
"""


def test_symbolic_verifier_checks_the_winning_region_runs_re_enter():
    """Past the reachable states: a run re-enters anywhere in `winning` after a failed move (SymbolicStrategy.reenter)."""
    spec = parse_slugsin(HIDDEN, "hidden.slugsin")
    strategy = synthesize(spec, counterstrategy=False).strategy
    good = json.loads(controller_text(strategy))
    del strategy
    report = verify_symbolic(spec, good, "<good>")
    assert report.ok and {c.name: c.ok for c in report.checks}["re-entry"]

    def h(s):
        return s.bdd.var("h")

    def starts_outside(s):
        s.winning &= s.bdd.var("g")

    def region_not_closed(s):  # the robot must grant r, which leads out of "g off"
        s.winning &= ~s.bdd.var("g")

    def no_answer_when_h(s):
        s.relations[0] &= ~(h(s) & s.bdd.var("r'"))

    def unsafe_when_h(s):
        s.relations[0] = (s.relations[0] & ~h(s)) | (h(s) & ~s.bdd.var("g'"))

    def every_move_safe(s):  # what a goal scheduler may take besides the strategy's moves
        s.safe = s.bdd.true

    broken = {
        starts_outside: "lies outside the winning region",
        region_not_closed: "leaves the winning region",
        no_answer_when_h: "in the winning region, from [h] pursuing goal 1 the controller has no successor",
        unsafe_when_h: "in the winning region, a transition from [h] pursuing goal 1 to",
        every_move_safe: "of the file's safe moves, a transition from",
    }
    for change, message in broken.items():
        report = verify_symbolic(spec, ctrl_with(good, spec, change), "<mutant>")
        checks = {c.name: c.ok for c in report.checks}
        assert not checks.pop("re-entry") and all(checks.values()), (change.__name__, report.checks)
        assert message in "\n".join(report.failures), (change.__name__, report.failures)


def test_one_step_meeting_several_goals_advances_past_all():
    spec = parse_slugsin(GAME.replace("[SYS_LIVENESS]\ng\n", "[SYS_LIVENESS]\ng\n\ng\n"), "twice.slugsin")
    controller = extract_explicit(synthesize(spec, counterstrategy=False).strategy)
    assert {s.goal for s in controller.states} == {0}  # meeting goal 1 meets goal 2 too
    assert verify_explicit(spec, controller).ok


def test_slugs_json_round_trip_and_mutant():
    spec = parse_slugsin(GAME, "game.slugsin")
    strategy = synthesize(spec, counterstrategy=False).strategy
    document = to_slugs_json(extract_explicit(strategy, every_start=True))
    assert verify_explicit(spec, from_slugs_json(document, spec), kind="slugs").ok
    for node in document["nodes"].values():
        node["trans"] = node["trans"][:1]  # one answer per state: some allowed input goes unanswered
    report = verify_explicit(spec, from_slugs_json(document, spec), kind="slugs")
    assert not report.ok


def test_explicit_cap_names_the_multiplying_inputs(tmp_path):
    spec, strategy = strategy_of(write_building(grid(2, 3), tmp_path))
    try:  # not pytest.raises: its saved traceback would keep BDDs alive past their manager
        extract_explicit(strategy, max_states=20)
    except TooManyStates as exc:
        states, factors = exc.states, exc.multipliers
    else:
        pytest.fail("extraction went past max_states")
    assert states > 20 and any(name.endswith("_open") for name, _ in factors)


def test_synth_stops_at_max_states_with_a_message(tmp_path):
    spec = write_building(grid(2, 3), tmp_path)
    out = tmp_path / "c.json"
    ctrl = tmp_path / "c.ctrl"
    proc = subprocess.run([sys.executable, "-m", "semplan", "synth", str(spec), "-o", str(ctrl), "--explicit", str(out),
                           "--max-states", "20"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2, proc.stderr
    message = " ".join(proc.stderr.split())
    assert "states found so far" in message and "multiply" in message and "-o controller.ctrl" in message
    assert "Traceback" not in proc.stderr
    assert not out.exists() and ctrl.exists()
    check = subprocess.run([sys.executable, "-m", "semplan", "check", "controller", str(spec), str(ctrl), "--json"],
                           capture_output=True, text=True, timeout=300)
    assert check.returncode == 0 and json.loads(check.stdout)["ok"]


def test_dot_marks_initial_states():
    from semplan.render.dot import controller_to_dot

    spec = parse_slugsin(GAME, "game.slugsin")
    controller = extract_explicit(synthesize(spec, counterstrategy=False).strategy)
    dot = controller_to_dot(controller)
    for i in controller.initial_ids:
        assert f"start{i} -> s{i};" in dot
