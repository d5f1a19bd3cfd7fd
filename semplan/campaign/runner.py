"""Runs of a campaign, in chunks, on Dask workers.

The driver solves once and ships a :class:`CampaignJob` (spec, symbolic
controller, floorplan, fault model) to every worker once; a worker builds the
roadmap and loads the controller into a BDD manager of its own the first
time it sees a job and keeps them for all later chunks. A chunk is a fixed
range of run indices with its own id, so a chunk that is computed twice (its worker died after finishing, Dask ran
it again) is recognised and written once.
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

from semplan.campaign.controller import ShippedController, start_run
from semplan.campaign.evaluate import evaluate_run
from semplan.campaign.faults import FaultModel
from semplan.campaign.generate import draw_scenario, run_seed
from semplan.errors import Diagnostic, SemplanError
from semplan.execution import simulate
from semplan.logic.gr1 import Clause, GR1Spec
from semplan.motion.roadmap import Roadmap
from semplan.runtime.trace import Trace
from semplan.synthesis.controller import Strategy
from semplan.world.model import Floorplan

if TYPE_CHECKING:
    from semplan.campaign.driver import StepsChoice

#: what the cost of a run is split into (CPU seconds, summed over the runs of a chunk): the controller's
#: steps, path planning, the rest of the executor (driving, the world, events, the run monitor), and
#: the campaign's own work (drawing the scenario, judging the run)
COST_PARTS = ("controller", "planning", "executor", "bookkeeping")
#: roadmap neighbours, as simulate uses them
ROADMAP_K = 12
#: path queries a worker remembers before it starts over
MEMO_LIMIT = 20_000


@dataclass(frozen=True)
class CampaignJob:
    """Everything a worker needs; shipped once per worker, identified by ``key``."""

    spec: GR1Spec
    controller: ShippedController
    floorplan: Floorplan
    faults: FaultModel
    seed: int
    steps: int
    sync: str
    samples: int
    key: str = ""
    #: re-enter the strategy after a failed move (docs/simulation.md); part of the key
    reenter: bool = True
    #: how the goal pursued next is chosen (docs/simulation.md, "Which goal next"); part of the key
    goal_order: str = "shortest"
    #: how ``steps`` was chosen, for the output; not part of the key
    steps_choice: StepsChoice | None = None
    #: the event that counts as success (``--success-when``) instead of the task being done; see judged_by
    success_when: Clause | None = None

    @classmethod
    def create(cls, spec, controller: ShippedController, floorplan, faults, *, seed, steps, sync, samples,
               reenter: bool = True, goal_order: str = "shortest") -> "CampaignJob":
        identity = json.dumps(
            {"controller": controller.document, "map": floorplan.path, "map_text": _text_of(floorplan.path), "faults": faults.text, "seed": seed, "steps": steps,
             "sync": sync, "samples": samples, **({} if reenter else {"reenter": False}), "goal_order": goal_order},
            sort_keys=True, default=str,
        )
        key = hashlib.sha256(identity.encode()).hexdigest()[:16]
        return cls(spec, controller, floorplan, faults, seed, steps, sync, samples, key, reenter, goal_order)


    def judged_by(self, event: Clause | None) -> "CampaignJob":
        """This job with ``event`` as its success; the key changes with it, as the runs' records do."""
        if event is None:
            return self
        key = hashlib.sha256(f"{self.key}\0success-when\0{event.text}".encode()).hexdigest()[:16]
        return replace(self, success_when=event, key=key)


