"""Execution: run a controller in a simulated house (see docs/simulation.md).

``simulate(strategy, floorplan, planner, scenario, seed=, max_steps=, sync=)``
returns a :class:`Trace`; action primitives are looked up by verb in a registry
that :func:`register_primitive` extends.
"""

from semplan.execution.executor import SYNC_POLICIES, check_runnable, simulate, violated_assumptions
from semplan.execution.primitives import Outcome, known_verbs, primitive, register_primitive
from semplan.execution.scenario import Scenario, check_scenario, load_scenario, parse_scenario
from semplan.execution.trace import StepRecord, Trace
from semplan.execution.world import SimWorld

__all__ = [
    "SYNC_POLICIES",
    "Outcome",
    "Scenario",
    "SimWorld",
    "StepRecord",
    "Trace",
    "check_runnable",
    "check_scenario",
    "known_verbs",
    "load_scenario",
    "parse_scenario",
    "primitive",
    "register_primitive",
    "simulate",
    "violated_assumptions",
]
