"""Keeping the dancers' bodies on the stage and apart while a move's own travel carries them.

Formations and transitions keep the dancers' marks on the stage and apart (METHOD §3.4, the stage's
clearance); a move's own sideways travel (a grapevine, a side step) is on top of the mark. Where it
would carry a body past the edge or into a neighbour, the move is danced smaller there: its offset
from the mark is scaled down, smoothly, and grows back.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import gaussian_filter1d, minimum_filter1d


def _damp_offsets(
    root: np.ndarray, mark: np.ndarray, off: np.ndarray, scale: np.ndarray, smooth_frames: int
) -> None:
    """Set each dancer's hips to its mark plus its move offset times ``scale`` (N, F), the reductions
    widened and eased over ``smooth_frames`` so a move shrinks and grows back instead of jumping."""
    w = max(1, int(smooth_frames))
    scale = minimum_filter1d(scale, size=2 * w + 1, axis=1, mode="nearest")
    scale = np.minimum(scale, gaussian_filter1d(scale, w / 2.0, axis=1, mode="nearest"))
    root[:, :, 0] = mark[:, :, 0] + scale * off[:, :, 0]
    root[:, :, 2] = mark[:, :, 1] + scale * off[:, :, 1]


def keep_on_stage(
    root: np.ndarray,
    mark: np.ndarray,
    half_width_m: float,
    half_depth_m: float,
    body_radius_m: float,
    smooth_frames: int,
) -> int:
    """Damp a move's own travel where it would carry a dancer's body past the stage edge (a grapevine
    danced on the outermost mark); return the frames touched. ``root`` is changed in place."""
    off = root[:, :, [0, 2]] - mark
    limit = np.array([half_width_m, half_depth_m]) - body_radius_m - 0.02
    pos = mark + off
    over = np.abs(pos) > limit
    if not over.any():
        return 0
    with np.errstate(divide="ignore", invalid="ignore"):
        # the scale that brings the body back to the edge along each axis (0 when the mark is outside)
        room = np.clip(limit - np.abs(mark), 0.0, None)
        need_axis = np.where(over, np.clip(room / np.maximum(np.abs(off), 1e-9), 0.0, 1.0), 1.0)
    scale = need_axis.min(axis=2)
    touched = int((scale < 1.0).any(axis=0).sum())
    _damp_offsets(root, mark, off, scale, smooth_frames)
    return touched


def keep_bodies_apart(root: np.ndarray, mark: np.ndarray, min_dist_m: float, smooth_frames: int) -> int:
    """Damp the moves' own travel where two dancers' bodies would meet; return the frames touched.

    Formations and transitions keep the dancers' marks apart (METHOD §3.4, the stage's clearance),
    but a move's own sideways travel (a grapevine, a side step) can carry two neighbours into each
    other when they dance it toward each other. Where the hips would come closer than ``min_dist_m``
    both dancers' offsets from their marks are scaled down — smoothly, over ``smooth_frames`` — so
    they dance the move smaller there instead of walking through each other. ``root`` (N, F, 3) is
    changed in place; ``mark`` (N, F, 2) is each dancer's place on stage.
    """
    n = root.shape[0]
    if n < 2:
        return 0
    # Each pair's scale assumes both dancers share it; a dancer damped more by another neighbour
    # breaks that (one stops, the other still advances toward its place: RWC_P038, 0.54 m), so the
    # test is repeated on the damped motion until no pair is too close.
    touched = np.zeros(root.shape[1], dtype=bool)
    for _ in range(MAX_PASSES):
        frames = _keep_apart_pass(root, mark, min_dist_m, smooth_frames)
        if frames is None:
            break
        touched |= frames
    return int(touched.sum())


# At most this many passes of keep_bodies_apart over the damped motion (each pass only damps further).
MAX_PASSES = 4


def _keep_apart_pass(
    root: np.ndarray, mark: np.ndarray, min_dist_m: float, smooth_frames: int
) -> np.ndarray | None:
    """One pass of :func:`keep_bodies_apart`: the frames it damped, or None when no pair was too close.

    Only the blocks of frames where two dancers' boxes (their hips' extent over the block) come
    within reach are tested frame by frame (issue 17: 64 dancers over 20 minutes are 2,016 pairs of
    36,000 frames); every frame of a pair that could be too close is in such a block.
    """
    n, n_frames = root.shape[0], root.shape[1]
    off = root[:, :, [0, 2]] - mark
    scale = np.ones(root.shape[:2])
    steps = np.linspace(1.0, 0.0, 9)[1:]
    lo, hi = _block_boxes(root[:, :, [0, 2]])
    reach2 = (min_dist_m + _BOX_MARGIN_M) ** 2
    for i in range(n - 1):
        gap = np.maximum(np.maximum(lo[i + 1 :] - hi[i], lo[i] - hi[i + 1 :]), 0.0)  # (n-i-1, B, 2)
        near = gap[..., 0] ** 2 + gap[..., 1] ** 2 < reach2
        for jj in np.flatnonzero(near.any(axis=1)).tolist():
            j = i + 1 + jj
            frames = (np.flatnonzero(near[jj])[:, None] * _BLOCK + np.arange(_BLOCK)).reshape(-1)
            frames = frames[frames < n_frames]
            rel_mark = mark[i, frames] - mark[j, frames]
            rel_off = off[i, frames] - off[j, frames]
            bad = np.linalg.norm(rel_mark + rel_off, axis=1) < min_dist_m
            if not bad.any():
                continue
            need = np.ones(bad.sum())
            rm, ro = rel_mark[bad], rel_off[bad]
            open_ = np.ones(len(need), dtype=bool)
            for s_try in steps:  # the largest scale that keeps them apart
                ok = open_ & (np.linalg.norm(rm + s_try * ro, axis=1) >= min_dist_m)
                need[ok] = s_try
                open_ &= ~ok
            need[open_] = 0.0
            idx = frames[bad]
            scale[i, idx] = np.minimum(scale[i, idx], need)
            scale[j, idx] = np.minimum(scale[j, idx], need)
    damped = (scale < 1.0).any(axis=0)
    if not damped.any():
        return None
    _damp_offsets(root, mark, off, scale, smooth_frames)
    return np.asarray(damped)


# Frames per block of the pair test's boxes, and the margin (m) on the boxes' reach: far above the
# rounding between a dancer's hips and its mark plus offset.
_BLOCK = 32
_BOX_MARGIN_M = 1e-6


def _block_boxes(xz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each dancer's box per block of ``_BLOCK`` frames: lowest and highest x, z, each (N, B, 2)."""
    n, n_frames = xz.shape[0], xz.shape[1]
    n_blocks = -(-n_frames // _BLOCK)
    padded = np.concatenate([xz, np.repeat(xz[:, -1:], n_blocks * _BLOCK - n_frames, axis=1)], axis=1)
    blocks = padded.reshape(n, n_blocks, _BLOCK, 2)
    return blocks.min(axis=2), blocks.max(axis=2)
