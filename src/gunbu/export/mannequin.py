"""The dancer mannequin: rounded segments per bone, generated from the skeleton and a data file.

Each bone gets a tapered capsule (two hemispheres joined by a cone) between two points of the rest
pose, skinned rigidly to that bone, so the figure reads clearly from the back of a hall and costs a
few thousand vertices shared by every dancer. A square badge on the chest and one on the back carry
the dancer's number (textured per dancer, see :mod:`gunbu.export.badges`). The segments marked
``"part": "accent"`` (a visor across the eyes, gloves, shoes) are drawn in one light colour on every
dancer, so the face direction, the hands and the footwork read at a distance.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from gunbu.errors import DataError
from gunbu.export.palette import mannequin_data
from gunbu.motion import Skeleton


@dataclass(frozen=True)
class MannequinMesh:
    """Rest-pose geometry in metres (hips at ``bind_joint_positions[0]``), float32 / uint16 arrays."""

    positions: np.ndarray  # (V, 3)
    normals: np.ndarray  # (V, 3)
    joints: np.ndarray  # (V,) the one bone each vertex follows
    indices: np.ndarray  # (I,) triangles of the body (the dancer's colour), counter-clockwise from outside
    accent_indices: np.ndarray  # (A,) triangles of the accent segments (visor, gloves, shoes)
    badge_positions: np.ndarray  # (8, 3): chest quad then back quad
    badge_normals: np.ndarray
    badge_uvs: np.ndarray  # (8, 2)
    badge_joint: int
    badge_indices: np.ndarray  # (12,)
    bind_joint_positions: np.ndarray  # (J, 3) global joint positions of the rest pose


def rest_joint_positions(skeleton: Skeleton) -> np.ndarray:
    """Global joint positions of the rest pose with the soles on the floor (y = 0)."""
    hips = np.array([[0.0, skeleton.standing_hips_height_m, 0.0]])
    return skeleton.fk(hips, skeleton.identity_rotations(1))[0]


def _frame(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors across a segment: ``w`` near world z (world y for segments along z), ``u``."""
    ref = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    w = ref - ref.dot(axis) * axis
    w /= np.linalg.norm(w)
    u = np.cross(axis, w)
    return u, w


