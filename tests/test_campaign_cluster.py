"""Campaigns on a real Dask LocalCluster: nothing lost or counted twice when a worker dies, resume, determinism,
replay of a drawn run, and the command line against the cluster's scheduler address."""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.campaign.controller import campaign_controller
from semplan.campaign.driver import dask_client, prepare, replay_scenario, run_campaign
from semplan.campaign.faults import load_faults
from semplan.campaign.results import ResultStore
from semplan.campaign.runner import WorkerContext, plan_chunks, run_chunk
from semplan.cli import main
from semplan.execution import load_scenario, simulate
from semplan.motion.roadmap import Roadmap
from semplan.spec import compile_file

ROOT = Path(__file__).resolve().parents[1]
BEER = str(ROOT / "specs" / "beer.spec")
FAULTS = str(ROOT / "scenarios" / "faults-household.yaml")
RUNS, CHUNK, SAMPLES = 8, 2, 600


@pytest.fixture(scope="module")
def client():
    """Two worker processes, as the campaign command starts them."""
    with dask_client(None, 2) as client:
        yield client


@pytest.fixture(scope="module")
def job(house):
    spec = compile_file(BEER)
    return prepare(spec, campaign_controller(spec), house, load_faults(FAULTS), seed=3, steps=40,
                   sync="on-completion", samples=SAMPLES)


@pytest.fixture(scope="module")
def reference(job):
    """Every run computed here, in this process, one chunk after another."""
    return sorted((r for c in plan_chunks(RUNS, CHUNK) for r in run_chunk(job, c).records), key=lambda r: r["run"])


def by_run(records):
    return sorted(records, key=lambda r: r["run"])


def test_a_killed_worker_loses_no_run_and_counts_none_twice(client, job, reference, tmp_path):
    out = tmp_path / "r.jsonl"
    store = ResultStore({"key": job.key}, plan_chunks(RUNS, CHUNK), str(out))
    killed = []

    def kill_a_busy_worker(result):
        if killed:
            return
        busy = [address for address, keys in client.processing().items() if keys]
        if busy:
            pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    run = run_campaign(client, job, RUNS, CHUNK, store, on_chunk=kill_a_busy_worker)
    assert killed, "no worker was busy after the first chunk; the test did not kill anything"
    client.wait_for_workers(2, timeout=60)  # the nanny brought the worker back
    assert killed[0] not in client.run(os.getpid).values()
    assert by_run(store.records) == reference
    lines = [json.loads(line) for line in out.read_text().splitlines()[1:]]
    assert sorted(r["run"] for r in lines) == list(range(RUNS))  # each run once in the file
    assert by_run(lines) == reference
    assert run.computed == RUNS


def test_resume_runs_only_the_chunks_not_yet_in_the_file(client, job, reference, tmp_path):
    out = tmp_path / "r.jsonl"
    chunks = plan_chunks(RUNS, CHUNK)

    def interrupt(result):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt), ResultStore({"key": job.key}, chunks, str(out)) as interrupted:
        run_campaign(client, job, RUNS, CHUNK, interrupted, on_chunk=interrupt)
    store = ResultStore({"key": job.key}, chunks, str(out), resume=True)
    assert len(store.done) == 1
    run = run_campaign(client, job, RUNS, CHUNK, store)
    assert run.computed == RUNS - CHUNK
    assert by_run(store.records) == reference
    assert len(out.read_text().splitlines()) == 1 + RUNS


def test_same_seed_same_results_other_seed_other_results(client, job, reference, house):
    again = ResultStore({"key": job.key}, plan_chunks(RUNS, CHUNK))
    run_campaign(client, job, RUNS, CHUNK, again)
    assert by_run(again.records) == reference
    spec = compile_file(BEER)
    other = prepare(spec, campaign_controller(spec), house, load_faults(FAULTS), seed=4, steps=40,
                    sync="on-completion", samples=SAMPLES)
    store = ResultStore({"key": other.key}, plan_chunks(RUNS, CHUNK))
    run_campaign(client, other, RUNS, CHUNK, store)
    assert [r["seed"] for r in by_run(store.records)] != [r["seed"] for r in reference]


def replayed(job, record: dict, tmp_path):
    """The run of ``record`` written as its scenario file, replayed by simulate with the campaign's controller."""
    path = tmp_path / "run.yaml"
    path.write_text(replay_scenario(job, record, "semplan simulate ..."))
    controller = job.controller.load(job.spec)
    roadmap = Roadmap.build(job.floorplan, samples=job.samples, k=12, seed=job.seed)
    return simulate(controller, job.floorplan, roadmap, load_scenario(str(path)), seed=job.seed,
                    max_steps=job.steps, sync=job.sync)


def test_a_written_run_replays_exactly(job, reference, tmp_path):
    """The scenario file of a run, replayed by simulate with the campaign's controller, gives the same trace."""
    record = reference[1]
    context = WorkerContext.load(job)
    original = context.trace(record["run"])
    assert replayed(job, record, tmp_path).to_json() == original.to_json()
    assert len(original.steps) > 1 and (original.openings or original.person_moves)


