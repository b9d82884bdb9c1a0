"""Key reduction: the frames of a bone track that linear interpolation cannot do without.

MMD reads a bone between two keys by interpolating each position coordinate and slerping the
rotation along the key's Bézier curves; Gunbu writes the linear curve, so a frame can be dropped when
the lerp/slerp between the kept keys around it reproduces it within a tolerance. The keys are chosen
the way Ramer–Douglas–Peucker simplifies a polyline: start from the first and last frame and, pass by
pass, add the worst-reproduced frame of every segment that errs by more than the tolerance. A pass
works on the whole track at once (numpy over all frames), so a four-minute track takes ~20 passes.
"""

from __future__ import annotations

import numpy as np


def slerp_quaternions(q0: np.ndarray, q1: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Rows of unit quaternions (N, 4) slerped at fractions ``u`` (N,), the shorter way round."""
    dot = np.einsum("ij,ij->i", q0, q1)
    q1 = np.where(dot[:, None] < 0, -q1, q1)
    dot = np.abs(dot)
    theta = np.arccos(np.clip(dot, -1.0, 1.0))
    sin = np.sin(theta)
    near = sin < 1e-9  # (almost) the same rotation: the weights tend to 1 − u and u
    safe = np.where(near, 1.0, sin)
    w0 = np.where(near, 1.0 - u, np.sin((1.0 - u) * theta) / safe)
    w1 = np.where(near, u, np.sin(u * theta) / safe)
    out = w0[:, None] * q0 + w1[:, None] * q1
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def interpolation_error(
    position: np.ndarray, rotation: np.ndarray, keys: np.ndarray, position_tol: float, angle_tol_rad: float
) -> np.ndarray:
    """Every frame's error when read from the ``keys`` (sorted frame indices) around it, in
    tolerances: max(distance / position_tol, angle / angle_tol); the keys themselves err by 0."""
    frames = np.arange(len(rotation))
    after = np.minimum(np.searchsorted(keys, frames, side="left"), len(keys) - 1)
    nxt = keys[after]
    prev = keys[np.maximum(np.searchsorted(keys, frames, side="right") - 1, 0)]
    span = nxt - prev
    u = np.divide(frames - prev, span, out=np.zeros(len(frames)), where=span > 0)
    pos = position[prev] * (1.0 - u)[:, None] + position[nxt] * u[:, None]
    err = np.linalg.norm(pos - position, axis=1) / position_tol
    q = slerp_quaternions(rotation[prev], rotation[nxt], u)
    cos_half = np.clip(np.abs(np.einsum("ij,ij->i", q, rotation)), 0.0, 1.0)
    return np.maximum(err, 2.0 * np.arccos(cos_half) / angle_tol_rad)


def reduce_keys(
    position: np.ndarray, rotation: np.ndarray, position_tol: float, angle_tol_rad: float
) -> np.ndarray:
    """The frame indices to key so that interpolation errs by at most the tolerances everywhere.

    ``position`` (F, 3) and ``rotation`` (F, 4, unit quaternions with continuous signs) are the
    track at every frame. The first and last frames are always keys.
    """
    n = len(rotation)
    if n <= 2:
        return np.arange(n)
    keys = np.array([0, n - 1])
    while True:
        err = interpolation_error(position, rotation, keys, position_tol, angle_tol_rad)
        bad = np.flatnonzero(err > 1.0)
        if len(bad) == 0:
            return keys
        # the worst frame of each segment that errs: sort the bad frames by segment, worst first
        segment = np.searchsorted(keys, bad, side="right")
        order = np.lexsort((-err[bad], segment))
        first = np.concatenate([[True], segment[order][1:] != segment[order][:-1]])
        keys = np.union1d(keys, bad[order][first])
