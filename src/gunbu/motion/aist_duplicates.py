"""Near-duplicate moves of the AIST++ library build: features, distance, greedy merge."""

from __future__ import annotations

import numpy as np

from gunbu.motion import measures
from gunbu.motion.aist_cuts import Cut, count_frame, normalised_span
from gunbu.motion.aist_prepare import Prepared
from gunbu.motion.skeleton import SKELETON, Skeleton

# Near-duplicates: mean joint distance (body-relative, time-normalised) below this is the same move.
DUPLICATE_M = 0.05
# Basic cycles of the same move by the same dancer at other tempi lie at 7 cm (median; cyclic shifts),
# other moves from 11 cm (5th percentile) on: below 9 cm is the same basic move (docs/MOTION.md).
DUPLICATE_BASIC_M = 0.09
SAMPLES_PER_COUNT = 6


def move_features(prep: Prepared, cut: Cut, skeleton: Skeleton = SKELETON) -> np.ndarray:
    """A fixed-size description for near-duplicate search: body-relative joints sampled on counts."""
    a, b = count_frame(prep, cut.start_count), count_frame(prep, cut.start_count + cut.counts)
    root, rot = normalised_span(prep, a, b)
    pos = skeleton.fk(root, rot)
    rel = measures.body_relative(pos, rot, skeleton)
    t = np.linspace(0, len(rel) - 1, SAMPLES_PER_COUNT * cut.counts + 1)
    idx = np.arange(len(rel))
    sampled = np.stack(
        [np.stack([np.interp(t, idx, rel[:, j, k]) for k in range(3)], axis=1) for j in range(rel.shape[1])],
        axis=1,
    )
    path = np.stack([np.interp(t, idx, root[:, k]) for k in (0, 2)], axis=1)
    return np.concatenate([sampled.reshape(len(t), -1), path], axis=1).astype(np.float32)


def feature_distance(a: np.ndarray, b: np.ndarray, cyclic: bool = False) -> float:
    """Mean joint distance (m) between two moves' samples; for loops (basic cycles) the least over
    whole-count shifts of one against the other (the same cycle cut from another count)."""
    n_j = (a.shape[1] - 2) // 3
    pa, pb = a[:, : 3 * n_j], b[:, : 3 * n_j]
    shifts = [0]
    if cyclic:
        pa, pb = pa[:-1], pb[:-1]
        shifts = list(range(0, len(pa), SAMPLES_PER_COUNT))
    return min(
        float(np.linalg.norm((pa - np.roll(pb, k, axis=0)).reshape(len(pa), n_j, 3), axis=-1).mean())
        for k in shifts
    )


def merge_duplicates(
    features: list[np.ndarray],
    order: list[int],
    groups: list[tuple[int, str]],
    thresholds: dict[str, float] | None = None,
) -> tuple[list[int], dict[int, int]]:
    """Greedy: walk the moves best first and keep one unless a kept move of its group (length, kind)
    is within the group kind's threshold (:func:`feature_distance`; basic cycles compared cyclically).
    Returns the kept indices and merged → kept."""
    limits = {"basic": DUPLICATE_BASIC_M, **(thresholds or {})}
    kept: list[int] = []
    merged: dict[int, int] = {}
    pools: dict[tuple[int, str], list[int]] = {}
    stacks: dict[tuple[int, str], np.ndarray] = {}  # the pool's joint samples, for one vectorised test
    for i in order:
        group = groups[i]
        pool = pools.setdefault(group, [])
        cyclic = group[1] == "basic"
        limit = limits.get(group[1], DUPLICATE_M)
        if cyclic:
            best = min(((feature_distance(features[i], features[k], cyclic), k) for k in pool), default=None)
        else:
            best = _nearest(features[i], stacks.get(group), pool)
        if best is not None and best[0] < limit:
            merged[i] = best[1]
            continue
        pool.append(i)
        kept.append(i)
        if not cyclic:
            joints = features[i][None, :, : features[i].shape[1] - 2]
            stacks[group] = joints if group not in stacks else np.concatenate([stacks[group], joints])
    return kept, merged


def _nearest(feature: np.ndarray, stack: np.ndarray | None, pool: list[int]) -> tuple[float, int] | None:
    """(distance, move) of the pool's move nearest to ``feature`` (:func:`feature_distance`, no shift)."""
    if stack is None or not len(pool):
        return None
    n_j = (feature.shape[1] - 2) // 3
    diff = (stack - feature[None, :, : 3 * n_j]).reshape(len(pool), len(feature), n_j, 3)
    d = np.linalg.norm(diff, axis=-1).mean(axis=(1, 2))
    k = int(np.argmin(d))
    return float(d[k]), pool[k]
