"""Python handlers of a robot for bench/memory.py: it arrives at once wherever it is sent.

The robot file bench/memory.py writes names these handlers for every sensor
and action of a house_family building; ``memory_robot.json`` beside this file
(written by the bench) gives a free point of each room, the doors and
containers open at the start, and the start room. Doors and the cabinet stay
as the robot leaves them and the grab always succeeds, so a run over
``semplan run`` does what the simulated house does, without a simulated
house in the process being measured.
"""

from __future__ import annotations

import json
from pathlib import Path

_WORLD = json.loads((Path(__file__).resolve().parent / "memory_robot.json").read_text(encoding="utf-8"))
#: a free point of each room, and where the robot stands (room, point)
POINTS: dict[str, list[float]] = _WORLD["points"]
HERE = [_WORLD["start"]]
#: the doors and containers open now, and the objects the robot holds
OPENED: set[str] = set(_WORLD["open"])
HELD: set[str] = set()


def pose():
    x, y = POINTS[HERE[0]]
    return (x, y, HERE[0])


def move(verb, target):
    HERE[0] = target


def open_thing(verb, target):
    OPENED.add(target)


def grab(verb, target):
    HELD.add(target)


def read(name):
    if name.startswith("has_"):
        return name[len("has_"):] in HELD
    return name.endswith("_open") and name[: -len("_open")] in OPENED


def stop():
    """Nothing moves between two calls."""
