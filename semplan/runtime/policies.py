"""When the simulator samples the sensors: the synchronisation policies and the step limit.

Kept apart from the executor, which needs numpy and the planner, so that the
command line can list the choices without importing either.
"""

from __future__ import annotations

from dataclasses import dataclass

DEFAULT_MAX_STEPS = 60
#: controller steps of one simulated run at most: the trace keeps every step, and a campaign draws each run's
#: scenario step by step before it starts (10^7 steps took 90 s and 3 GB)
MAX_SIMULATED_STEPS = 10_000
#: how the goal pursued next is chosen (docs/simulation.md, "Which goal next"), the default first:
#: the cheapest order by roadmap travel, the listing order, or the GR(1) goal counter alone
GOAL_ORDERS = ("shortest", "listed", "counter")
#: seconds between two samplings under the periodic policy
SAMPLING_PERIOD = 1.0


@dataclass(frozen=True)
class SyncPolicy:
    name: str
    description: str
    #: cut a move short, sample and consult the controller, whenever A(x, y) changes on the way
    interrupt_on_region_change: bool = False
    #: cut a move short, sample and consult the controller, when a step has lasted this long (seconds)
    period: float | None = None


SYNC_POLICIES = {
    p.name: p
    for p in (
        SyncPolicy(
            "on-completion",
            "sample the sensors and consult the controller when the step's move and actions are complete",
        ),
        SyncPolicy(
            "on-region-change",
            "also stop, sample and consult the controller whenever the robot's region changes during a move",
            interrupt_on_region_change=True,
        ),
        SyncPolicy(
            "periodic",
            f"sample and consult the controller every {SAMPLING_PERIOD:g} s of simulated time, cutting moves short",
            period=SAMPLING_PERIOD,
        ),
    )
}
