"""Action primitives, the middle layer between the controller's propositions and the world.

The controller says *what* (``open_bedroom_door`` is on, ``location`` becomes
``kitchen``); a primitive says *how*: plan a path, drive it, take the time an
action takes, change the world or fail. Primitives live in a registry keyed by
verb, so a user can add one from Python::

    from semplan.execution import register_primitive, Outcome

    @register_primitive("wave")
    def wave(ctx, target):
        ctx.wait(2.0)
        return Outcome(True, f"wave at {target}")

Any other action runs as a *timed action* (:func:`timed_action`): it takes the
seconds the map's ``actions:`` gives it (ACTION_SECONDS otherwise), and the
scenario's faults and delays can make it fail or hold it up, as a real robot's
handler could. So an LTLMoP project's ``radio`` or ``whistle`` runs as it is.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
from shapely.geometry import LineString, Point

from semplan.execution.context import ActionContext
from semplan.execution.coverage import coverage_lanes, free_part
from semplan.execution.world import HELD
from semplan.motion.path import Path
from semplan.motion.regions import regions_along
from semplan.runtime.robot import STAY_SECONDS
from semplan.runtime.trace import Outcome

#: seconds an action takes once the robot is where it must be
DURATIONS = {"open": 2.0, "close": 2.0, "grab": 1.5, "drop": 1.5, "put": 1.5, "find": 1.0, "stay": STAY_SECONDS}
#: how far (m) beyond its edge the robot reaches a door opening or an object
REACH = 0.5
#: seconds a timed action takes when the map's ``actions:`` does not say
ACTION_SECONDS = 1.0


Primitive = Callable[[ActionContext, str | None], Outcome]
_REGISTRY: dict[str, Primitive] = {}


def register_primitive(verb: str, fn: Primitive | None = None):
    """Register ``fn`` as the primitive for ``verb``; without ``fn``, a decorator. Re-registering replaces."""

    def add(function: Primitive) -> Primitive:
        _REGISTRY[verb] = function
        return function

    return add(fn) if fn is not None else add


def primitive(verb: str) -> Primitive | None:
    return _REGISTRY.get(verb)


def primitive_for(verb: str, target: str | None, timed: Mapping[str, float]) -> Primitive:
    """What carries out ``verb target``: the registered primitive, or a timed action when there is none or when
    the map declares a bare ``verb`` as one of its ``actions:`` (an LTLMoP ``drop`` is no built-in drop)."""
    registered = _REGISTRY.get(verb)
    if registered is None or (target is None and verb in timed):
        return timed_action(verb)
    return registered


def timed_action(verb: str) -> Primitive:
    """An action the house has no primitive for: it takes its time and succeeds, unless a scenario fault fails it."""

    def run(ctx: ActionContext, target: str | None) -> Outcome:
        words = verb if target is None else f"{verb} {target}"
        ctx.wait(ctx.world.floorplan.action_seconds.get(verb, ACTION_SECONDS))
        if ctx.runtime.attempt_fails(verb, target):
            return Outcome(False, words, "it failed (scenario fault)")
        return Outcome(True, words)

    return run


def known_verbs() -> tuple[str, ...]:
    return tuple(sorted(_REGISTRY))


# -- built-in primitives --------------------------------------------------------


@register_primitive("move")
def move_to(ctx: ActionContext, region: str | None) -> Outcome:
    """Drive into ``region`` without passing any region the controller did not choose.

    The path stays where A(x, y) is the robot's region, the target or the
    region the controller believed the robot in (``ctx.allowed``), and ends just
    past the way in (semplan.motion.regions): the shortest of one path per way.
    """
    words = f"go to {region}"
    world = ctx.world
    if world.region == region:
        return Outcome(True, words, "already there", no_effect=True)
    allowed = ctx.allowed | {region} | ({world.region} if world.region else set())
    route = ctx.geometry.way_in(ctx.planner.within(allowed), world.pose, world.region, region, world.closed_doors)
    if route is None:
        return Outcome(False, words, _no_way(ctx, region, allowed))
    result = ctx.follow(route, target=region)
    if result.blocked_by:
        return Outcome(False, words, f"{result.blocked_by} closed in the way", blocked_by=result.blocked_by)
    if result.interrupted_in:
        return Outcome(False, words, result.reason, interrupted_in=result.interrupted_in)
    return Outcome(True, words)


def _no_way(ctx: ActionContext, region: str, allowed: frozenset[str]) -> str:
    """Why no path into ``region`` stays in ``allowed``: each way in, and the regions a free way would cross."""
    world = ctx.world
    reasons = ctx.geometry.why_impassable(world.region, region, world.closed_doors)
    detour = ctx.planner.plan_to_region(world.pose, region, world.closed_doors)
    others = [r for r in regions_along(world.floorplan, detour) if r not in allowed] if detour is not None else []
    if others:
        reasons.append(f"the way the roadmap finds passes through {', '.join(others)}, which the controller did not choose")
    return f"no way into {region} inside {', '.join(sorted(allowed))}: " + ("; ".join(reasons) or "no collision-free path")


def _set_open(ctx: ActionContext, name: str | None, want_open: bool) -> Outcome:
    verb = "open" if want_open else "close"
    words = f"{verb} {name}"
    world = ctx.world
    if name not in world.open_state:
        return Outcome(False, words, f"there is no door or container '{name}'")
    beside = _next_to(ctx, name)
    if not beside:
        return Outcome(False, words, f"{name} is not within reach from {world.region}")
    if name in {d.name for d in world.floorplan.doors}:
        missed = _approach(ctx, world.floorplan.door(name).opening, name)
        if missed:
            return Outcome(False, words, missed)
    ctx.wait(DURATIONS[verb])
    if world.open_state[name] == want_open:
        return Outcome(True, words, f"already {'open' if want_open else 'closed'}", no_effect=True)
    if ctx.runtime.attempt_fails(verb, name):
        return Outcome(False, words, f"{name} is stuck (scenario fault)")
    world.set_open(name, want_open)
    return Outcome(True, words)


def _approach(ctx: ActionContext, target, name: str) -> str | None:
    """Drive, inside the robot's region, until ``target`` (a door opening, an object's point) is within
    reach; None when it is, else why it cannot be."""
    world = ctx.world
    if target.distance(Point(world.pose)) <= world.floorplan.robot.radius + REACH + 1e-9:
        return None
    region = world.region
    goal = ctx.geometry.reach_point(region, target, world.pose, REACH)
    if goal is None:
        return f"no free spot in {region} within {REACH:g} m of {name}"
    route = ctx.planner.within({region}).plan(world.pose, goal, world.closed_doors)
    if route is None:
        return f"no way inside {region} to within {REACH:g} m of {name}"
    result = ctx.follow(route, target=region, interruptible=False)
    return f"{result.blocked_by} closed in the way to {name}" if result.blocked_by else None


def _next_to(ctx: ActionContext, name: str) -> bool:
    """A door can be worked from either region it joins, a container from its own region."""
    region = ctx.world.region
    for door in ctx.world.floorplan.doors:
        if door.name == name:
            return region in door.joins
    return ctx.world.container_region(name) == region


@register_primitive("open")
def open_(ctx: ActionContext, name: str | None) -> Outcome:
    return _set_open(ctx, name, True)


@register_primitive("close")
def close(ctx: ActionContext, name: str | None) -> Outcome:
    return _set_open(ctx, name, False)


@register_primitive("grab")
def grab(ctx: ActionContext, name: str | None) -> Outcome:
    """Take an object in the robot's region or in an open container there; faults may make it slip."""
    words = f"grab {name}"
    world = ctx.world
    point = world.object_points.get(name)
    if point is not None and world.reachable(name):
        missed = _approach(ctx, Point(point), name)
        if missed:
            return Outcome(False, words, missed)
    ctx.wait(DURATIONS["grab"])
    if world.object_place.get(name) == HELD:
        return Outcome(True, words, "already holding it", no_effect=True)
    if not world.reachable(name):
        return Outcome(False, words, f"{name} is not within reach ({_whereabouts(ctx, name)})")
    if ctx.runtime.attempt_fails("grab", name):
        return Outcome(False, words, "the grasp slipped (scenario fault)")
    world.place_object(name, HELD)
    return Outcome(True, words)


