"""A standard-proportion MMD model, posed from a VMD read by pypmxvmd (not by Gunbu's writer).

The model has the standard bones of an MMD character with Gunbu's dancer's proportions and the
standard A-pose arms, in MMD's units and axes (left-handed, 1 unit = 8 cm, facing −z). Its forward
kinematics is written here from MMD's rules (a key's position is an offset from the bone's rest
place in its parent's frame, its rotation turns the bone about its parent's axes), independently of
``gunbu.export.vmd``: the round-trip tests compare its joints with the BVH's.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from gunbu.motion import SKELETON

UNIT_M = 0.08
A_POSE_DEG = 35.0

# bone: (parent, the Gunbu joint its rest place is, or a (joint, A-pose arm length) for the arms)
PARENTS = {
    "センター": None,
    "グルーブ": "センター",
    "下半身": "グルーブ",
    "上半身": "グルーブ",
    "上半身2": "上半身",
    "首": "上半身2",
    "頭": "首",
    "左足ＩＫ": None,
    "右足ＩＫ": None,
}
# 上半身 turns about the waist, as 下半身 does (the standard models' layout)
JOINT_OF = {"センター": "hips", "グルーブ": "hips", "下半身": "hips", "上半身": "hips"}
JOINT_OF.update({"上半身2": "upperChest", "首": "neck", "頭": "head"})
for side, s in (("left", "左"), ("right", "右")):
    PARENTS.update({f"{s}肩": "上半身2", f"{s}腕": f"{s}肩", f"{s}ひじ": f"{s}腕", f"{s}手首": f"{s}ひじ"})
    PARENTS.update({f"{s}足": "下半身", f"{s}ひざ": f"{s}足", f"{s}足首": f"{s}ひざ"})
    JOINT_OF.update({f"{s}肩": f"{side}Shoulder", f"{s}腕": f"{side}UpperArm", f"{s}足": f"{side}UpperLeg"})
    JOINT_OF.update({f"{s}ひざ": f"{side}LowerLeg", f"{s}足首": f"{side}Foot", f"{s}足ＩＫ": f"{side}Foot"})


def rest_positions() -> dict[str, np.ndarray]:
    """Every bone's rest place in MMD units and axes: Gunbu's T-pose joints, the arms sloped down."""
    hips = SKELETON.standing_hips_height_m
    rest = SKELETON.fk(np.array([[0.0, hips, 0.0]]), SKELETON.identity_rotations(1))[0]
    out = {b: rest[SKELETON.index(j)] for b, j in JOINT_OF.items()}
    for side, s in (("left", "左"), ("right", "右")):
        down = Rotation.from_euler("z", (-1 if side == "left" else 1) * A_POSE_DEG, degrees=True)
        elbow = SKELETON.offsets_m[SKELETON.index(f"{side}LowerArm")]
        wrist = SKELETON.offsets_m[SKELETON.index(f"{side}Hand")]
        out[f"{s}ひじ"] = out[f"{s}腕"] + down.apply(elbow)
        out[f"{s}手首"] = out[f"{s}ひじ"] + down.apply(wrist)
    return {b: p * np.array([1.0, 1.0, -1.0]) / UNIT_M for b, p in out.items()}


def bezier(curve: np.ndarray, u: np.ndarray) -> np.ndarray:
    """MMD's interpolation curve (x1, y1, x2, y2 on 0..127) at time fractions ``u``: solve
    x(s) = u by bisection, return y(s)."""
    x1, y1, x2, y2 = (np.asarray(curve, dtype=float) / 127.0).T

    def along(p1: np.ndarray, p2: np.ndarray, s: np.ndarray) -> np.ndarray:
        return 3 * (1 - s) ** 2 * s * p1 + 3 * (1 - s) * s**2 * p2 + s**3

    lo, hi = np.zeros_like(u), np.ones_like(u)
    for _ in range(40):
        mid = (lo + hi) / 2
        below = along(x1, x2, mid) < u
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    return along(y1, y2, (lo + hi) / 2)


def raw_rotations(path: Path) -> np.ndarray:
    """The bone keys' rotation quaternions (K, 4) xyzw in file order, read with ``struct`` from the
    format's published layout (a 30-byte signature, a 20-byte model name, a count, then 111-byte
    records: 15-byte name, frame, 3 floats, 4 floats, 64 bytes)."""
    data = Path(path).read_bytes()
    (count,) = struct.unpack_from("<I", data, 50)
    return np.array([struct.unpack_from("<4f", data, 54 + 111 * i + 31) for i in range(count)], dtype=float)


def read_keys(path: Path) -> dict[str, tuple[np.ndarray, np.ndarray, Rotation, np.ndarray]]:
    """Each bone's keys from pypmxvmd: frames, positions, rotations and the interpolation curves into
    each key (K, 4 channels X Y Z R, 4 control values x1 y1 x2 y2).

    pypmxvmd hands rotations over as Euler angles (degrees; roll x, pitch y, yaw z composed as
    z · y · x), which lose the rotation at gimbal lock (pitch ±90°, e.g. an elbow bent square), so
    the rotations are the file's own quaternions (:func:`raw_rotations`), checked against
    pypmxvmd's angles everywhere else."""
    import pypmxvmd

    motion = pypmxvmd.load_vmd(str(path))
    quats = raw_rotations(path)
    assert len(quats) == len(motion.bone_frames)
    for f, q in zip(motion.bone_frames, quats, strict=True):
        if abs(abs(f.rotation[1]) - 90.0) > 1.0:  # a degree away from gimbal lock the readings agree
            euler = Rotation.from_euler("ZYX", f.rotation[::-1], degrees=True)
            assert (euler * Rotation.from_quat(q).inv()).magnitude() < 1e-4, f.bone_name
    by_bone: dict[str, list] = {}
    for f, q in zip(motion.bone_frames, quats, strict=True):
        by_bone.setdefault(f.bone_name, []).append((f, q))
    out = {}
    for name, pairs in by_bone.items():
        pairs.sort(key=lambda fq: fq[0].frame_number)
        t = np.array([f.frame_number for f, _ in pairs], dtype=float)
        pos = np.array([f.position for f, _ in pairs], dtype=float)
        rot = Rotation.from_quat([q for _, q in pairs])
        curves = np.array([f.interpolation for f, _ in pairs], dtype=float).reshape(-1, 4, 4)
        out[name] = (t, pos, rot, curves)
    return out