def test_campaign_command_against_a_scheduler_address(client, tmp_path):
    address = client.scheduler.address
    out, report, worst = tmp_path / "r.jsonl", tmp_path / "r.html", tmp_path / "worst"
    args = ["campaign", BEER, "--faults", FAULTS, "--runs", "6", "--seed", "3", "--steps", "40", "--samples",
            str(SAMPLES), "--scheduler", address, "--out", str(out), "--report", str(report),
            "--worst", "2", "--worst-dir", str(worst), "--json"]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    summary = data["summary"]
    assert summary["runs"] == 6 and summary["counted"] + summary["excused"] == 6
    low, high = summary["confidence_95"]
    assert low <= (summary["success_rate"] or 0) <= high
    assert len(data["worst_files"]) == 2 and (worst / "controller.ctrl").exists()
    page = report.read_text()
    assert page.startswith("<!DOCTYPE html>") and page.count("<svg") >= 2 and "http" not in page.split("<svg")[0]
    # the worst run, replayed with the command in its header, ends as the campaign recorded
    first = next(iter(data["worst_files"].values()))
    replay = next(line for line in Path(first).read_text().splitlines() if line.startswith("# replay: "))
    command = replay.removeprefix("# replay: semplan ").split() + ["--json"]
    replayed = json.loads(CliRunner().invoke(main, command).output)["trace"]
    recorded = next(json.loads(line) for line in out.read_text().splitlines()[1:]
                    if json.loads(line)["run"] == int(next(iter(data["worst_files"]))))
    assert (replayed["stop"], len(replayed["steps"])) == (recorded["stop"], recorded["steps"])
    # the same command again refuses to replace the results; --resume finds nothing left to do
    again = CliRunner().invoke(main, args)
    assert again.exit_code == 2 and "already exists" in again.output
    resumed = CliRunner().invoke(main, args + ["--resume"])
    assert resumed.exit_code == 0 and json.loads(resumed.output)["timing"]["computed_runs"] == 0
    assert json.loads(resumed.output)["summary"] == summary
    table = CliRunner().invoke(main, [a for a in args if a != "--json"] + ["--resume"])
    assert table.exit_code == 0
    assert "how the runs ended" in table.output and "worst runs" in table.output
    assert f"({summary['successes']} of {summary['counted']} counted runs), 95 % confidence" in table.output


def test_a_bad_faults_file_is_an_input_error_with_its_position(tmp_path):
    faults = tmp_path / "f.yaml"
    faults.write_text("doors:\n  fridge_door: {close: 2}\n")
    result = CliRunner().invoke(main, ["campaign", BEER, "--faults", str(faults), "--runs", "3"])
    assert result.exit_code == 2
    assert f"{faults}:2:24: error: close of fridge_door is a probability" in result.output
    assert "Traceback" not in result.output


def test_a_file_of_the_user_in_the_worst_runs_folder_is_never_replaced(tmp_path):
    worst = tmp_path / "mine"
    worst.mkdir()
    (worst / "controller.ctrl").write_text("my notes\n")
    result = CliRunner().invoke(main, ["campaign", BEER, "--faults", FAULTS, "--runs", "3", "--worst-dir", str(worst)])
    assert result.exit_code == 2 and "refusing to replace" in result.output
    assert (worst / "controller.ctrl").read_text() == "my notes\n"


def test_a_vacuous_spec_is_refused_with_strict(tmp_path):
    spec = tmp_path / "vacuous.spec"
    spec.write_text(f'map "{ROOT}/maps/house.yaml"\nsensor has_beer\naction grab beer\n'
                    "assume always has_beer\nassume always not has_beer\ninfinitely often in kitchen\n")
    result = CliRunner().invoke(main, ["campaign", str(spec), "--faults", FAULTS, "--runs", "3", "--strict"])
    assert result.exit_code == 3 and "assumptions contradict each other" in result.output


def test_campaign_without_reentry_says_so_in_each_replay_line(client, tmp_path):
    """--no-reenter reaches the workers (a run blocked mid-move stays blocked) and the replay command keeps it."""
    worst = tmp_path / "worst"
    args = ["campaign", BEER, "--faults", FAULTS, "--runs", "16", "--seed", "3", "--steps", "60", "--samples", "600",
            "--scheduler", client.scheduler.address, "--worst", "16", "--worst-dir", str(worst), "--no-reenter", "--json"]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    summary = json.loads(result.output)["summary"]
    assert summary["stops"].get("blocked", 0) >= 2 and summary["runs_reentered"] == 0
    replays = [line for path in worst.glob("run-*.yaml") for line in path.read_text().splitlines() if line.startswith("# replay: ")]
    assert replays and all(line.endswith("--no-reenter") for line in replays)
