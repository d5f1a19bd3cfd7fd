"""Campaigns ship the symbolic strategy (.ctrl): the same runs as the explicit machine, exact replays, the office floor.

The symbolic and the explicit controller of one strategy make the same moves,
so the same seeds give the same runs; a worker's strategy numbers its states
afresh for each run, so a run replays exactly from the written ``.ctrl`` file
whatever ran before it on that worker.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.campaign.controller import RememberedSteps, campaign_controller
from semplan.campaign.driver import STEPS_PER_FAULT_FREE_STEP, fault_free_steps, prepare, replay_scenario
from semplan.campaign.faults import load_faults
from semplan.campaign.runner import CampaignJob, WorkerContext
from semplan.cli import main
from semplan.execution import load_scenario, simulate
from semplan.motion.roadmap import Roadmap
from semplan.runtime.policies import DEFAULT_MAX_STEPS
from semplan.spec import compile_file
from semplan.synthesis.ctrl_file import canonical, controller_text, load_controller
from semplan.synthesis.explicit import extract_explicit
from semplan.synthesis.solver import synthesize

ROOT = Path(__file__).resolve().parents[1]
BEER = str(ROOT / "specs" / "beer.spec")
HOUSEHOLD = str(ROOT / "scenarios" / "faults-household.yaml")
OFFICE = str(ROOT / "specs" / "office-delivery.spec")
OFFICE_FAULTS = str(ROOT / "scenarios" / "faults-office.yaml")
SAMPLES, RUNS = 600, 6


@pytest.fixture(scope="module")
def beer():
    return compile_file(BEER)


@pytest.fixture(scope="module")
def job(beer, house):
    return prepare(beer, campaign_controller(beer), house, load_faults(HOUSEHOLD), seed=3, steps=40,
                   sync="on-completion", samples=SAMPLES)


def without_state_numbers(trace) -> dict:
    """A trace as JSON without the controller's state numbers (the two forms number their states differently)."""
    data = trace.to_json()
    for step in data["steps"]:
        step.pop("controller_state")
    return data


@pytest.fixture(scope="module")
def counter_job(beer, house):
    """The explicit machine holds only the goals its counter reaches, so it is compared under the counter alone."""
    return prepare(beer, campaign_controller(beer), house, load_faults(HOUSEHOLD), seed=3, steps=40,
                   sync="on-completion", samples=SAMPLES, goal_order="counter")


def test_the_symbolic_controller_runs_the_same_runs_as_the_explicit_one(beer, counter_job):
    """Same seeds, same traces, whether the worker steps the shipped BDDs (remembering its answers) or the machine."""
    job = counter_job
    assert job.controller.document["format"] == "semplan-symbolic-controller"
    worker = WorkerContext.load(job)
    assert isinstance(worker.controller, RememberedSteps)
    explicit = WorkerContext(job, extract_explicit(synthesize(beer, counterstrategy=False).strategy), worker.roadmap)
    compared = 0
    for _ in range(2):  # the second time round, every answer of the symbolic strategy is a remembered one
        for run in range(RUNS):
            symbolic, machine = without_state_numbers(worker.trace(run)), without_state_numbers(explicit.trace(run))
            apart = first_reentry_only_symbolic(symbolic, machine)
            if apart is None:
                assert symbolic == machine
                compared += 1
            else:  # the machine holds only the states its strategy reaches (docs/simulation.md, "Re-entry")
                assert symbolic["steps"][:apart] == machine["steps"][:apart]
    assert compared >= RUNS, "too few runs were compared whole"
    assert worker.controller._answers, "no answer was remembered"


def first_reentry_only_symbolic(symbolic: dict, machine: dict) -> int | None:
    """The first step where the symbolic strategy re-entered a state the explicit machine does not hold, or None."""
    for a, b in zip(symbolic["steps"], machine["steps"]):
        if a["reentry"] and a["reentry"]["state"] is not None and b["reentry"] and b["reentry"]["state"] is None:
            return a["step"]
    return None


def test_a_run_from_the_ctrl_file_replays_exactly_after_other_runs_on_the_worker(job, tmp_path):
    """State numbers included: the worker's strategy starts each run afresh, as `simulate --controller` does."""
    context = WorkerContext.load(job)
    for run in range(3):
        context.trace(run)
    record = context.run(3)
    original = context.trace(3)
    controller_file = tmp_path / job.controller.file_name
    controller_file.write_text(job.controller.text())
    scenario = tmp_path / "run.yaml"
    scenario.write_text(replay_scenario(job, record, "semplan simulate ..."))
    roadmap = Roadmap.build(job.floorplan, samples=job.samples, k=12, seed=job.seed)
    replayed = simulate(load_controller(str(controller_file), job.spec), job.floorplan, roadmap,
                        load_scenario(str(scenario)), seed=job.seed, max_steps=job.steps, sync=job.sync)
    assert replayed.to_json() == original.to_json()
    assert len({s.controller_state for s in original.steps}) > 3


