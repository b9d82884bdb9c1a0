"""The move store's folder layout and frame encoding: quantised takes plus a table of moves cut from them.

Layout of a store folder (``gunbu/data/moves/aist/`` for the AIST++ library):

- ``frames.npy`` — int16 (N, 3 + 3·J): per frame of every kept take, the hips position in
  millimetres, then each joint's local rotation as a rotation vector in units of π/32767 rad
  (|v| ≤ π, so every rotation fits; the quantisation step is 0.0055°).
- ``contacts.npy`` — uint8 (N,): bit 0 the left foot is planted, bit 1 the right.
- ``moves.json`` — ``gunbu.move-store/1``: the joint names, fps, the takes (name, first row, frames,
  tempo) and the moves as columns (one list per field, quick to parse): name, take, first frame in
  the take, frames, counts, tempo, hits and tags (:class:`~gunbu.motion.clip.MoveTags`, a column
  per field);
- ``info.json`` — the build's measures of each move (kind, eight, excursion, …), read on demand.

Moves overlap freely (an eight and its halves share their frames), so each captured frame is stored
once. Reading and writing: :mod:`gunbu.motion.movestore`; the store in memory:
:mod:`gunbu.motion.movestore_table`.
"""

from __future__ import annotations

import numpy as np

STORE_FORMAT = "gunbu.move-store/1"
ROT_UNIT_RAD = np.pi / 32767.0
ROOT_UNIT_M = 0.001
FRAMES_FILE = "frames.npy"
CONTACTS_FILE = "contacts.npy"
MOVES_FILE = "moves.json"
INFO_FILE = "info.json"


def quantise_rotations(rotations: np.ndarray) -> np.ndarray:
    """Local quaternions (T, J, 4) xyzw → int16 rotation vectors (T, J, 3)."""
    q = np.asarray(rotations, dtype=float)
    q = np.where(q[..., 3:4] < 0, -q, q)  # w >= 0: the rotation vector of the short way, |v| <= π
    xyz = q[..., :3]
    s = np.linalg.norm(xyz, axis=-1)
    angle = 2.0 * np.arctan2(s, q[..., 3])
    with np.errstate(invalid="ignore", divide="ignore"):
        k = np.where(s > 1e-12, angle / np.maximum(s, 1e-300), 2.0)
    v = xyz * k[..., None]
    return np.asarray(np.clip(np.round(v / ROT_UNIT_RAD), -32767, 32767).astype(np.int16))


def dequantise_rotations(rotvec_q: np.ndarray) -> np.ndarray:
    """int16 rotation vectors (..., 3) → unit quaternions (..., 4) xyzw (w >= 0), vectorised."""
    v = rotvec_q.astype(np.float64)
    v *= ROT_UNIT_RAD
    angle = np.sqrt(np.einsum("...i,...i->...", v, v))
    half = 0.5 * angle
    # sin(θ/2)/θ, → 1/2 as θ → 0 (a rotation vector of zero is the identity).
    k = np.sin(half)
    np.divide(k, angle, out=k, where=angle > 1e-9)
    k[angle <= 1e-9] = 0.5
    out = np.empty((*v.shape[:-1], 4))
    np.multiply(v, k[..., None], out=out[..., :3])
    np.cos(half, out=out[..., 3])
    return out


def decode_frames(frames_q: np.ndarray, n_joints: int) -> tuple[np.ndarray, np.ndarray]:
    """Stored rows (N, 3 + 3J) int16 → hips positions (N, 3) m and local rotations (N, J, 4) xyzw."""
    root = frames_q[:, :3].astype(np.float64) * ROOT_UNIT_M
    rot = dequantise_rotations(frames_q[:, 3:].reshape(-1, n_joints, 3))
    return root, rot
