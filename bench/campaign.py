"""Benchmark of fault campaigns: runs per second, the speed-up from one to two workers, the cost of a run.

For each task (the beer errand on maps/house.yaml, the same errand on the
larger bench/maps/big-house.yaml, and the deliveries of
specs/office-delivery.spec on the 20 rooms of maps/office.yaml) the campaign
is solved once, then

* run in this process, one run after another, to split the CPU time of a run
  into the controller's steps, path planning, the rest of the executor (of
  which driving along the paths and the run monitor are measured apart), and
  the campaign's bookkeeping (drawing the scenario, judging the run); the
  growth of the process's memory over those runs is printed with them;
* where the explicit machine fits (at most 200,000 states), the same runs
  again with the explicit machine instead of the shipped symbolic strategy,
  for the controller's cost per step of the two forms;
* run on a LocalCluster of 1 and of 2 worker processes, wall clock, to give
  runs per second and the speed-up.

The machine may be shared: the CPU-time split is not inflated by other work,
the wall-clock rows are, so the load average is printed with them, and the
projection of 10,000 runs is given both from the measured rate and from the
CPU time (as if the workers had the cores to themselves).

Each task runs the steps the campaign command would choose (three times
what a run without faults needs to reach every goal, at least 60).

    python bench/campaign.py [--runs 300] [--tasks beer big-house office]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

from semplan.campaign.controller import campaign_controller
from semplan.campaign.driver import dask_client, default_chunk_size, prepare, run_campaign
from semplan.campaign.faults import load_faults
from semplan.campaign.results import ResultStore
from semplan.campaign.runner import COST_PARTS, WorkerContext, plan_chunks
from semplan.execution.context import ActionContext
from semplan.runtime.monitor import check_trace
from semplan.spec import compile_file
from semplan.synthesis.explicit import TooManyStates, extract_explicit
from semplan.synthesis.solver import synthesize
from semplan.world.loader import load_floorplan

REPO = Path(__file__).resolve().parent.parent
TASKS = {
    "beer": (REPO / "specs" / "beer.spec", REPO / "scenarios" / "faults-household.yaml"),
    "big-house": (REPO / "bench" / "big-house.spec", REPO / "bench" / "faults-big-house.yaml"),
    # the beer task with held-up actions and late sensor reports
    "beer-slow": (REPO / "specs" / "beer.spec", REPO / "scenarios" / "faults-household-slow.yaml"),
    "office": (REPO / "specs" / "office-delivery.spec", REPO / "scenarios" / "faults-office.yaml"),
}
#: explicit machines larger than this are not extracted for the comparison
EXPLICIT_CAP = 200_000
TARGET = "targets: 10,000 beer runs in under 10 minutes; speed-up 1 -> 2 workers >= 1.7x"


def make_job(task: str, seed: int = 0):
    spec_path, faults_path = TASKS[task]
    spec = compile_file(str(spec_path))
    floorplan = load_floorplan(spec.metadata["map"])
    return prepare(spec, campaign_controller(spec), floorplan, load_faults(str(faults_path)), seed=seed, steps=None,
                   sync="on-completion", samples=2000)


def explicit_context(job) -> WorkerContext | None:
    """A worker's context with the explicit machine instead of the symbolic strategy, or None when it does not fit."""
    try:
        machine = extract_explicit(synthesize(job.spec, counterstrategy=False).strategy, max_states=EXPLICIT_CAP)
    except TooManyStates:
        return None
    return WorkerContext(job, machine, WorkerContext.load(job).roadmap)


def resident_mb() -> float:
    with open("/proc/self/statm", encoding="ascii") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def cost_split(context: WorkerContext, runs: int) -> dict[str, float]:
    """CPU milliseconds per run, by part.

    Two shares of the executor are measured apart here, for this table only:
    driving along the paths (ActionContext.follow, timed by a wrapper) and the
    run monitor (every trace checked again, which costs what the monitor cost
    while the run went on).
    """
    driving = [0.0]
    follow = ActionContext.follow

    def timed_follow(self, *args, **kwargs):
        started = time.process_time()
        try:
            return follow(self, *args, **kwargs)
        finally:
            driving[0] += time.process_time() - started

    context.trace(0)  # warm the caches of the first run out of the figures
    context.costs = dict.fromkeys(COST_PARTS, 0.0)
    ActionContext.follow = timed_follow
    memory = resident_mb()
    steps = 0
    monitor = 0.0
    try:
        for index in range(runs):
            trace = context.trace(index)
            steps += len(trace.steps)
            started = time.process_time()
            check_trace(context.job.spec, trace)
            monitor += time.process_time() - started
    finally:
        ActionContext.follow = follow
    split = {part: 1000 * seconds / runs for part, seconds in context.costs.items()}
    split["driving"] = 1000 * driving[0] / runs
    split["monitor"] = 1000 * monitor / runs
    split["step_us"] = 1e6 * context.costs["controller"] / steps
    split["memory"] = resident_mb() - memory
    return split


def cluster_rate(job, runs: int, workers: int) -> tuple[float, float]:
    """(runs per second, seconds) of a campaign of ``runs`` on a fresh LocalCluster of ``workers`` processes."""
    chunk = default_chunk_size(runs)
    with dask_client(None, workers) as client:
        run = run_campaign(client, job, runs, chunk, ResultStore({"key": job.key}, plan_chunks(runs, chunk)))
    return runs / run.wall_seconds, run.wall_seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=300, help="runs per measurement")
    parser.add_argument("--tasks", nargs="+", default=list(TASKS), choices=list(TASKS))
    args = parser.parse_args()
    console = Console()
    speed = Table(title=f"campaign throughput, {args.runs} runs per row (wall clock; load average at start)")
    for column in ("task", "load", "1 worker\nruns/s", "2 workers\nruns/s", "speed-up", "10,000 runs\nmeasured",
                   "10,000 runs\nfrom CPU time"):
        speed.add_column(column, justify="right")
    costs = Table(title="CPU ms per run, by part (one process, no other work counted)")
    for column in ("task", "steps", *COST_PARTS, "executor:\ndriving", "executor:\nmonitor", "total",
                   "controller\nus/step", "memory\ngrowth MB"):
        costs.add_column(column, justify="right")
    for task in args.tasks:
        job = make_job(task)
        contexts = {"symbolic (shipped)": WorkerContext.load(job), "explicit machine": explicit_context(job)}
        for form, context in contexts.items():
            if context is None:
                costs.add_row(f"{task}, {form}", str(job.steps), *["-"] * (len(COST_PARTS) + 4),
                              f"more than {EXPLICIT_CAP:,} states")
                continue
            split = cost_split(context, args.runs)
            total = sum(split[p] for p in COST_PARTS)
            costs.add_row(f"{task}, {form}", str(job.steps), *(f"{split[p]:.1f}" for p in (*COST_PARTS, "driving", "monitor")),
                          f"{total:.1f}", f"{split['step_us']:.0f}", f"{split['memory']:+.1f}")
        load = os.getloadavg()[0]
        one, _ = cluster_rate(job, args.runs, 1)
        two, _ = cluster_rate(job, args.runs, 2)
        speed.add_row(task, f"{load:.1f}", f"{one:.1f}", f"{two:.1f}", f"{two / one:.2f}x",
                      f"{10_000 / two / 60:.1f} min", f"{10_000 * total / 1000 / 2 / 60:.1f} min")
    console.print(costs)
    console.print(speed)
    console.print(f"{os.cpu_count()} cores; {TARGET}")


if __name__ == "__main__":
    main()
