"""Shared test doubles for the executor tests: a rule-driven Strategy and the beer variables.

The synthesized controllers come from the solver; these hand-written
strategies let the executor be tested on its own, through the same protocol.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from semplan.logic.gr1 import EnumDomain, GR1Spec, Variable
from semplan.synthesis.controller import ControllerState

Rule = Callable[[Mapping, Mapping], dict | None]


class RuleStrategy:
    """A Strategy whose next outputs come from ``rule(previous_values, inputs)`` (None: no move)."""

    def __init__(self, spec: GR1Spec, start: dict, rule: Rule):
        self.spec = spec
        self.start = start
        self.rule = rule
        self.issued = 0

    def _state(self, values: dict) -> ControllerState:
        self.issued += 1
        return ControllerState(self.issued, values, 0)

    def initial(self, inputs):
        """The one start with the sensed inputs, or None when an output given (the robot's region) differs from it."""
        outputs = {v.name for v in self.spec.outputs}
        if any(self.start.get(k, v) != v for k, v in inputs.items() if k in outputs):
            return None
        return self._state({**self.start, **inputs})

    def successor(self, state, inputs):
        outputs = self.rule(state.values, inputs)
        return None if outputs is None else self._state({**outputs, **inputs})


def beer_spec(regions: tuple[str, ...]) -> GR1Spec:
    return GR1Spec(
        (
            Variable("location", "sys", EnumDomain(regions), "location"),
            Variable("bedroom_door_open", "env", role="openable", target="bedroom_door"),
            Variable("fridge_door_open", "env", role="openable", target="fridge_door"),
            Variable("has_beer", "env", role="sensor"),
            Variable("open_bedroom_door", "sys", role="action", verb="open", target="bedroom_door"),
            Variable("open_fridge_door", "sys", role="action", verb="open", target="fridge_door"),
            Variable("grab_beer", "sys", role="action", verb="grab", target="beer"),
        ),
        name="hand-written beer",
    )


ROUTE_OUT = {"bedroom": "kitchen", "kitchen": "fridge"}
ROUTE_BACK = {"fridge": "kitchen", "kitchen": "bedroom"}


def beer_rule(values: Mapping, inputs: Mapping) -> dict:
    """Fetch the beer: doors are opened when closed, moves wait until a door was seen open."""
    here = values["location"]
    out = {"location": here, "open_bedroom_door": False, "open_fridge_door": False, "grab_beer": False}
    holding = inputs["has_beer"]
    if not holding and here == "fridge":
        if not inputs["fridge_door_open"]:
            out["open_fridge_door"] = True
        elif values["fridge_door_open"]:
            out["grab_beer"] = True
        return out
    route = ROUTE_BACK if holding else ROUTE_OUT
    nxt = route.get(here)
    if nxt is None:
        return out
    through_door = {here, nxt} == {"bedroom", "kitchen"}
    if through_door and not inputs["bedroom_door_open"]:
        out["open_bedroom_door"] = True
    elif not through_door or values["bedroom_door_open"]:
        out["location"] = nxt
    return out


def beer_start() -> dict:
    return {"location": "bedroom", "open_bedroom_door": False, "open_fridge_door": False, "grab_beer": False}
