"""Designed timing of a transition: who leaves when (Gunbu's, beyond METHOD §3.4).

METHOD §3.4 has everybody travel in the same counts. A choreographer also stages the travel itself:
a **ripple** (left to right, one group a count after the other, each walking the same time), the
**front row first** or the **back row first** (groups leave one after the other and arrive together
on the count the music marks), a **peel-off** (the outer dancers leave first, the centre last) or a
**centre-out** opening, or **farthest first** (each dancer leaves as late as their own path allows,
so the longest ways start first and the group converges on the count the music marks: the design
that still fits when the longest path leaves no slack). The paths (and so eq. (1)'s assignment and its zero crossings) stay as they
are; only each dancer's moving window changes, on whole counts, and a design is kept only when the
exact clearance over the new timing still holds (:func:`gunbu.stage.paths.min_clearance`) and no
handover runs out of order (:func:`gunbu.stage.geometry.path_crossing_pairs`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from gunbu.stage.model import Stage
from gunbu.stage.paths import min_clearance
from gunbu.stage.transition import Transition, transition_crossings

# kind -> (what orders the groups, whether they arrive together)
DESIGNS: dict[str, tuple[str, bool]] = {
    "ripple_left_to_right": ("x", False),
    "ripple_right_to_left": ("-x", False),
    "front_row_first": ("-z", True),
    "back_row_first": ("z", True),
    "peel_off": ("-|x|", True),
    "centre_out": ("|x|", False),
}
# Each dancer leaves as late as their own path allows (no order on stage: the path lengths order them).
FARTHEST_FIRST = "farthest_first"
# Dancers whose keys differ by less than this (m) leave together (one row, one mirror pair).
SAME_KEY_M = 0.3


def _keys(start: np.ndarray, order: str) -> np.ndarray:
    x, z = start[:, 0], start[:, 1]
    table: dict[str, np.ndarray] = {"x": x, "-x": -x, "z": z, "-z": -z, "|x|": np.abs(x), "-|x|": -np.abs(x)}
    return table[order]


def departure_groups(start: np.ndarray, moving: np.ndarray, order: str, max_groups: int) -> np.ndarray:
    """The group (0 leaves first) of each dancer: the moving dancers by ``order`` of their start places,
    equal keys together, merged into at most ``max_groups`` groups; dancers who stay are group 0."""
    keys = np.round(_keys(start, order) / SAME_KEY_M)
    levels = np.unique(keys[moving])
    out = np.zeros(len(start), dtype=int)
    if len(levels) == 0:
        return out
    rank = np.searchsorted(levels, keys)
    groups = min(max_groups, len(levels))
    out[moving] = (rank[moving] * groups) // len(levels)
    return out


def designed(
    tr: Transition, kind: str, counts: int, stage: Stage, min_move_counts: float, step_m_per_count: float
) -> Transition | None:
    """``tr`` with the departures of ``kind`` (:data:`DESIGNS`) over ``counts`` whole counts, or None
    when the design does not fit: too few counts for everyone to walk their path at ``step_m_per_count``
    (at least ``min_move_counts``), fewer than two groups, or clearance lost."""
    dist = tr.distances_m  # along a curved path where a clearance repair swung it out
    moving = dist > 1e-6
    need = np.maximum(min_move_counts, np.ceil(dist / step_m_per_count - 1e-9))
    longest = int(need[moving].max()) if moving.any() else 0
    if kind == FARTHEST_FIRST:
        if longest > counts:
            return None
        depart = np.where(moving, counts - need, 0).astype(int)
        arrive = np.full(len(dist), counts)
        n_groups = len(np.unique(depart[moving]))
        if n_groups < 2:
            return None
        note = f"converging travel, farthest first: {n_groups} groups, the longest paths leaving first"
    else:
        order, together = DESIGNS[kind]
        slack = counts - longest
        if slack < 1:
            return None
        groups = departure_groups(tr.start, moving, order, slack + 1)
        n_groups = int(groups.max()) + 1
        if n_groups < 2:
            return None
        step = slack // (n_groups - 1)
        depart = groups * step
        arrive = np.full(len(dist), counts) if together else depart + (counts - (n_groups - 1) * step)
        note = f"{kind.replace('_', ' ')}: {n_groups} groups, {step} count(s) apart"
    window = np.column_stack([depart, arrive]).astype(float) / counts
    window[~moving] = (0.0, 1.0)
    if np.any(arrive[moving] - depart[moving] < need[moving]):
        return None
    clearance = min_clearance(tr.start, tr.end, window, tr.detour_m)
    if clearance < stage.min_clearance_m - 1e-9:
        return None
    crossings = len(transition_crossings(tr.start, tr.end, window, tr.detour_m))
    if crossings > tr.crossings:
        return None  # a handover out of order (someone arrives on a spot not yet left): a crossing
    return dataclasses.replace(tr, window=window, min_clearance_m=clearance, crossings=crossings, note=note)


def own_counts(tr: Transition, start_count: int, end_count: int) -> tuple[list[float], list[float]]:
    """Each dancer's own departure and arrival count (show.json ``transitions[].departure_counts``)."""
    t = end_count - start_count
    w = tr.window if len(tr.window) else np.tile([0.0, 1.0], (tr.n, 1))
    dep = [round(start_count + float(a) * t, 3) for a in w[:, 0]]
    arr = [round(start_count + float(b) * t, 3) for b in w[:, 1]]
    return dep, arr
