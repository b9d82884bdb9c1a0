"""Key reduction: the frames of a bone track that MMD's interpolation cannot do without.

MMD reads a bone between two keys by lerping the position and slerping the rotation at a fraction
of the way that a Bézier curve of the later key gives for the fraction of the time elapsed (the
curve eases in and out along the same straight path). A frame can be dropped when that reproduces
it within a tolerance with one of a few curves (:data:`CURVES`: linear, and easing in, out or both;
dance moves slow down at their extremes, where an eased segment spans a whole swing). The keys are
chosen the way Ramer–Douglas–Peucker simplifies a polyline: start from the first and last frame and,
pass by pass, give each segment its best curve and add the worst-reproduced frame of every segment
that still errs by more than the tolerance. A pass works on the whole track at once (numpy over all
frames), so a four-minute track takes ~20 passes; a pass measures only the segments the previous one split.
"""

from __future__ import annotations

import numpy as np

Curve = tuple[int, int, int, int]

# Bézier control points (x1, y1, x2, y2) on MMD's 0..127 grid; the first is the linear curve.
CURVES: tuple[Curve, ...] = (
    (20, 20, 107, 107),  # linear
    (42, 0, 85, 127),  # ease in and out
    (42, 0, 107, 107),  # ease in
    (20, 20, 85, 127),  # ease out
)


def curve_fraction(curve: tuple[int, int, int, int], u: np.ndarray) -> np.ndarray:
    """The fraction of the way at time fractions ``u`` along a Bézier curve from (0, 0) to (1, 1)."""
    x1, y1, x2, y2 = (c / 127.0 for c in curve)
    s = np.linspace(0.0, 1.0, 513)
    a, b, c = 3 * (1 - s) ** 2 * s, 3 * (1 - s) * s**2, s**3
    # x(s) is increasing for control points inside the unit square: invert it by table
    return np.interp(u, a * x1 + b * x2 + c, a * y1 + b * y2 + c)


class _Slerp:
    """Slerp between rows of unit quaternions ``q0`` and ``q1`` (N, 4), the shorter way round, set up
    once for reading at several fractions (one per curve)."""

    def __init__(self, q0: np.ndarray, q1: np.ndarray) -> None:
        dot = np.einsum("ij,ij->i", q0, q1)
        self.q0, self.q1 = q0, np.where(dot[:, None] < 0, -q1, q1)
        self.theta = np.arccos(np.clip(np.abs(dot), -1.0, 1.0))
        sin = np.sin(self.theta)
        self.near = sin < 1e-9  # (almost) the same rotation: the weights tend to 1 − u and u
        self.safe = np.where(self.near, 1.0, sin)

    def at(self, u: np.ndarray) -> np.ndarray:
        w0 = np.where(self.near, 1.0 - u, np.sin((1.0 - u) * self.theta) / self.safe)
        w1 = np.where(self.near, u, np.sin(u * self.theta) / self.safe)
        out = w0[:, None] * self.q0 + w1[:, None] * self.q1
        return out / np.linalg.norm(out, axis=1, keepdims=True)


