"""Each dancer's timeline of counts while the plan is built: which counts are taken, by which move.

Slots never overlap; key motions are put first (METHOD §3.1 steps 2–4), the fill takes the gaps
(step 5), and the returning hook copies its first time's moves where its counts are free.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from gunbu.choreo.model import MoveSlot, Origin


class Timeline:
    """Each dancer's counts: which are taken, by which move; slots never overlap."""

    def __init__(self, n: int, n_counts: int) -> None:
        self.n = n
        self.n_counts = n_counts
        self.busy = np.zeros((n, n_counts), dtype=bool)
        self.move_at: list[list[str | None]] = [[None] * n_counts for _ in range(n)]
        self.slots: list[MoveSlot] = []

    def free(self, dancer: int, start: int, end: int) -> bool:
        return 0 <= start < end <= self.n_counts and not self.busy[dancer, start:end].any()

    def put(
        self, dancer: int, move: str, start: int, end: int, role: str, reason: str, origin: Origin = "plan"
    ) -> None:
        self.busy[dancer, start:end] = True
        row = self.move_at[dancer]
        for c in range(start, end):
            row[c] = move
        self.slots.append(MoveSlot(dancer, move, start, end, role, reason, origin))

    def put_many(
        self,
        dancers: list[int],
        move: str | Callable[[int], str],
        start: int,
        length: int,
        role: str,
        reason: str,
    ) -> list[int]:
        """``move`` (or ``move(k)`` for dancer k) for every dancer of ``dancers`` free at those counts;
        returns the dancers it was put on."""
        placed = []
        for k in dancers:
            if self.free(k, start, start + length):
                self.put(k, move if isinstance(move, str) else move(k), start, start + length, role, reason)
                placed.append(k)
        return placed

    def gaps(self, dancer: int, start: int = 0, end: int | None = None) -> list[tuple[int, int]]:
        """Dancer ``dancer``'s runs of free counts [s, e) in time order, cut to ``start``..``end``."""
        end = self.n_counts if end is None else min(end, self.n_counts)
        start = max(0, start)
        if end <= start:
            return []
        free = np.concatenate([[False], ~self.busy[dancer, start:end], [False]])
        edges = np.flatnonzero(free[1:] != free[:-1]) + start
        return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))