def sample(
    keys: tuple[np.ndarray, np.ndarray, Rotation, np.ndarray], n_frames: int
) -> tuple[np.ndarray, Rotation]:
    """A bone's pose at every frame: between two keys, each position coordinate lerped and the
    rotation slerped at the fraction the later key's curve gives (held outside the keys)."""
    t, pos, rot, curves = keys
    frames = np.clip(np.arange(n_frames, dtype=float), t[0], t[-1])
    if len(t) == 1:
        return np.tile(pos[0], (n_frames, 1)), Rotation.from_quat(np.tile(rot.as_quat(), (n_frames, 1)))
    seg = np.clip(np.searchsorted(t, frames, side="right") - 1, 0, len(t) - 2)
    u = (frames - t[seg]) / (t[seg + 1] - t[seg])
    p = np.empty((n_frames, 3))
    for i in range(3):
        w = bezier(curves[seg + 1, i], u)
        p[:, i] = pos[seg, i] * (1 - w) + pos[seg + 1, i] * w
    w = bezier(curves[seg + 1, 3], u)
    q = Slerp(t, rot)(t[seg] + w * (t[seg + 1] - t[seg]))
    return p, q


def pose(path: Path, n_frames: int) -> dict[str, np.ndarray]:
    """World positions (F, 3) of every bone of the model, in metres and Gunbu's axes (z mirrored back)."""
    keys = read_keys(path)
    rest = rest_positions()
    world_pos: dict[str, np.ndarray] = {}
    world_rot: dict[str, Rotation] = {}
    for bone, parent in PARENTS.items():  # parents come first
        offset, turn = (
            sample(keys[bone], n_frames)
            if bone in keys
            else (np.zeros((n_frames, 3)), Rotation.identity(n_frames))
        )
        if parent is None:
            world_pos[bone] = rest[bone] + offset
            world_rot[bone] = turn
            continue
        local = rest[bone] - rest[parent] + offset
        world_pos[bone] = world_pos[parent] + world_rot[parent].apply(local)
        world_rot[bone] = world_rot[parent] * turn
    return {b: p * np.array([1.0, 1.0, -1.0]) * UNIT_M for b, p in world_pos.items()}