def _text_of(path: str) -> str:
    """The map's text, so a campaign resumed after the map changed is not taken for the same one."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except OSError:
        return ""


@dataclass(frozen=True)
class Chunk:
    id: int
    start: int
    stop: int

    @property
    def runs(self) -> range:
        return range(self.start, self.stop)


def plan_chunks(runs: int, size: int) -> list[Chunk]:
    return [Chunk(i, start, min(start + size, runs)) for i, start in enumerate(range(0, runs, size))]


@dataclass
class ChunkResult:
    chunk: Chunk
    records: list[dict]
    #: seconds per part of COST_PARTS, summed over the chunk's runs
    costs: dict[str, float]
    #: seconds the worker spent loading the job (roadmap, controller) before this chunk; 0 when cached
    setup: float = 0.0


class _Measured:
    """Forwards every method call to ``inner`` and adds the time it took to ``costs[part]``.

    With ``memo``, calls with hashable arguments are answered from a table:
    the roadmap is fixed for the whole campaign, and the robot asks the same
    questions over and over (from the same arrival points, with the same
    doors closed), so most path queries of a run were already answered in an
    earlier one. A planner a call returns (the roadmap cut down to some
    regions) is measured and remembered the same way, under the call's key.
    """

    def __init__(self, inner, costs: dict[str, float], part: str, memo: dict | None = None, prefix: tuple = ()):
        self._inner, self._costs, self._part, self._memo, self._prefix = inner, costs, part, memo, prefix

    def __getattr__(self, name: str):
        attribute = getattr(self._inner, name)
        if not callable(attribute):
            return attribute

        def measured(*args, **kwargs):
            started = time.thread_time()
            try:
                if self._memo is None:
                    return attribute(*args, **kwargs)
                try:
                    key = self._prefix + ((name, _frozen(args), _frozen(tuple(sorted(kwargs.items())))),)
                    hash(key)
                except TypeError:
                    return attribute(*args, **kwargs)
                if key not in self._memo:
                    if len(self._memo) >= MEMO_LIMIT:
                        self._memo.clear()
                    answer = attribute(*args, **kwargs)
                    if isinstance(answer, type(self._inner)):
                        answer = _Measured(answer, self._costs, self._part, self._memo, key)
                    self._memo[key] = answer
                return self._memo[key]
            finally:
                self._costs[self._part] += time.thread_time() - started

        return measured


def _frozen(value):
    """Points and door sets as hashable keys (a pose may come as a list or a numpy array)."""
    if isinstance(value, (tuple, list)):
        return tuple(_frozen(v) for v in value)
    if isinstance(value, (set, frozenset)):
        return frozenset(value)
    if hasattr(value, "tolist"):
        return _frozen(value.tolist())
    return value


@dataclass
class WorkerContext:
    """What a worker keeps between chunks of one job."""

    job: CampaignJob
    controller: Strategy
    roadmap: Roadmap
    #: path queries answered so far (see _Measured)
    paths: dict = field(default_factory=dict)
    costs: dict[str, float] = field(default_factory=lambda: dict.fromkeys(COST_PARTS, 0.0))

    @classmethod
    def load(cls, job: CampaignJob) -> "WorkerContext":
        controller = job.controller.load(job.spec)
        roadmap = Roadmap.build(job.floorplan, samples=job.samples, k=ROADMAP_K, seed=job.seed)
        return cls(job, controller, roadmap)

    def trace(self, index: int) -> Trace:
        """Run ``index``: draw its scenario and simulate it (the costs are added to ``costs``)."""
        job, costs = self.job, self.costs
        started = time.thread_time()
        scenario = draw_scenario(job.faults, job.floorplan, run_seed(job.seed, index), job.steps)
        drawn = time.thread_time()
        start_run(self.controller)
        before = costs["controller"] + costs["planning"]
        trace = simulate(
            _Measured(self.controller, costs, "controller"), job.floorplan,
            _Measured(self.roadmap, costs, "planning", self.paths), scenario, seed=job.seed, max_steps=job.steps, sync=job.sync,
            reenter=job.reenter, goal_order=job.goal_order,
        )
        costs["bookkeeping"] += drawn - started
        costs["executor"] += (time.thread_time() - drawn) - (costs["controller"] + costs["planning"] - before)
        return trace

    def run(self, index: int) -> dict:
        """The record of run ``index``: its seed and the verdict on its trace."""
        trace = self.trace(index)
        started = time.thread_time()
        record = {"run": index, "seed": run_seed(self.job.seed, index),
                  **evaluate_run(self.job.spec, trace, self.job.success_when).to_json()}
        self.costs["bookkeeping"] += time.thread_time() - started
        return record


#: worker process -> the contexts of the jobs it has seen (a worker serves one campaign at a time, rarely more)
_CONTEXTS: dict[str, WorkerContext] = {}


def run_chunk(job: CampaignJob, chunk: Chunk) -> ChunkResult:
    """The task a worker runs: every run of ``chunk``, with the job's roadmap built at most once here."""
    setup = 0.0
    context = _CONTEXTS.get(job.key)
    if context is None:
        started = time.thread_time()
        _CONTEXTS.clear()
        context = _CONTEXTS[job.key] = WorkerContext.load(job)
        setup = time.thread_time() - started
    context.costs = dict.fromkeys(COST_PARTS, 0.0)
    records = [{"chunk": chunk.id, **context.run(index)} for index in chunk.runs]
    return ChunkResult(chunk, records, dict(context.costs), setup)


def run_chunks(
    client, job: CampaignJob, chunks: Iterable[Chunk], on_result: Callable[[ChunkResult], None], retries: int = 2
) -> None:
    """Submit every chunk to the cluster and hand each result to ``on_result`` as it finishes.

    A chunk whose worker dies is rescheduled by the Dask scheduler (up to its
    ``allowed-failures``); a chunk that raises is retried ``retries`` times.
    """
    from distributed import KilledWorker, as_completed

    chunks = list(chunks)
    if not chunks:
        return
    shipped = client.scatter(job, broadcast=True, hash=False)
    futures = [
        client.submit(run_chunk, shipped, chunk, key=f"semplan-campaign-{job.key}-chunk-{chunk.id}", retries=retries)
        for chunk in chunks
    ]
    try:
        for future in as_completed(futures):
            try:
                result = future.result()
            except KilledWorker as exc:
                raise SemplanError(Diagnostic(
                    f"a chunk of runs took down every worker that tried it ({exc})",
                    hint="the finished chunks are kept in --out; --resume continues after the cause is fixed",
                )) from None
            on_result(result)
            future.release()
    finally:
        client.cancel(futures)
