"""METHOD eq. (1): who goes to which place of a candidate formation, with no crossing paths.

For each candidate (and its mirror and small shifts, :func:`variants`) the Euclidean assignment
problem is solved with scipy's ``linear_sum_assignment``; its optimum never has two paths properly
crossing (swapping the targets of a crossing pair shortens both by the triangle inequality), and
collinear or touching degenerate ties are untangled by swapping (:func:`uncross`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gunbu.stage.geometry import crossing_mask, crossing_pairs
from gunbu.stage.model import Formation, Stage


@dataclass
class Option:
    """One candidate with its assignment: dancer k goes to ``formation.positions[assignment[k]]``."""

    formation: Formation
    assignment: np.ndarray
    total_m: float
    order: int


def assign(current: np.ndarray, f: Formation, order: int, pin: tuple[int, int] | None = None) -> Option:
    """Eq. (1)'s optimal assignment; with ``pin = (dancer, place)`` that dancer takes that place and the
    others the optimum of the rest (a choreographer's choice of who stands where, e.g. front centre)."""
    from scipy.optimize import linear_sum_assignment  # scipy on first use (issue 16)
    from scipy.spatial.distance import cdist

    cost = cdist(current, f.positions)
    if pin is None:
        rows, cols = linear_sum_assignment(cost)
    else:
        d, place = pin
        others = np.delete(np.arange(len(current)), d)
        free = np.delete(np.arange(f.n), place)
        r, c = linear_sum_assignment(cost[np.ix_(others, free)])
        rows, cols = np.append(others[r], d), np.append(free[c], place)
    assignment = np.empty(len(current), dtype=int)
    assignment[rows] = cols
    return Option(f, assignment, float(cost[rows, cols].sum()), order)


def uncross(current: np.ndarray, opt: Option, max_swaps: int, keep: int | None = None) -> int:
    """Swap the targets of crossing pairs (never lengthens the total for proper crossings and keeps it
    for collinear ties); return the crossings left.  After a swap only the two dancers' paths are
    re-tested against everyone. Dancer ``keep`` (a pinned place) is never swapped."""
    targets = opt.formation.positions
    pairs = {(int(i), int(j)) for i, j in crossing_pairs(current, targets[opt.assignment])}
    n = len(current)
    for _ in range(max_swaps):
        if keep is not None:
            pairs = {p for p in pairs if keep not in p}
        if not pairs:
            return len(crossing_pairs(current, targets[opt.assignment])) if keep is not None else 0
        i, j = min(pairs)
        before = np.linalg.norm(current[[i, j]] - targets[opt.assignment[[i, j]]], axis=1).sum()
        opt.assignment[[i, j]] = opt.assignment[[j, i]]
        after = np.linalg.norm(current[[i, j]] - targets[opt.assignment[[i, j]]], axis=1).sum()
        opt.total_m += float(after - before)
        pairs = {p for p in pairs if i not in p and j not in p}
        end = targets[opt.assignment]
        for k in (i, j):
            others = np.delete(np.arange(n), k)
            hit = crossing_mask(
                np.repeat(current[k : k + 1], n - 1, axis=0),
                np.repeat(end[k : k + 1], n - 1, axis=0),
                current[others],
                end[others],
            )
            pairs |= {(min(k, int(o)), max(k, int(o))) for o in others[hit]}
    return len(crossing_pairs(current, targets[opt.assignment]))


def variants(candidates: list[Formation], stage: Stage, shift_m: float) -> list[Formation]:
    out: list[Formation] = []
    for f in candidates:
        bases = [f] if "lr_symmetric" in f.families else [f, f.mirrored()]
        for b in bases:
            out.append(b)
            if shift_m > 0:
                for dx, dz in ((shift_m, 0), (-shift_m, 0), (0, shift_m), (0, -shift_m)):
                    g = b.shifted(dx, dz)
                    if stage.contains(g.positions):
                        out.append(g)
    return out
