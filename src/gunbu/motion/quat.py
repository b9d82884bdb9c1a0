"""Quaternion maths on whole numpy arrays (x, y, z, w, as everywhere in Gunbu) for the hot paths.

scipy's :class:`~scipy.spatial.transform.Rotation` is the reference and is used everywhere a few
rotations are composed; but the baker composes rotations for every frame of every joint of every
dancer, where building a ``Rotation`` per call and its per-element products cost about a microsecond
an element (issue 16: a quarter of a 4-minute show's bake). These are the same formulas as scipy's
(Hamilton products, the rotation-vector exponential and logarithm, Shepperd's matrix conversion),
as numpy expressions over arrays of any leading shape; tests/motion/test_quat.py checks each one
against scipy.
"""

from __future__ import annotations

import numpy as np


def mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The Hamilton product ``a * b`` (apply ``b`` first), (..., 4) broadcast."""
    ax, ay, az, aw = np.moveaxis(np.asarray(a, dtype=float), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b, dtype=float), -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def inv(q: np.ndarray) -> np.ndarray:
    """The inverse of unit quaternions (the conjugate)."""
    out = np.array(q, dtype=float, copy=True)
    out[..., :3] *= -1.0
    return out


def normalize(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    out: np.ndarray = q / np.sqrt(np.einsum("...k,...k->...", q, q))[..., None]
    return out


def to_rotvec(q: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3) of the shortest way round (angle in [0, π])."""
    q = np.asarray(q, dtype=float)
    q = np.where(q[..., 3:] < 0, -q, q)
    v = q[..., :3]
    s = np.sqrt(np.einsum("...k,...k->...", v, v))
    angle = 2.0 * np.arctan2(s, q[..., 3])
    small = angle <= 1e-3
    # angle / sin(angle / 2), its Taylor series near zero (as scipy)
    a2 = angle * angle
    scale = np.where(small, 2.0 + a2 / 12.0 + 7.0 * a2 * a2 / 2880.0, angle / np.where(small, 1.0, s))
    out: np.ndarray = scale[..., None] * v
    return out


def from_rotvec(v: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4) of rotation vectors (..., 3)."""
    v = np.asarray(v, dtype=float)
    angle = np.sqrt(np.einsum("...k,...k->...", v, v))
    small = angle <= 1e-3
    a2 = angle * angle
    scale = np.where(
        small, 0.5 - a2 / 48.0 + a2 * a2 / 3840.0, np.sin(0.5 * angle) / np.where(small, 1.0, angle)
    )
    out = np.empty((*v.shape[:-1], 4))
    out[..., :3] = scale[..., None] * v
    out[..., 3] = np.cos(0.5 * angle)
    return out


def to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of quaternions (..., 4), normalised first."""
    return np.moveaxis(matrix_entries(q), (0, 1), (-2, -1))


def matrix_entries(q: np.ndarray) -> np.ndarray:
    """:func:`to_matrix` laid out entry-major, (3, 3, ...): each entry one contiguous array."""
    x, y, z, w = np.ascontiguousarray(np.moveaxis(np.asarray(q, dtype=float), -1, 0))
    norm = np.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    xx, yy, zz, ww = x * x, y * y, z * z, w * w
    xy, zw, xz, yw, yz, xw = x * y, z * w, x * z, y * w, y * z, x * w
    m = np.empty((3, 3, *x.shape))
    m[0, 0] = xx - yy - zz + ww
    m[1, 0] = 2 * (xy + zw)
    m[2, 0] = 2 * (xz - yw)
    m[0, 1] = 2 * (xy - zw)
    m[1, 1] = -xx + yy - zz + ww
    m[2, 1] = 2 * (yz + xw)
    m[0, 2] = 2 * (xz + yw)
    m[1, 2] = 2 * (yz - xw)
    m[2, 2] = -xx - yy + zz + ww
    return m


def from_matrix(m: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4) of rotation matrices (..., 3, 3) (Shepperd's method, as scipy)."""
    m = np.asarray(m, dtype=float)
    d = np.stack([m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]], axis=-1)
    tr = d.sum(axis=-1)
    choice = np.argmax(np.concatenate([d, tr[..., None]], axis=-1), axis=-1)
    q = np.empty((*m.shape[:-2], 4))
    # The largest of w, x, y, z is computed from the diagonal, the others from the off-diagonals.
    for i in range(3):
        sel = choice == i
        if not sel.any():
            continue
        j, k = (i + 1) % 3, (i + 2) % 3
        ms = m[sel]
        qs = np.empty((len(ms), 4))
        qs[:, i] = 1 - tr[sel] + 2 * ms[:, i, i]
        qs[:, j] = ms[:, j, i] + ms[:, i, j]
        qs[:, k] = ms[:, k, i] + ms[:, i, k]
        qs[:, 3] = ms[:, k, j] - ms[:, j, k]
        q[sel] = qs
    sel = choice == 3
    if sel.any():
        ms = m[sel]
        q[sel, 0] = ms[:, 2, 1] - ms[:, 1, 2]
        q[sel, 1] = ms[:, 0, 2] - ms[:, 2, 0]
        q[sel, 2] = ms[:, 1, 0] - ms[:, 0, 1]
        q[sel, 3] = 1 + tr[sel]
    return normalize(q)


def apply(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Vectors (..., 3) rotated by quaternions (..., 4), broadcast."""
    q = np.asarray(q, dtype=float)
    u, w = q[..., :3], q[..., 3:]
    t = 2.0 * np.cross(u, v)
    out: np.ndarray = v + w * t + np.cross(u, t)
    return out
