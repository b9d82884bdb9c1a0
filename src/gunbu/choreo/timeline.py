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

    def gaps(self, dancer: int) -> list[tuple[int, int]]:
        row = self.busy[dancer]
        out = []
        c = 0
        while c < self.n_counts:
            if row[c]:
                c += 1
                continue
            s = c
            while c < self.n_counts and not row[c]:
                c += 1
            out.append((s, c))
        return out
