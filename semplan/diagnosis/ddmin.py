"""Delta debugging: a 1-minimal subset that still shows a failure (Zeller and Hildebrandt, 2002).

``fails(subset)`` must be monotone for the result to be a smallest-by-inclusion
set (adding items to a failing subset keeps it failing), which holds for
"unrealizable" over the robot's rules and for "contradictory" over assumptions.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TypeVar

T = TypeVar("T")


def _split(items: list[T], n: int) -> list[list[T]]:
    size, extra = divmod(len(items), n)
    chunks, start = [], 0
    for k in range(n):
        end = start + size + (1 if k < extra else 0)
        chunks.append(items[start:end])
        start = end
    return chunks


def minimize(items: Sequence[T], fails: Callable[[list[T]], bool]) -> list[T]:
    """A subset of ``items`` (in their order) on which ``fails`` holds and no single item can be removed.

    ``fails(list(items))`` is assumed true. ddmin narrows the set by chunks and
    complements; a last pass tries every remaining item alone, which guarantees
    1-minimality even if ``fails`` is not quite monotone.
    """
    current = list(items)
    if fails([]):
        return []
    n = 2
    while len(current) >= 2:
        chunks = _split(current, min(n, len(current)))
        reduced = False
        for chunk in chunks:
            if fails(chunk):
                current, n, reduced = chunk, 2, True
                break
        if not reduced and len(chunks) > 2:
            for k in range(len(chunks)):
                complement = [x for j, c in enumerate(chunks) if j != k for x in c]
                if fails(complement):
                    current, n, reduced = complement, max(len(chunks) - 1, 2), True
                    break
        if not reduced:
            if len(chunks) >= len(current):
                break
            n = min(len(current), 2 * len(chunks))
    for k in range(len(current) - 1, -1, -1):
        rest = current[:k] + current[k + 1:]
        if fails(rest):
            current = rest
    return current
