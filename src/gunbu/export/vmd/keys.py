"""Key reduction: the frames of a bone track that MMD's interpolation cannot do without.

MMD reads a bone between two keys by lerping the position and slerping the rotation at a fraction
of the way that a Bézier curve of the later key gives for the fraction of the time elapsed (the
curve eases in and out along the same straight path). A frame can be dropped when that reproduces
it within a tolerance with one of a few curves (:data:`CURVES`: linear, and easing in, out or both;
dance moves slow down at their extremes, where an eased segment spans a whole swing). The keys are
chosen the way Ramer–Douglas–Peucker simplifies a polyline: start from the first and last frame and,
pass by pass, give each segment its best curve and add the worst-reproduced frame of every segment
that still errs by more than the tolerance. A pass works on the whole track at once (numpy over all
frames), so a four-minute track takes ~20 passes.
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


def slerp_quaternions(q0: np.ndarray, q1: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Rows of unit quaternions (N, 4) slerped at fractions ``u`` (N,), the shorter way round."""
    dot = np.einsum("ij,ij->i", q0, q1)
    q1 = np.where(dot[:, None] < 0, -q1, q1)
    theta = np.arccos(np.clip(np.abs(dot), -1.0, 1.0))
    sin = np.sin(theta)
    near = sin < 1e-9  # (almost) the same rotation: the weights tend to 1 − u and u
    safe = np.where(near, 1.0, sin)
    w0 = np.where(near, 1.0 - u, np.sin((1.0 - u) * theta) / safe)
    w1 = np.where(near, u, np.sin(u * theta) / safe)
    out = w0[:, None] * q0 + w1[:, None] * q1
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def _frame_errors(
    position: np.ndarray,
    rotation: np.ndarray,
    keys: np.ndarray,
    tolerances: tuple[float, float],
    curves: tuple[Curve, ...],
) -> np.ndarray:
    """(curves, frames): each frame's error read from the keys around it with each curve, in
    tolerances (max of distance / position_tol and angle / angle_tol); keys err by 0."""
    n = len(rotation)
    span = np.diff(keys)  # keys are sorted and distinct: each frame but the last has a segment
    prev = np.append(np.repeat(keys[:-1], span), n - 1)
    nxt = np.append(np.repeat(keys[1:], span), n - 1)
    u = np.append((np.arange(n - 1) - prev[:-1]) / np.repeat(span, span), 0.0)
    position_tol, angle_tol_rad = tolerances
    out = np.empty((len(curves), n))
    for i, curve in enumerate(curves):
        w = u if curve == CURVES[0] else curve_fraction(curve, u)  # the linear curve is the identity
        q = slerp_quaternions(rotation[prev], rotation[nxt], w)
        cos_half = np.clip(np.abs(np.einsum("ij,ij->i", q, rotation)), 0.0, 1.0)
        out[i] = 2.0 * np.arccos(cos_half) / angle_tol_rad
        if np.isfinite(position_tol):  # bones that only turn have no position error
            pos = position[prev] * (1.0 - w)[:, None] + position[nxt] * w[:, None]
            np.maximum(out[i], np.linalg.norm(pos - position, axis=1) / position_tol, out=out[i])
    return out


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
    errors = _frame_errors(position, rotation, keys, tolerances, curves)
    if len(curves) == 1:
        return errors[0], np.zeros(len(keys), dtype=int)
    worst = np.maximum.reduceat(errors[:, : n - 1], keys[:-1], axis=1)  # (curves, segments)
    best = np.argmin(worst, axis=0)
    segment = np.append(np.repeat(np.arange(len(keys) - 1), np.diff(keys)), len(keys) - 2)
    chosen = errors[best[segment], np.arange(n)]
    return chosen, np.concatenate([[0], best])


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
    track at every frame. The first and last frames are always keys.
    """
    n = len(rotation)
    if n <= 2:
        return np.arange(n), np.zeros(n, dtype=int)
    keys = np.array([0, n - 1])
    while True:
        err, chosen = interpolation_error(position, rotation, keys, (position_tol, angle_tol_rad), curves)
        bad = np.flatnonzero(err > 1.0)
        if len(bad) == 0:
            return keys, chosen
        # the worst frame of each segment that errs: sort the bad frames by segment, worst first
        segment = np.searchsorted(keys, bad, side="right")
        order = np.lexsort((-err[bad], segment))
        first = np.concatenate([[True], segment[order][1:] != segment[order][:-1]])
        keys = np.sort(np.concatenate([keys, bad[order][first]]))  # bad frames are never keys
