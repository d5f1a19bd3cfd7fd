"""A household errand family in the spec language: n rooms in a row, doors a person may close, objects in cupboards.

Rooms ``room0 .. room{n-1}`` are joined by doors ``door1 .. door{n-1}``
(door i between rooms i-1 and i). Every other room from room1 on has a cupboard
holding a cup. A person may close any door or cupboard at any time; one the
robot opens is open in the next step. A grab at an open cupboard eventually
succeeds. The robot must bring every cup to room0, again and again (a held cup
stays held), which makes it open doors along the way and re-open those closed
behind it.
"""

from __future__ import annotations

from . import Family, Instance


def household_source(n: int) -> str:
    rooms = [f"room{i}" for i in range(n)]
    lines = [f"# household_{n}: written by bench/families/household.py", f"regions {', '.join(rooms)}"]
    doors = [f"door{i}" for i in range(1, n)]
    lines += [f"door {d} between {rooms[i]} and {rooms[i + 1]}" for i, d in enumerate(doors)]
    cups = [i for i in range(1, n, 2)]
    lines += [f"container cupboard{i} in room{i}" for i in cups]
    lines += [f"object cup{i} in cupboard{i}" for i in cups]
    lines.append(f"action {', '.join([f'open {d}' for d in doors] + [f'open cupboard{i}' for i in cups] + [f'grab cup{i}' for i in cups])}")
    if cups:
        lines.append(f"sensor {', '.join(f'has_cup{i}' for i in cups)}")
    lines.append("the robot starts in room0")
    for i, d in enumerate(doors):
        lines.append(f"after the robot opens {d}, {d} is open")
        lines.append(f"never open {d} unless in any of ({rooms[i]}, {rooms[i + 1]})")
        lines.append(f"initially {d} is closed")
    for i in cups:
        lines += [
            f"after the robot opens cupboard{i}, cupboard{i} is open",
            f"never open cupboard{i} unless in room{i}",
            f"initially not has_cup{i}",
            f"assume if has_cup{i} then next has_cup{i}",
            f"infinitely often, if the robot grabs cup{i} while cupboard{i} is open, has_cup{i}",
            f"never grab cup{i} unless in room{i} and cupboard{i} is open",
            f"when not has_cup{i}, go to room{i}",
            f"when in room{i} and cupboard{i} is open and not has_cup{i}, grab cup{i}",
            f"infinitely often (has_cup{i} and in room0)",
        ]
    return "\n".join(lines) + "\n"


def household(n: int) -> Instance:
    from semplan.spec import compile_text

    source = household_source(n)
    spec = compile_text(source, f"household_{n}.spec")
    from dataclasses import replace

    return Instance(replace(spec, name=f"household_{n}"), source)


FAMILY = Family(household, sizes=(16, 20, 24, 28, 32), quick_sizes=(3, 4))