@register_primitive("drop")
def drop(ctx: ActionContext, name: str | None) -> Outcome:
    words = f"drop {name}"
    world = ctx.world
    ctx.wait(DURATIONS["drop"])
    if world.object_place.get(name) != HELD:
        return Outcome(False, words, f"not holding {name}")
    if ctx.runtime.attempt_fails("drop", name):
        return Outcome(False, words, f"{name} would not let go (scenario fault)")
    world.place_object(name, world.region, world.pose)
    return Outcome(True, words)


@register_primitive("put")
def put(ctx: ActionContext, target: str | None) -> Outcome:
    """Put a held object into a container within reach (it must be open) or down in a region the robot is in.

    The action's target is "<object> in <place>" (docs/architecture.md).
    """
    name, _, place = (target or "").partition(" in ")
    words = f"put {name} in {place}"
    world = ctx.world
    ctx.wait(DURATIONS["put"])
    if world.object_place.get(name) != HELD:
        return Outcome(False, words, f"not holding {name}")
    if place in world.open_state:
        if world.container_region(place) != world.region:
            return Outcome(False, words, f"{place} is not within reach from {world.region}")
        if not world.open_state[place]:
            return Outcome(False, words, f"{place} is closed")
    elif place in world.floorplan.region_names:
        if not world.within(world.region, place):
            return Outcome(False, words, f"the robot is in {world.region}, not in {place}")
    else:
        return Outcome(False, words, f"there is no container or region '{place}'")
    if ctx.runtime.attempt_fails("put", name):
        return Outcome(False, words, f"{name} would not let go (scenario fault)")
    world.place_object(name, place)
    return Outcome(True, words)