def slerp_quaternions(q0: np.ndarray, q1: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Rows of unit quaternions (N, 4) slerped at fractions ``u`` (N,), the shorter way round."""
    return _Slerp(q0, q1).at(u)


def _errors_at(
    position: np.ndarray,
    rotation: np.ndarray,
    frames: np.ndarray,
    spans: tuple[np.ndarray, np.ndarray],
    tolerances: tuple[float, float],
    curves: tuple[Curve, ...],
) -> np.ndarray:
    """(len(curves), len(frames)) errors of ``frames``, each read between the keys ``spans`` =
    (previous key, next key) of its segment with each of ``curves``, in units of ``tolerances``
    (max of distance / position_tol and angle / angle_tol); a frame on its previous key errs by 0."""
    prev, nxt = spans
    u = (frames - prev) / np.maximum(nxt - prev, 1)
    position_tol, angle_tol_rad = tolerances
    out = np.empty((len(curves), len(frames)))
    slerp, target = _Slerp(rotation[prev], rotation[nxt]), rotation[frames]
    moves = np.isfinite(position_tol)  # bones that only turn have no position error
    p0, p1, p = (position[prev], position[nxt], position[frames]) if moves else (None, None, None)
    for i, curve in enumerate(curves):
        w = u if curve == CURVES[0] else curve_fraction(curve, u)  # the linear curve is the identity
        cos_half = np.clip(np.abs(np.einsum("ij,ij->i", slerp.at(w), target)), 0.0, 1.0)
        out[i] = 2.0 * np.arccos(cos_half) / angle_tol_rad
        if p0 is not None and p1 is not None:
            pos = p0 * (1.0 - w)[:, None] + p1 * w[:, None]
            np.maximum(out[i], np.linalg.norm(pos - p, axis=1) / position_tol, out=out[i])
    return out


def _segments(starts: np.ndarray, ends: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The frames of segments [start, end) in order, each frame's segment (an index of ``starts``),
    and where each segment's frames begin in that list."""
    lengths = ends - starts
    offsets = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    group = np.repeat(np.arange(len(starts)), lengths)
    frames = np.arange(int(lengths.sum())) - offsets[group] + starts[group]
    return frames, group, offsets


def _best_curves(
    position: np.ndarray,
    rotation: np.ndarray,
    starts: np.ndarray,
    ends: np.ndarray,
    tolerances: tuple[float, float],
    curves: tuple[Curve, ...],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For the segments between keys ``starts`` and ``ends``: their frames, each frame's error with
    its segment's best curve, and that curve (the one whose worst frame errs least; the first on ties)
    per segment."""
    frames, group, offsets = _segments(starts, ends)
    errors = _errors_at(position, rotation, frames, (starts[group], ends[group]), tolerances, curves)
    if len(curves) == 1:
        return frames, errors[0], np.zeros(len(starts), dtype=int)
    best = np.argmin(np.maximum.reduceat(errors, offsets, axis=1), axis=0)
    return frames, errors[best[group], np.arange(len(frames))], best


def interpolation_error(
    position: np.ndarray,
    rotation: np.ndarray,
    keys: np.ndarray,
    tolerances: tuple[float, float],
    curves: tuple[Curve, ...] = CURVES,
) -> tuple[np.ndarray, np.ndarray]:
    """Every frame's error (in ``tolerances``: position, angle in radians) when each segment between
    ``keys`` (sorted frame indices, the first and last frames among them) takes its best of
    ``curves``, and the curve index of every key (the curve into it; 0 for the first)."""
    n = len(rotation)
    if len(keys) < 2:
        return np.zeros(n), np.zeros(len(keys), dtype=int)
    err = np.zeros(n)  # the last frame is a key: it errs by 0
    frames, seg_err, best = _best_curves(position, rotation, keys[:-1], keys[1:], tolerances, curves)
    err[frames] = seg_err
    return err, np.concatenate([[0], best])


def reduce_keys(
    position: np.ndarray,
    rotation: np.ndarray,
    position_tol: float,
    angle_tol_rad: float,
    curves: tuple[Curve, ...] = CURVES,
) -> tuple[np.ndarray, np.ndarray]:
    """The frame indices to key, and each key's curve (an index of ``curves``), so that MMD's
    interpolation errs by at most the tolerances everywhere.

    ``position`` (F, 3) and ``rotation`` (F, 4, unit quaternions with continuous signs) are the
    track at every frame. The first and last frames are always keys. A pass measures only the
    segments the last pass split (a segment between the same two keys errs the same as before).
    """
    n = len(rotation)
    if n <= 2:
        return np.arange(n), np.zeros(n, dtype=int)
    tolerances = (position_tol, angle_tol_rad)
    is_key = np.zeros(n, dtype=bool)
    is_key[[0, n - 1]] = True
    curve_into = np.zeros(n, dtype=int)  # at each key, the curve of the segment that ends there
    starts, ends = np.array([0]), np.array([n - 1])
    while len(starts):
        frames, err, best = _best_curves(position, rotation, starts, ends, tolerances, curves)
        curve_into[ends] = best
        _, group, offsets = _segments(starts, ends)
        worst = np.maximum.reduceat(err, offsets)
        split = np.flatnonzero(worst > 1.0)
        if len(split) == 0:
            break
        # the worst frame of each segment that errs (the first of equals)
        hit = np.flatnonzero((err == worst[group]) & (worst[group] > 1.0))
        _, first = np.unique(group[hit], return_index=True)
        new = frames[hit[first]]
        is_key[new] = True
        starts = np.concatenate([starts[split], new])
        ends = np.concatenate([new, ends[split]])
        order = np.argsort(starts, kind="stable")
        starts, ends = starts[order], ends[order]
    keys = np.flatnonzero(is_key)
    return keys, np.concatenate([[0], curve_into[keys[1:]]])
