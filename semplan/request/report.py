"""An unrealizable request told back in its own words, from the diagnosis's core.

The core (:mod:`semplan.diagnosis.core`) names the robot's rules that cannot
all be kept; each line of a task spec remembers the request's words it serves
(:class:`semplan.request.plan.Line`), so the core becomes "I cannot bring the
book and stay out of the living room". Why is found from what the rules need
and forbid: a thing the task needs inside a region it must stay out of ("the
book is in the living room"), or a region every way to which passes through
one; else the diagnosis's own words.
"""

from __future__ import annotations

from collections import deque

from semplan.request.plan import Task, _the
from semplan.request.vocabulary import within
from semplan.world.model import Floorplan


def explain_unrealizable(task: Task, explanation, floorplan: Floorplan, spec_file: str) -> str:
    """One sentence: what of the request cannot be done together, and why."""
    lines = []
    for rule in explanation.core.rules if explanation.core else ():
        line = task.line_at(rule.origin.line) if rule.origin and rule.origin.file == spec_file else None
        if line is not None and line.phrase is not None and line not in lines:
            lines.append(line)
    said = list(dict.fromkeys(line.phrase for line in lines))
    phrases = [p for p in said if not any(p != other and p in other for other in said)]
    phrases.sort(key=lambda p: task.request.lower().find(p.split(" when ")[0]) % (len(task.request) + 1))
    what = " and ".join(_to_you(p) for p in phrases) if phrases else task.request
    return f"I cannot {what}: {_why(lines, floorplan, task.start) or _failure_words(explanation)}"


def _why(lines, floorplan: Floorplan, start: str | None) -> str | None:
    forbidden = [region for line in lines for region in line.forbids]
    needs = [need for line in lines for need in line.needs]
    for what, region in needs:
        for banned in forbidden:
            if within(floorplan, region, banned):
                if what == _the(region) and region == banned:
                    return f"that means going into {_the(banned)}"
                return f"{what} is in {_the(banned)}"
    if start is None or not forbidden:
        return None
    closed = {r.name for r in floorplan.regions if any(within(floorplan, r.name, b) for b in forbidden)}
    if start in closed:
        return f"I am in {_the(start)} now"
    for what, region in needs:
        way = _shortest_way(floorplan, start, region, set())
        if way and not _shortest_way(floorplan, start, region, closed):
            through = [r for r in way if r in closed]
            return f"every way from {_the(start)} to {what} passes through {_the(through[0] if through else forbidden[0])}"
    return None


def _to_you(phrase: str) -> str:
    """The person's words said back to them: "bring me the book" is "bring you the book"."""
    words = phrase.split()
    return " ".join({"me": "you", "my": "your", "i": "you"}.get(w, w) for w in words)


def _failure_words(explanation) -> str:
    if explanation.failure is None:
        return "no controller can do it"
    return explanation.failure.message


def _shortest_way(floorplan: Floorplan, start: str, goal: str, closed: set[str]) -> list[str] | None:
    """The regions of a shortest way from ``start`` to ``goal`` outside ``closed`` (doors count as open), or None."""
    if start in closed or goal in closed:
        return None
    before = {start: None}
    queue = deque([start])
    while queue:
        here = queue.popleft()
        if here == goal:
            way = [here]
            while before[way[-1]] is not None:
                way.append(before[way[-1]])
            return way[::-1]
        for edge in floorplan.neighbours(here):
            if edge.b not in before and edge.b not in closed:
                before[edge.b] = here
                queue.append(edge.b)
    return None
