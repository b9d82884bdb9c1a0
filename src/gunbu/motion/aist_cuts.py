"""Cutting a prepared AIST++ sequence on its counts (step 3 of :mod:`gunbu.motion.aist_library`).

Advanced choreographies (``sFM``) are cut into their eights, kept whole where every frame is clean,
else into the clean halves, quarters or counts; each kept eight also gives its two halves, and
every clean run of eight counts from a count 5 gives one more eight. Basic
dance (``sBM``) gives one cycle of its move (1, 2, 4 or 8 counts), from the count where it loops
best. Sharp hits give 2-count accent moves (the hit on their count 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gunbu.motion import measures, segment
from gunbu.motion.aist_prepare import Prepared
from gunbu.motion.skeleton import SKELETON, Skeleton

BASIC_CYCLES = (1, 2, 4, 8)
# A count whose hit strength is in the top share of the sequence's counts is a hit.
HIT_SHARE = 0.25
ACCENTS_PER_EIGHT = 1
# A 64-count choreography is often recorded a frame or two short (1,047 frames for 64 counts of
# 16.36 frames: 63.92 counts): its last count still counts, ending on the last frame (else the whole
# last eight of such a choreography was lost: 7.7 % of the source choreographies' frames).
END_TOLERANCE_FRAMES = 1.5
# Eights are also cut from count 5 of each eight to count 4 of the next (where clean).
SHIFTED_EIGHT = 4


@dataclass(frozen=True)
class Cut:
    """A candidate move: counts ``start_count .. start_count + counts`` of a sequence."""

    seq: str
    start_count: float
    counts: int
    kind: str  # phrase | half | piece | basic | accent
    eight: int  # 1-based eight of the sequence the move starts in
    count_in_eight: float  # 1-based count in that eight


def count_frame(prep: Prepared, count: float) -> int:
    """The frame of ``count``; the sequence's last count may end up to END_TOLERANCE_FRAMES past its
    last frame (recordings stop a frame or so short of their last count): it ends on the last frame."""
    return min(int(round(count * prep.frames_per_count)), prep.n_frames - 1)


def whole_counts(prep: Prepared) -> int:
    """How many whole counts the sequence holds, its last allowed to end END_TOLERANCE_FRAMES late."""
    return int(np.floor((prep.n_frames - 1 + END_TOLERANCE_FRAMES) / prep.frames_per_count + 1e-6))


def span_clean(prep: Prepared, start_count: float, counts: float) -> bool:
    if start_count + counts > whole_counts(prep):
        return False
    a, b = count_frame(prep, start_count), count_frame(prep, start_count + counts)
    return bool(not prep.bad_any()[a : b + 1].any())


def _cut(prep: Prepared, start: float, counts: int, kind: str) -> Cut:
    eight = int(start // 8)
    return Cut(prep.name.name, start, counts, kind, eight + 1, start - 8 * eight + 1)


def cut_advanced(prep: Prepared) -> list[Cut]:
    """Eights kept whole where clean (plus their halves), else their clean halves, quarters, counts."""
    total = whole_counts(prep)
    out: list[Cut] = []

    def split(start: int, counts: int) -> None:
        if span_clean(prep, start, counts):
            out.append(_cut(prep, float(start), counts, "phrase" if counts == 8 else "piece"))
            if counts == 8:
                out.extend(_cut(prep, float(start + h), 4, "half") for h in (0, 4))
            return
        if counts > 1:
            # A broken eight keeps its clean halves, a broken half its clean quarters, and so on
            # down to single counts (the fill search needs odd lengths too).
            split(start, counts // 2)
            split(start + counts // 2, counts // 2)

    for e in range(total // 8):
        split(8 * e, 8)
    # Eights across an eight's boundary, from its count 5 (a phrase danced "from the 5"), where all
    # eight counts are clean: the same frames as the halves, joined as the dancer danced them.
    out.extend(
        _cut(prep, float(8 * e + SHIFTED_EIGHT), 8, "phrase")
        for e in range(total // 8 - 1)
        if span_clean(prep, 8 * e + SHIFTED_EIGHT, 8)
    )
    return out


def basic_cycle_counts(prep: Prepared, skeleton: Skeleton = SKELETON) -> int:
    """The basic move's cycle: the shortest of 1, 2, 4, 8 counts at which the pose repeats about as
    well as at the best of them (body-relative joints, over the sequence's second half)."""
    rel = measures.body_relative(prep.positions, prep.rotations, skeleton)
    errors = {}
    for c in BASIC_CYCLES:
        lag = int(round(c * prep.frames_per_count))
        if lag >= len(rel) // 2:
            continue
        errors[c] = float(np.linalg.norm(rel[lag:] - rel[:-lag], axis=-1).mean())
    if not errors:
        return 2
    best = min(errors.values())
    for c in sorted(errors):
        if errors[c] <= 1.25 * best + 0.01:
            return c
    return 8


def cut_basic(prep: Prepared, skeleton: Skeleton = SKELETON) -> list[Cut]:
    """One clean cycle of the basic move (at least 2 counts), from the count where it loops best."""
    cycle = max(2, basic_cycle_counts(prep, skeleton))
    total = whole_counts(prep)
    rel = measures.body_relative(prep.positions, prep.rotations, skeleton)
    best: tuple[float, int] | None = None
    for start in range(0, total - cycle + 1):
        if not span_clean(prep, start, cycle):
            continue
        a, b = count_frame(prep, start), count_frame(prep, start + cycle)
        err = measures.seam_error_m(rel[a : b + 1], prep.frames_per_count)
        if best is None or err < best[0]:
            best = (err, start)
    return [] if best is None else [_cut(prep, float(best[1]), cycle, "basic")]


def cut_accents(prep: Prepared, per_eight: int = ACCENTS_PER_EIGHT) -> list[Cut]:
    """2-count accent moves around the sequence's sharpest hits (the hit on their count 1), at most
    ``per_eight`` per eight, where the two counts are clean."""
    out = []
    threshold = hit_threshold(prep)
    s = prep.hit_strength
    total = (len(s) - 1) / 2.0
    for e in range(int(total // 8) + 1):
        k0, k1 = 16 * e, min(len(s), 16 * e + 16)
        order = sorted(range(k0, k1), key=lambda k: (-s[k], k))
        chosen: list[float] = []
        for k in order:
            if s[k] < threshold or len(chosen) >= per_eight:
                break
            hit = k / 2.0
            if hit < 1.0 or any(abs(hit - c) < 2.0 for c in chosen) or not span_clean(prep, hit - 1.0, 2):
                continue
            chosen.append(hit)
            out.append(_cut(prep, hit - 1.0, 2, "accent"))
    return out


def hit_threshold(prep: Prepared) -> float:
    """The hit strength above which a count is a hit in this sequence."""
    s = prep.hit_strength
    return max(measures.HIT_MIN_STRENGTH, float(np.quantile(s, 1.0 - HIT_SHARE))) if len(s) else np.inf


def normalised_span(prep: Prepared, a: int, b: int) -> tuple[np.ndarray, np.ndarray]:
    """Frames ``a..b`` (inclusive) of the sequence, moved to start at the origin facing forward."""
    r, q = segment.normalize_start(prep.root[a : b + 1], prep.rotations[a : b + 1])
    return r, q
