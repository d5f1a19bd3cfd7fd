"""A whole campaign on the driver's side: prepare once, run the chunks on a cluster, keep the results.

``prepare`` checks every input before a worker starts (the fault model against
the map and the spec, the first drawn scenario against the executor's rules,
the goals against the roadmap), so a mistake is reported at its file and
line, not as a failed task.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass

from semplan.campaign.faults import FaultModel, check_faults
from semplan.campaign.generate import draw_scenario, run_seed, scenario_data, scenario_yaml
from semplan.campaign.results import ResultStore
from semplan.campaign.runner import COST_PARTS, ROADMAP_K, CampaignJob, ChunkResult, plan_chunks, run_chunks
from semplan.errors import Diagnostic, SemplanError
from semplan.execution import check_runnable, check_scenario
from semplan.motion.roadmap import Roadmap
from semplan.synthesis.controller import ExplicitController
from semplan.world.model import Floorplan

#: an explicit controller larger than this is not extracted (the campaign would not fit the workers' memory)
MAX_CONTROLLER_STATES = 200_000


def default_chunk_size(runs: int) -> int:
    """Chunks of about a second or two of work, never fewer than 16 of them (a lost chunk costs little)."""
    return max(1, min(50, runs // 16))


def explicit_controller(spec) -> ExplicitController | None:
    """Solve once; the explicit controller that every worker gets, or None when the spec is unrealizable."""
    from semplan.synthesis.explicit import TooManyStates, extract_explicit
    from semplan.synthesis.solver import synthesize

    result = synthesize(spec, counterstrategy=False)
    if not result.realizable:
        return None
    try:
        return extract_explicit(result.strategy, max_states=MAX_CONTROLLER_STATES)
    except TooManyStates as exc:
        raise SemplanError(Diagnostic(f"{exc}: too large to ship to the workers",
                                      hint="leave out what the task does not need (docs/campaigns.md)")) from None


def prepare(spec, controller: ExplicitController, floorplan: Floorplan, faults: FaultModel, *,
            seed: int, steps: int, sync: str, samples: int) -> CampaignJob:
    check_faults(faults, spec, floorplan)
    check_scenario(draw_scenario(faults, floorplan, run_seed(seed, 0), steps), spec, floorplan)
    check_runnable(spec, floorplan, Roadmap.build(floorplan, samples=samples, k=ROADMAP_K, seed=seed))
    return CampaignJob.create(spec, controller, floorplan, faults, seed=seed, steps=steps, sync=sync, samples=samples)


@contextmanager
def dask_client(scheduler: str | None, workers: int | None):
    """A client of the cluster at ``scheduler``, or of a local cluster of ``workers`` processes (default: the cores)."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise SemplanError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
        with client:
            yield client
        return
    # the scheduler's HTTP server (health, metrics) always listens: on a free port, not on 8787, which
    # another local cluster may hold
    cluster = LocalCluster(
        n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
        dashboard_address=":0", silence_logs=logging.ERROR,
    )
    with cluster, Client(cluster) as client:
        yield client


@dataclass
class CampaignRun:
    store: ResultStore
    wall_seconds: float
    #: runs computed in this invocation (not read back by --resume), and their cost split
    computed: int
    costs: dict[str, float]
    setup_seconds: float


def run_campaign(client, job: CampaignJob, runs: int, chunk_size: int, store: ResultStore,
                 on_chunk: Callable[[ChunkResult], None] | None = None) -> CampaignRun:
    """Run every chunk ``store`` does not hold yet; each finished chunk is stored before the next is taken."""
    costs = dict.fromkeys(COST_PARTS, 0.0)
    tally = {"computed": 0, "setup": 0.0}

    def keep(result: ChunkResult) -> None:
        if store.add(result.chunk, result.records):
            tally["computed"] += len(result.records)
            for part, seconds in result.costs.items():
                costs[part] += seconds
        tally["setup"] += result.setup
        if on_chunk is not None:
            on_chunk(result)

    started = time.perf_counter()
    run_chunks(client, job, [c for c in plan_chunks(runs, chunk_size) if c.id not in store.done], keep)
    return CampaignRun(store, time.perf_counter() - started, tally["computed"], costs, tally["setup"])


def replay_scenario(job: CampaignJob, record: dict, replay: str) -> str:
    """The scenario file of one run, with the command that replays it in its header."""
    header = (
        f"run {record['run']} of a semplan campaign (run seed {record['seed']}): {record['stop']},"
        f" task {'never done' if record['task_time'] is None else 'done at %.1f s' % record['task_time']}\n"
        f"replay: {replay}"
    )
    return scenario_yaml(scenario_data(job.faults, job.floorplan, record["seed"], job.steps), header)
