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
from dataclasses import dataclass, replace

from semplan.campaign.controller import ShippedController
from semplan.campaign.faults import FaultModel, check_faults
from semplan.campaign.generate import draw_scenario, run_seed, scenario_data, scenario_yaml
from semplan.campaign.results import ResultStore
from semplan.campaign.runner import COST_PARTS, ROADMAP_K, CampaignJob, ChunkResult, plan_chunks, run_chunks
from semplan.errors import Diagnostic, SemplanError
from semplan.execution import check_runnable, check_scenario, simulate
from semplan.motion.roadmap import Roadmap
from semplan.runtime.policies import DEFAULT_MAX_STEPS
from semplan.synthesis.controller import Strategy
from semplan.world.model import Floorplan

#: without --steps, a run gets this many times the steps a run without faults needs to do the task
STEPS_PER_FAULT_FREE_STEP = 3
#: the longest fault-free run tried when choosing the steps
FAULT_FREE_LIMIT = 1000
#: seconds a --scheduler has to answer and to offer a worker
SCHEDULER_TIMEOUT = 10.0
#: where every server of a local cluster listens (scheduler, workers, nannies, the dashboard): nobody else may reach them
LOOPBACK = "127.0.0.1"


def default_chunk_size(runs: int) -> int:
    """Chunks of about a second or two of work, never fewer than 16 of them (a lost chunk costs little)."""
    return max(1, min(50, runs // 16))


@dataclass(frozen=True)
class StepsChoice:
    """How many controller steps a run gets, and why (said in the output)."""

    steps: int
    #: the steps after which a run without faults had reached every goal once, or None (not within the limit)
    fault_free: int | None
    given: bool

    def explain(self) -> str:
        if self.given:
            return f"{self.steps} steps per run (--steps)"
        if self.fault_free is None:
            return (f"{self.steps} steps per run (the default): a run without faults did not reach every goal"
                    f" (within {FAULT_FREE_LIMIT} steps, or it stopped early); give --steps")
        return (f"{self.steps} steps per run: {STEPS_PER_FAULT_FREE_STEP} times the {self.fault_free} a run without"
                f" faults needs to reach every goal (at least {DEFAULT_MAX_STEPS}; --steps to choose)")

    def to_json(self) -> dict:
        return {"steps": self.steps, "fault_free_steps": self.fault_free, "given": self.given, "why": self.explain()}


def fault_free_steps(strategy: Strategy, floorplan: Floorplan, roadmap: Roadmap, *, seed: int, sync: str,
                     goal_order: str = "shortest") -> int | None:
    """The step at which a run without faults has reached every goal once, or None within FAULT_FREE_LIMIT.

    The runs are tried with ever more steps (the runtime does not stop when
    the task is done: goals are "infinitely often"), so the cost is at most
    about twice that of the run needed.
    """
    limit = DEFAULT_MAX_STEPS
    while True:
        outcome = simulate(strategy, floorplan, roadmap, seed=seed, max_steps=limit, sync=sync,
                           goal_order=goal_order).outcome
        firsts = [g.first_step for g in outcome.goals] if outcome else []
        if firsts and all(f is not None for f in firsts):
            return max(firsts)
        if limit >= FAULT_FREE_LIMIT or (outcome and outcome.task != "not-done"):
            return None
        limit = min(FAULT_FREE_LIMIT, 4 * limit)


def prepare(spec, controller: ShippedController, floorplan: Floorplan, faults: FaultModel, *,
            seed: int, steps: int | None, sync: str, samples: int, reenter: bool = True,
            goal_order: str = "shortest") -> CampaignJob:
    """The job every worker gets, after checking every input; ``steps`` None: chosen from a run without faults."""
    check_faults(faults, spec, floorplan)
    roadmap = Roadmap.build(floorplan, samples=samples, k=ROADMAP_K, seed=seed)
    check_runnable(spec, floorplan, roadmap)
    if steps is None:
        fault_free = fault_free_steps(controller.load(spec), floorplan, roadmap, seed=seed, sync=sync,
                                      goal_order=goal_order)
        chosen = StepsChoice(DEFAULT_MAX_STEPS if fault_free is None
                             else max(DEFAULT_MAX_STEPS, STEPS_PER_FAULT_FREE_STEP * fault_free), fault_free, False)
    else:
        chosen = StepsChoice(steps, None, True)
    check_scenario(draw_scenario(faults, floorplan, run_seed(seed, 0), chosen.steps), spec, floorplan)
    job = CampaignJob.create(spec, controller, floorplan, faults, seed=seed, steps=chosen.steps, sync=sync, samples=samples,
                             reenter=reenter, goal_order=goal_order)
    return replace(job, steps_choice=chosen)


@contextmanager
def dask_client(scheduler: str | None, workers: int | None, timeout: float | None = None):
    """A client of the cluster at ``scheduler``, or of a local cluster of ``workers`` processes (default: the cores).

    ``scheduler`` must answer and have a worker within ``timeout`` seconds (default SCHEDULER_TIMEOUT), else
    the cause is an input error: a campaign never waits on a cluster that cannot run it.
    """
    from distributed import Client, LocalCluster

    if scheduler:
        timeout = timeout or SCHEDULER_TIMEOUT
        security = _answering_scheduler(scheduler, timeout)
        try:
            client = Client(scheduler, timeout=timeout, security=security)
        except (OSError, TimeoutError) as exc:
            raise SemplanError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
        with client:
            try:
                client.wait_for_workers(1, timeout=timeout)
            except TimeoutError:
                raise SemplanError(Diagnostic(
                    f"the Dask scheduler at {scheduler} has no workers (none joined within {timeout:g} s)",
                    hint=f"start one with 'dask worker {scheduler}', or leave out --scheduler to run on this machine",
                )) from None
            yield client
        return
    # the scheduler's HTTP server (dashboard, health, metrics) always starts and has no authentication:
    # on loopback only, and on a free port, not on 8787, which another local cluster may hold
    cluster = LocalCluster(
        n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True, host=LOOPBACK,
        dashboard_address=f"{LOOPBACK}:0", silence_logs=logging.ERROR,
    )
    with cluster, Client(cluster) as client:
        yield client


def _answering_scheduler(address: str, timeout: float):
    """The Dask security settings for ``address``, once a Dask server has spoken there; else why not, at once.

    Dask's own client retries a refused connection until its timeout and then
    says only "timed out", and waits for ever on a port that accepts and stays
    silent; a Dask server sends its handshake first, so one byte within
    ``timeout`` tells a scheduler from anything else.
    """
    import socket

    from distributed.comm import parse_address, parse_host_port
    from distributed.comm.registry import get_backend
    from distributed.security import Security

    try:
        scheme, location = parse_address(address)
        get_backend(scheme)
        host, port = parse_host_port(location) if scheme in ("tcp", "tls") else (None, None)
    except ValueError as exc:
        raise SemplanError(Diagnostic(f"--scheduler {address}: {exc}", hint="e.g. tcp://host:8786")) from None
    security = Security()
    if host is None:  # another transport (ws, ucx): Dask's own client and timeout
        return security
    context = security.get_connection_args("client").get("ssl_context") if scheme == "tls" else None
    if scheme == "tls" and context is None:
        raise SemplanError(Diagnostic(
            f"--scheduler {address}: a tls:// scheduler needs Dask's TLS settings, and none are configured",
            hint="set distributed.comm.tls.ca-file, .client.cert and .client.key in the Dask configuration",
        ))
    try:
        with socket.create_connection((host, port), timeout=timeout) as raw:
            with (context.wrap_socket(raw, server_hostname=host) if context else raw) as connection:
                if not connection.recv(1):
                    raise SemplanError(f"the server at {address} closed the connection without a word: not a Dask scheduler")
    except TimeoutError:
        raise SemplanError(Diagnostic(
            f"the server at {address} did not answer within {timeout:g} s: something accepts connections there,"
            " but it does not speak as a Dask scheduler", hint="check the host and the port of --scheduler",
        )) from None
    except OSError as exc:
        raise SemplanError(f"cannot reach the Dask scheduler at {address}: {exc.strerror or exc}") from None
    return security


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