def test_the_symbolic_controller_is_the_same_document_whatever_the_solve(beer, house):
    """dd numbers nodes by address; the shipped document (and the key --resume trusts) must not depend on it."""
    first, second = (campaign_controller(beer) for _ in range(2))
    assert first.document == second.document
    nodes = [k for k in first.document["bdd"] if k.isdigit()]
    assert nodes[0] == "2" and nodes[-1] == str(len(nodes) + 1)  # 1 and -1 are dd's constants
    assert canonical(first.document) == first.document
    # one writer: the worst-runs folder's controller.ctrl holds the bytes `synth -o` writes
    assert first.text() == controller_text(synthesize(beer, counterstrategy=False).strategy)
    faults = load_faults(HOUSEHOLD)
    keys = {CampaignJob.create(beer, c, house, faults, seed=0, steps=60, sync="on-completion", samples=2000).key
            for c in (first, second)}
    assert len(keys) == 1


def test_without_steps_a_run_gets_three_times_what_a_run_without_faults_needs(beer, house):
    controller = campaign_controller(beer)
    roadmap = Roadmap.build(house, samples=SAMPLES, k=12, seed=3)
    needed = fault_free_steps(controller.load(beer), house, roadmap, seed=3, sync="on-completion")
    assert needed is not None and 1 < needed < DEFAULT_MAX_STEPS
    job = prepare(beer, controller, house, load_faults(HOUSEHOLD), seed=3, steps=None, sync="on-completion", samples=SAMPLES)
    assert job.steps == max(DEFAULT_MAX_STEPS, STEPS_PER_FAULT_FREE_STEP * needed)
    assert job.steps_choice.fault_free == needed and f"the {needed} a run without faults" in job.steps_choice.explain()
    given = prepare(beer, controller, house, load_faults(HOUSEHOLD), seed=3, steps=25, sync="on-completion", samples=SAMPLES)
    assert given.steps == 25 and "(--steps)" in given.steps_choice.explain()


def test_the_office_campaign_runs_end_to_end_with_the_symbolic_controller_and_its_worst_run_replays(tmp_path):
    out, worst = tmp_path / "office.jsonl", tmp_path / "worst"
    report = tmp_path / "office.html"
    args = ["campaign", OFFICE, "--faults", OFFICE_FAULTS, "--runs", "4", "--workers", "1", "--samples", "1000",
            "--out", str(out), "--worst", "1", "--worst-dir", str(worst), "--report", str(report), "--json"]
    result = CliRunner().invoke(main, args)
    assert result.exit_code in (0, 1), result.output
    data = json.loads(result.output)
    assert data["controller"]["form"] == "symbolic" and data["controller"]["bdd_nodes"] > 100
    steps = data["steps"]
    assert not steps["given"] and steps["fault_free_steps"] >= DEFAULT_MAX_STEPS // STEPS_PER_FAULT_FREE_STEP
    assert data["campaign"]["steps"] == STEPS_PER_FAULT_FREE_STEP * steps["fault_free_steps"]
    assert f"{STEPS_PER_FAULT_FREE_STEP} times the {steps['fault_free_steps']} a run without faults needs" in report.read_text()
    summary = data["summary"]
    assert summary["runs"] == 4 and summary["counted"] + summary["excused"] == 4
    assert (worst / "controller.ctrl").exists() and not (worst / "controller.json").exists()
    [(run, path)] = data["worst_files"].items()
    replay = next(line for line in Path(path).read_text().splitlines() if line.startswith("# replay: "))
    assert "--controller " + str(worst / "controller.ctrl") in replay
    command = replay.removeprefix("# replay: semplan ").split() + ["--json"]
    replayed = json.loads(CliRunner().invoke(main, command).output)["trace"]
    recorded = next(r for r in map(json.loads, out.read_text().splitlines()[1:]) if r["run"] == int(run))
    assert (replayed["stop"], len(replayed["steps"])) == (recorded["stop"], recorded["steps"])
    assert [g["times"] for g in replayed["outcome"]["goals"]] == recorded["goal_counts"]


def test_the_terminal_report_shows_goal_names_in_brackets():
    """`visit each of ...` goals are told apart by the room in brackets, which rich would read as markup."""
    from rich.console import Console

    from semplan.campaign.report import summary_tables
    from semplan.campaign.summary import summarize

    record = {"run": 0, "seed": 1, "stop": "max-steps", "task": "done", "steps": 3, "duration": 9.0, "goal_counts": [1, 1],
              "task_time": 8.0, "violations": [], "assumptions": [], "success": True, "excused": False}
    goals = [{"rule": f"visit each of office_1, office_8 [{room}]", "origin": None} for room in ("office_1", "office_8")]
    console = Console(record=True, width=200)
    console.print(summary_tables(summarize([record]), goals, {}))
    shown = console.export_text()
    assert "visit each of office_1, office_8 [office_1]" in shown and "[office_8]" in shown


def test_when_a_run_without_faults_never_does_the_task_the_runs_get_the_default_and_are_told(house, tmp_path):
    spec_path = tmp_path / "alarm.spec"
    spec_path.write_text(f'map "{ROOT}/maps/house.yaml"\nsensor alarm\nassume infinitely often alarm\n'
                         "infinitely often alarm\n")
    spec = compile_file(str(spec_path))
    job = prepare(spec, campaign_controller(spec), house, load_faults(HOUSEHOLD), seed=3, steps=None,
                  sync="on-completion", samples=SAMPLES)
    assert job.steps == DEFAULT_MAX_STEPS and job.steps_choice.fault_free is None
    assert "did not reach every goal" in job.steps_choice.explain() and "--steps" in job.steps_choice.explain()
