"""Execution: run a controller in a simulated house (see docs/simulation.md).

``simulate(strategy, floorplan, planner, scenario, seed=, max_steps=, sync=)``
returns a :class:`Trace`; action primitives are looked up by verb in a registry
that :func:`register_primitive` extends.

The names below are imported on first use, so that ``semplan.execution.policies``
(all the command line needs to list its options) does not pull in the planner.
"""

from semplan.lazy import lazy_exports

_HOME = {
    "SYNC_POLICIES": "policies",
    "check_runnable": "executor",
    "simulate": "executor",
    "violated_assumptions": "executor",
    "Outcome": "primitives",
    "known_verbs": "primitives",
    "primitive": "primitives",
    "register_primitive": "primitives",
    "Scenario": "scenario",
    "check_scenario": "scenario",
    "load_scenario": "scenario",
    "parse_scenario": "scenario",
    "StepRecord": "trace",
    "Trace": "trace",
    "SimWorld": "world",
}

__all__ = sorted(_HOME)

__getattr__ = lazy_exports(__name__, _HOME)
