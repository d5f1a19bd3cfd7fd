"""A scrambled Halton sequence in two dimensions, seeded: the roadmap's samples.

Coordinate ``k`` of point ``i`` is the radical inverse of ``i`` in the ``k``-th
prime base with every digit position passed through its own seeded
permutation of the digits (random digit scrambling). Scrambling keeps the
sequence's defining property, that the first ``b**m`` points put exactly one
coordinate in each interval ``[j / b**m, (j + 1) / b**m)``, and removes the
correlation between the two bases that plain Halton points show in the plane.
Written here so that the command line does not import scipy.stats (0.4 s) for it.
"""

from __future__ import annotations

import math

import numpy as np

BASES = (2, 3)


class ScrambledHalton:
    """Successive calls of :meth:`random` continue the same sequence; same seed, same points."""

    def __init__(self, seed: int, bases: tuple[int, ...] = BASES):
        rng = np.random.default_rng(seed)
        self.bases = bases
        # enough digits that the last one is below double precision
        self._permutations = [
            np.array([rng.permutation(base) for _ in range(math.ceil(53 / math.log2(base)))]) for base in bases
        ]
        self._next = 0

    def random(self, count: int) -> np.ndarray:
        """The next ``count`` points, shape ``(count, len(bases))``, in the unit box."""
        index = np.arange(self._next, self._next + count, dtype=np.int64)
        self._next += count
        columns = []
        for base, permutations in zip(self.bases, self._permutations):
            value, remaining, scale = np.zeros(count), index.copy(), 1.0 / base
            for permutation in permutations:
                value += permutation[remaining % base] * scale
                remaining //= base
                scale /= base
            columns.append(value)
        return np.minimum(np.column_stack(columns), np.nextafter(1.0, 0.0))
