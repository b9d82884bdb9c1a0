"""The VMD (Vocaloid Motion Data) file: MikuMikuDance's motion and camera format.

Layout (little-endian; the format's published description, e.g. the Kaitai Struct ``mmd_vmd``
spec): a 30-byte signature ``Vocaloid Motion Data 0002``, the 20-byte model name (Shift-JIS, NUL
padded), then counted sections — bone keys (111 bytes: 15-byte name, frame, position 3 × f32,
rotation quaternion xyzw 4 × f32, 64 bytes of Bézier interpolation), morph keys, camera keys
(61 bytes: frame, distance, target position, rotation xyz radians, 24 bytes of interpolation, view
angle in degrees, perspective flag), light keys and self-shadow keys. The bone and camera records
are written as numpy structured arrays, one ``tobytes`` per section.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gunbu.errors import InputError

SIGNATURE = b"Vocaloid Motion Data 0002"
# Bézier control points (x1, y1, x2, y2) on a 0..127 grid: on the diagonal, the curve is linear.
LINEAR_LOW, LINEAR_HIGH = 20, 107

BONE_KEY = np.dtype(
    [("name", "S15"), ("frame", "<u4"), ("position", "<f4", 3), ("rotation", "<f4", 4), ("curve", "u1", 64)]
)
CAMERA_KEY = np.dtype(
    [
        ("frame", "<u4"),
        ("distance", "<f4"),
        ("target", "<f4", 3),
        ("rotation", "<f4", 3),
        ("curve", "u1", 24),
        ("fov", "<u4"),
        ("orthographic", "u1"),
    ]
)
assert BONE_KEY.itemsize == 111 and CAMERA_KEY.itemsize == 61


def sjis(text: str, size: int) -> bytes:
    """``text`` in Shift-JIS, NUL padded to ``size`` bytes (MMD's names)."""
    raw = text.encode("shift_jis")
    if len(raw) > size:
        raise InputError(f"{text!r} is {len(raw)} bytes in Shift-JIS; a VMD name holds at most {size}")
    return raw.ljust(size, b"\0")


def bone_curve(x1: int, y1: int, x2: int, y2: int) -> np.ndarray:
    """The 64 interpolation bytes of a bone key whose X, Y, Z and rotation share one curve.

    The first 16 bytes are x1, y1, x2, y2 of the X, Y, Z and rotation curves (4 each, grouped by
    control point); MMD repeats them in three more rows, each shifted one byte."""
    row = np.repeat(np.array([x1, y1, x2, y2], dtype=np.uint8), 4)
    return np.concatenate([np.concatenate([row[r:], np.zeros(r, np.uint8)]) for r in range(4)])


BONE_CURVE = bone_curve(LINEAR_LOW, LINEAR_LOW, LINEAR_HIGH, LINEAR_HIGH)
# Camera curves: x1, x2, y1, y2 for X, Y, Z, rotation, distance and view angle.
CAMERA_CURVE = np.tile(np.array([LINEAR_LOW, LINEAR_HIGH, LINEAR_LOW, LINEAR_HIGH], np.uint8), 6)


@dataclass(frozen=True)
class CameraKeys:
    """Camera keys: frames (K,), distance (K,) (negative: in front of the target), target (K, 3),
    rotation (K, 3) radians, view angle (K,) degrees — MMD's own axes and units."""

    frames: np.ndarray
    distance: np.ndarray
    target: np.ndarray
    rotation: np.ndarray
    fov_deg: np.ndarray


def bone_records(
    name: str,
    frames: np.ndarray,
    position: np.ndarray,
    rotation: np.ndarray,
    curves: np.ndarray | None = None,
) -> np.ndarray:
    """One bone's keys as VMD records; ``curves`` (K, 4) are each key's Bézier control points (the
    curve from the key before into it), linear when omitted."""
    rec = np.zeros(len(frames), dtype=BONE_KEY)
    rec["name"] = sjis(name, 15)
    rec["frame"] = frames
    rec["position"] = position
    rec["rotation"] = rotation
    if curves is None:
        rec["curve"] = BONE_CURVE
    else:
        # a few distinct curves among many keys: build each once
        distinct, which = np.unique(np.asarray(curves, dtype=int).reshape(-1, 4), axis=0, return_inverse=True)
        table = np.array([bone_curve(*map(int, c)) for c in distinct], dtype=np.uint8).reshape(-1, 64)
        rec["curve"] = table[which.ravel()]
    return rec


def camera_records(keys: CameraKeys) -> np.ndarray:
    rec = np.zeros(len(keys.frames), dtype=CAMERA_KEY)
    rec["frame"] = keys.frames
    rec["distance"] = keys.distance
    rec["target"] = keys.target
    rec["rotation"] = keys.rotation
    rec["curve"] = CAMERA_CURVE
    rec["fov"] = keys.fov_deg
    return rec


def write_vmd(
    path: str | Path,
    model_name: str,
    bones: np.ndarray | None = None,
    camera: CameraKeys | None = None,
) -> Path:
    """Write a VMD file of bone records (:func:`bone_records`, concatenated) and/or camera keys."""
    bones = np.zeros(0, dtype=BONE_KEY) if bones is None else bones
    cams = np.zeros(0, dtype=CAMERA_KEY) if camera is None else camera_records(camera)
    parts = [
        SIGNATURE.ljust(30, b"\0"),
        sjis(model_name, 20),
        struct.pack("<I", len(bones)),
        bones.astype(BONE_KEY, copy=False).tobytes(),
        struct.pack("<I", 0),  # morph keys
        struct.pack("<I", len(cams)),
        cams.tobytes(),
        struct.pack("<I", 0),  # light keys
        struct.pack("<I", 0),  # self-shadow keys
    ]
    out = Path(path)
    try:
        out.write_bytes(b"".join(parts))
    except OSError as exc:
        raise InputError(f"{out}: cannot write the VMD file ({exc.strerror or exc})") from None
    return out
