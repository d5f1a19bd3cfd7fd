"""The verifier against the synthesizer: synthesized controllers of the realizable slugs examples
and of the shipped realizable specs are accepted, and mutants of them (a dropped transition, a flipped output, a wrong initial
state) are rejected with the matching failure."""

from __future__ import annotations

import csv
import random
from dataclasses import replace
from pathlib import Path

import pytest

from semplan.logic.expr import evaluate
from semplan.cli.common import load_gr1
from semplan.synthesis.controller import ExplicitController

explicit = pytest.importorskip("semplan.synthesis.explicit", reason="the explicit controller extraction is not there yet")
solver = pytest.importorskip("semplan.synthesis.solver", reason="the solver is not there yet")
from semplan.synthesis.symbolic_verifier import verify_explicit  # noqa: E402
from semplan.synthesis.verifier import domain_values, verify  # noqa: E402

#: the enumerating verifier and the symbolic one must agree on every controller and mutant
VERIFIERS = [pytest.param(verify, id="enumerating"), pytest.param(verify_explicit, id="symbolic")]

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT.parent / "shared" / "bench" / "slugs-examples"
#: keep the suite fast: specs whose controllers are larger than this are left to bench/ scripts
MAX_STATES = 300
SEED = 20261214


def realizable_examples() -> list:
    """The realizable slugs examples (when ../shared/bench is there) and the shipped specs."""
    rows = []
    if BENCH.is_dir():
        with open(BENCH / "VERDICTS.tsv", encoding="utf-8") as fh:
            rows = [r for r in csv.DictReader(fh, delimiter="\t") if not r["slugs_flags"] and r["verdict"] == "realizable"]
    shipped = [p for p in sorted((ROOT / "specs").glob("*.spec")) if not p.name.startswith("unrealizable")]
    return [pytest.param(BENCH / r["path"], id=r["path"]) for r in rows] + [
        pytest.param(p, id=f"specs/{p.name}") for p in shipped
    ]


#: controller, or why there is none to test
_controllers: dict[tuple[Path, str], ExplicitController | str] = {}


def synthesized(path: Path, semantics: str) -> ExplicitController:
    """The synthesized controller (cached across the tests of this file); skip when too large or unrealizable."""
    key = (path, semantics)
    if key not in _controllers:
        spec = load_gr1(str(path))
        result = solver.synthesize(spec, semantics=semantics, counterstrategy=False)
        controller: ExplicitController | str
        if not result.realizable:
            controller = f"{path.name} is unrealizable under {semantics} semantics"
        else:
            try:
                controller = explicit.extract_explicit(result.strategy, max_states=MAX_STATES)
            except explicit.TooManyStates:
                controller = f"{path.name}: the controller has more than {MAX_STATES} states"
        _controllers[key] = controller
    if isinstance(_controllers[key], str):
        pytest.skip(_controllers[key])
    return _controllers[key]


def with_changes(c: ExplicitController, states=None, initial=None, transitions=None) -> ExplicitController:
    return ExplicitController(c.spec, states or c.states, initial or c.initial_ids, semantics=c.semantics,
                              transitions=transitions or c.transitions)


def failing(report, check: str) -> str:
    assert not report.ok
    assert not {c.name: c for c in report.checks}[check].ok, report.checks
    return "\n".join(report.failures)


@pytest.mark.parametrize("verify", VERIFIERS)
@pytest.mark.parametrize("semantics", ["default", "robotics"])
@pytest.mark.parametrize("path", realizable_examples())
def test_synthesized_controllers_are_accepted(path, semantics, verify):
    controller = synthesized(path, semantics)
    report = verify(controller.spec, controller)
    assert report.ok, report.failures
    minimized = explicit.minimize_controller(controller)
    assert verify(minimized.spec, minimized).ok


@pytest.mark.parametrize("verify", VERIFIERS)
@pytest.mark.parametrize("path", realizable_examples())
def test_dropped_transition_is_rejected(path, verify):
    controller = synthesized(path, "default")
    rng = random.Random(SEED)
    sid = rng.choice([s.id for s in controller.states if controller.transitions.get(s.id)])
    kept = list(controller.transitions[sid])
    kept.pop(rng.randrange(len(kept)))
    report = verify(controller.spec, with_changes(controller, transitions={**controller.transitions, sid: kept}))
    assert f"from state {sid} [" in failing(report, "environment moves")


@pytest.mark.parametrize("verify", VERIFIERS)
@pytest.mark.parametrize("path", realizable_examples())
def test_flipped_output_is_rejected(path, verify):
    controller = synthesized(path, "default").concrete()  # a transition between two states with all their values
    spec = controller.spec
    rng = random.Random(SEED)
    transitions = [(s, controller.state(t)) for s in controller.states for t in controller.successors.get(s.id, ())]
    rng.shuffle(transitions)
    for s, t in transitions:
        for output in spec.outputs:
            for value in domain_values(output):
                if value == t.values[output.name]:
                    continue
                flipped = {**t.values, output.name: value}
                if all(evaluate(c.formula, s.values, flipped) for c in spec.sys_safety):
                    continue
                mutant_states = [replace(x, values=flipped) if x.id == t.id else x for x in controller.states]
                report = verify(spec, with_changes(controller, states=mutant_states))
                assert f"state {t.id} [" in failing(report, "system safety")
                return
    pytest.skip("no change of one output breaks a safety guarantee on a transition of this controller")


@pytest.mark.parametrize("verify", VERIFIERS)
@pytest.mark.parametrize("semantics", ["default", "robotics"])
@pytest.mark.parametrize("path", realizable_examples())
def test_wrong_initial_state_is_rejected(path, semantics, verify):
    controller = synthesized(path, semantics).concrete()  # starts with all their values: one per allowed start
    inputs = [v.name for v in controller.spec.inputs]
    key = (lambda s: tuple(s.values[n] for n in inputs)) if semantics == "default" else (lambda s: tuple(sorted(s.values.items())))
    rng = random.Random(SEED)
    starts = [controller.state(i) for i in controller.initial_ids]
    # a start whose inputs (default) or values (robotics) no other start shares, and a state that differs from it
    lonely = [s for s in starts if sum(key(o) == key(s) for o in starts) == 1]
    others = [s for s in controller.states if s.id not in controller.initial_ids]
    if not lonely or not others:
        pytest.skip("every initial state has a twin, or every state is initial")
    start = rng.choice(lonely)
    usable = [s for s in others if key(s) != key(start)]
    if not usable:
        pytest.skip("no non-initial state differs from the initial ones")
    wrong = rng.choice(usable)
    initial = [wrong.id if i == start.id else i for i in controller.initial_ids]
    report = verify(controller.spec, with_changes(controller, initial=initial))
    assert "no initial state for" in failing(report, "initial states")
