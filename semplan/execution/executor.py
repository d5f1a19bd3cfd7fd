"""Simulation: the runtime on the simulated house, and what it shares with every robot.

``simulate`` checks the spec and scenario against the map, then runs the
runtime (semplan.runtime.loop) on a ``SimRobot``. The synchronisation
policies, the runnability check and the evaluation of broken assumptions live
here because every run uses them (docs/simulation.md, docs/robots.md).
"""

from __future__ import annotations

from collections.abc import Mapping

from semplan.errors import Diagnostic, SemplanError
from semplan.execution.policies import DEFAULT_MAX_STEPS, GOAL_ORDERS, SYNC_POLICIES
from semplan.execution.primitives import known_verbs, primitive
from semplan.execution.scenario import Scenario, check_scenario
from semplan.execution.trace import Trace
from semplan.logic.expr import Compare, Value, evaluate, leaves
from semplan.logic.gr1 import Clause, EnumDomain, GR1Spec, action_variables, location_variable
from semplan.motion.path import Planner
from semplan.motion.regions import MoveGeometry
from semplan.motion.travel import TravelCost
from semplan.synthesis.controller import Strategy
from semplan.synthesis.scheduler import GoalScheduler
from semplan.world.model import Floorplan


def check_runnable(spec: GR1Spec, floorplan: Floorplan, planner: Planner) -> None:
    """Reject, before anything moves, a spec the world cannot carry out or a goal the robot cannot reach."""
    regions = set(floorplan.region_names)
    location = location_variable(spec)
    if location is not None:
        missing = [r for r in getattr(location.domain, "values", ()) if r not in regions]
        if missing:
            raise SemplanError(
                Diagnostic(f"the spec's region '{missing[0]}' is not in the map {floorplan.path}", location.origin)
            )
    for action in action_variables(spec):
        if primitive(action.verb) is None:
            raise SemplanError(
                Diagnostic(
                    f"no action primitive for the verb '{action.verb}' (action {action.name})",
                    action.origin,
                    hint=f"known verbs: {', '.join(known_verbs())}; add one with register_primitive",
                )
            )
    if location is None:
        return
    start = tuple(floorplan.robot.start)
    for clause in spec.sys_liveness:
        for leaf in leaves(clause.formula):
            if isinstance(leaf, Compare) and leaf.var == location.name and leaf.op == "==" and leaf.value in regions:
                if planner.plan_to_region(start, str(leaf.value), frozenset()) is None:
                    raise SemplanError(
                        Diagnostic(
                            f"goal region '{leaf.value}' cannot be reached from the robot's start {start}"
                            " even with every door open",
                            clause.origin,
                            hint="check the map's walls and furniture around that region",
                        )
                    )


def value_order(spec: GR1Spec) -> dict[str, dict[str, int]]:
    return {v.name: {x: i for i, x in enumerate(v.domain.values)} for v in spec.variables if isinstance(v.domain, EnumDomain)}


def violated_assumptions(
    spec: GR1Spec, clauses: tuple[Clause, ...], current: Mapping[str, Value], nxt: Mapping[str, Value] | None
) -> list[Clause]:
    """The clauses false for this (state, next inputs); clauses about unknown values are skipped."""
    order = value_order(spec)
    broken = []
    for clause in clauses:
        try:
            holds = evaluate(clause.formula, current, nxt, order)
        except (KeyError, ValueError):
            continue
        if not holds:
            broken.append(clause)
    return broken


def describe_clause(clause: Clause) -> dict:
    return {"text": clause.text, "origin": str(clause.origin) if clause.origin else None}


def scheduled(strategy: Strategy, goal_order: str, floorplan: Floorplan | None, planner: Planner | None,
              geometry: MoveGeometry | None = None) -> Strategy:
    """``strategy`` with its goals served as ``goal_order`` says, for one run (``geometry``: the house's, to share).

    ``shortest``: pending goals in the order of least travel on the roadmap,
    urgent ones first, never idling while another goal can progress;
    ``listed``: the same, but pending goals in listing order; ``counter``: the
    GR(1) goal counter alone. A strategy that cannot be re-targeted (an
    explicit machine holds only the goals it reaches) keeps its counter.
    """
    if goal_order not in GOAL_ORDERS:
        raise SemplanError(f"unknown goal order '{goal_order}' (known: {', '.join(GOAL_ORDERS)})")
    if goal_order == "counter" or not hasattr(strategy, "retarget"):
        return strategy
    location = location_variable(strategy.spec)
    metric = goal_order == "shortest" and location is not None and floorplan is not None and planner is not None
    return GoalScheduler(strategy, TravelCost(floorplan, planner, location.name, geometry) if metric else None)


def simulate(
    strategy: Strategy,
    floorplan: Floorplan,
    planner: Planner,
    scenario: Scenario | None = None,
    *,
    seed: int = 0,
    max_steps: int = DEFAULT_MAX_STEPS,
    sync: str = "on-completion",
    recorder=None,
    reenter: bool = True,
    goal_order: str = "shortest",
) -> Trace:
    """Run ``strategy`` in ``floorplan`` under ``scenario`` and return the trace.

    This is the runtime (semplan.runtime) on the simulated house, a robot on a
    virtual clock; ``recorder`` keeps the run as it happens (an MCAP recorder);
    ``reenter`` carries a run on from where the robot is after a failed move;
    ``goal_order`` chooses the goal pursued next (:func:`scheduled`).
    """
    # the runtime builds on this package, so it can only be imported once this module is
    from semplan.runtime.loop import Runtime
    from semplan.runtime.sim import SimRobot

    if sync not in SYNC_POLICIES:
        raise SemplanError(f"unknown synchronisation policy '{sync}' (known: {', '.join(SYNC_POLICIES)})")
    scenario = scenario or Scenario(name="none")
    check_scenario(scenario, strategy.spec, floorplan)
    check_runnable(strategy.spec, floorplan, planner)
    policy = SYNC_POLICIES[sync]
    house = SimRobot(floorplan, planner, scenario, seed=seed,
                     interrupt_on_region_change=policy.interrupt_on_region_change, period=policy.period)
    labels = {"map": floorplan.path, "scenario": scenario.name, "seed": seed}
    run_strategy = scheduled(strategy, goal_order, floorplan, planner, house.geometry)
    return Runtime(run_strategy, house, max_steps=max_steps, sync=sync, recorder=recorder, labels=labels,
                   reenter=reenter).run()
