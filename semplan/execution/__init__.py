"""Execution: the simulated house, one robot of the runtime (see docs/simulation.md).

``simulate(strategy, floorplan, planner, scenario, seed=, max_steps=, sync=)``
runs the runtime (semplan.runtime) on the house's ``SimRobot`` and returns its
trace; action primitives are looked up by verb in a registry that
:func:`register_primitive` extends (an :class:`Outcome` is the runtime's).

The names below are imported on first use, so that ``semplan.execution.verbs``
(all ``check syntax`` needs to know the built-in verbs) does not pull in the planner.
"""

from semplan.lazy import lazy_exports

_HOME = {
    "check_runnable": "executor",
    "simulate": "executor",
    "Outcome": "primitives",
    "known_verbs": "primitives",
    "primitive": "primitives",
    "register_primitive": "primitives",
    "Scenario": "scenario",
    "check_scenario": "scenario",
    "load_scenario": "scenario",
    "parse_scenario": "scenario",
    "SimWorld": "world",
}

__all__ = sorted(_HOME)

__getattr__ = lazy_exports(__name__, _HOME)