@register_primitive("find")
def find(ctx: ActionContext, name: str | None) -> Outcome:
    words = f"find {name}"
    ctx.wait(DURATIONS["find"])
    if name not in ctx.world.object_place:
        return Outcome(False, words, f"there is no object '{name}'")
    return Outcome(True, words, _whereabouts(ctx, name))


def _whereabouts(ctx: ActionContext, name: str | None) -> str:
    place = ctx.world.object_place.get(name)
    if place is None:
        return f"{name} is nowhere"
    if place == HELD:
        return f"the robot holds {name}"
    if place in ctx.world.open_state:
        state = "open" if ctx.world.open_state[place] else "closed"
        return f"{name} is in {place} ({state}) in {ctx.world.container_region(place)}"
    return f"{name} is in {place}"


@register_primitive("clean")
def clean(ctx: ActionContext, region: str | None) -> Outcome:
    """Sweep the free part of ``region`` lane by lane, then drive back to where the sweep began."""
    words = f"clean {region}"
    world = ctx.world
    if region not in world.floorplan.region_names:
        return Outcome(False, words, f"there is no region '{region}'")
    if world.region != region:
        return Outcome(False, words, f"the robot is in {world.region}, not in {region}")
    start = world.pose
    lanes = coverage_lanes(world.floorplan, region)
    free = free_part(world.floorplan, region)
    waypoints = [start]
    swept = 0
    for lane in lanes:
        approach = _connect(ctx, free, waypoints[-1], lane.coords[0])
        if approach is not None:
            waypoints.extend(approach)
            waypoints.append(lane.coords[-1])
            swept += 1
    waypoints.extend(_connect(ctx, free, waypoints[-1], start) or [])
    result = ctx.follow(Path(np.array(waypoints)), target=region)
    if result.blocked_by:
        return Outcome(False, words, f"{result.blocked_by} closed in the way", blocked_by=result.blocked_by)
    return Outcome(True, words, f"swept {swept} of {len(lanes)} lanes")


def _connect(ctx: ActionContext, free, a, b) -> list[tuple[float, float]] | None:
    """Waypoints after ``a`` that lead to ``b``: straight when the free space allows, else a roadmap path."""
    if free.covers(LineString([a, b])):
        return [tuple(b)]
    route = ctx.planner.within({ctx.world.region}).plan(a, b, ctx.world.closed_doors)
    if route is None:
        return None
    return [tuple(p) for p in route.points[1:]]


@register_primitive("stay")
def stay(ctx: ActionContext, target: str | None) -> Outcome:
    ctx.wait(DURATIONS["stay"])
    return Outcome(True, f"stay in {ctx.world.region}" if target is None else f"stay {target}")