def capsule(
    a: np.ndarray,
    b: np.ndarray,
    radius_a: float,
    radius_b: float,
    scale_u: float,
    scale_w: float,
    rings_per_cap: int,
    around: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A tapered, closed capsule from ``a`` to ``b``: vertices (V,3), normals (V,3), triangles (T,3)."""
    d = b - a
    length = float(np.linalg.norm(d))
    axis = d / length if length > 1e-9 else np.array([0.0, 1.0, 0.0])
    u, w = _frame(axis)
    theta = np.linspace(0.0, 2.0 * np.pi, around, endpoint=False)
    ring_dir = np.cos(theta)[:, None] * u * scale_u + np.sin(theta)[:, None] * w * scale_w  # (around, 3)
    phis = np.linspace(0.0, np.pi / 2, rings_per_cap + 1)[1:]  # polar angle from each pole to the equator
    rings = [a - axis * radius_a * np.cos(p) + np.sin(p) * radius_a * ring_dir for p in phis]
    rings += [b + axis * radius_b * np.cos(p) + np.sin(p) * radius_b * ring_dir for p in phis[::-1]]
    verts = np.concatenate([[a - axis * radius_a], *rings, [b + axis * radius_b]])
    n_rings = len(rings)
    ring0 = 1
    tris = []
    k = np.arange(around)
    k1 = (k + 1) % around
    tris.append(np.stack([np.zeros(around, int), ring0 + k1, ring0 + k], axis=1))  # pole fan at a
    for r in range(n_rings - 1):
        s, t = ring0 + r * around, ring0 + (r + 1) * around
        tris.append(np.stack([s + k, s + k1, t + k1], axis=1))
        tris.append(np.stack([s + k, t + k1, t + k], axis=1))
    last = ring0 + (n_rings - 1) * around
    top = len(verts) - 1
    tris.append(np.stack([last + k, last + k1, np.full(around, top)], axis=1))  # pole fan at b
    faces = np.concatenate(tris)
    # Orient every triangle outward (from the axis), whatever the frame's handedness.
    cen = verts[faces].mean(axis=1)
    along = np.clip((cen - a) @ axis, 0.0, length)
    out = cen - (a + along[:, None] * axis)
    fn = np.cross(verts[faces[:, 1]] - verts[faces[:, 0]], verts[faces[:, 2]] - verts[faces[:, 0]])
    flip = np.einsum("ij,ij->i", fn, out) < 0
    faces[flip] = faces[flip][:, [0, 2, 1]]
    fn[flip] *= -1.0
    normals = np.zeros_like(verts)
    for c in range(3):
        np.add.at(normals, faces[:, c], fn)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return verts, normals, faces


def _badge(
    data: dict[str, Any], skeleton: Skeleton, rest: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int, np.ndarray]:
    badge = data["badge"]
    joint = skeleton.index(badge["joint"])
    torso = [s for s in data["segments"] if s["joint"] in ("chest", "upperChest")]
    depth = max(max(s["radius_m"]) * s["scale_z"] for s in torso) + float(badge["gap_m"])
    half = float(badge["size_m"]) / 2
    cy = rest[joint, 1] + float(badge["height_m"])
    quad = np.array([[-half, -half], [half, -half], [half, half], [-half, half]])
    front = np.column_stack([quad[:, 0], cy + quad[:, 1], np.full(4, depth)])
    back = np.column_stack([-quad[:, 0], cy + quad[:, 1], np.full(4, -depth)])  # seen from behind: x flips
    positions = np.concatenate([front, back])
    normals = np.concatenate([np.tile([0.0, 0.0, 1.0], (4, 1)), np.tile([0.0, 0.0, -1.0], (4, 1))])
    uv = np.array([[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]])  # glTF: v = 0 at the image top
    uvs = np.concatenate([uv, uv])
    indices = np.array([0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7])
    return positions, normals, uvs, joint, indices


def build_mannequin(skeleton: Skeleton) -> MannequinMesh:
    """The mannequin for ``skeleton`` from ``gunbu/data/export/mannequin.json``."""
    data = mannequin_data()
    rest = rest_joint_positions(skeleton)
    rings, around = int(data["rings_per_cap"]), int(data["segments_around"])
    verts, norms, joints = [], [], []
    faces: dict[bool, list[np.ndarray]] = {False: [], True: []}  # by "is an accent segment"
    offset = 0
    for seg in data["segments"]:
        try:
            j, to = skeleton.index(seg["joint"]), skeleton.index(seg["to_joint"])
            a = rest[j] + np.asarray(seg["from"], float)
            b = rest[to] + np.asarray(seg["to"], float)
            ra, rb = (float(r) for r in seg["radius_m"])
            v, n, f = capsule(a, b, ra, rb, float(seg["scale_x"]), float(seg["scale_z"]), rings, around)
        except (KeyError, TypeError, ValueError) as e:
            raise DataError(f"gunbu/data/export/mannequin.json: bad segment {seg!r} ({e})") from None
        verts.append(v)
        norms.append(n)
        joints.append(np.full(len(v), j))
        faces[seg.get("part") == "accent"].append(f + offset)
        offset += len(v)
    if offset > 65535:
        raise DataError("gunbu/data/export/mannequin.json: the mannequin needs more than 65535 vertices")
    bp, bn, buv, bj, bi = _badge(data, skeleton, rest)
    return MannequinMesh(
        positions=np.concatenate(verts).astype(np.float32),
        normals=np.concatenate(norms).astype(np.float32),
        joints=np.concatenate(joints).astype(np.uint8),
        indices=np.concatenate(faces[False]).reshape(-1).astype(np.uint16),
        accent_indices=np.concatenate(faces[True] or [np.zeros((0, 3), int)]).reshape(-1).astype(np.uint16),
        badge_positions=bp.astype(np.float32),
        badge_normals=bn.astype(np.float32),
        badge_uvs=buv.astype(np.float32),
        badge_joint=bj,
        badge_indices=bi.astype(np.uint16),
        bind_joint_positions=rest,
    )
