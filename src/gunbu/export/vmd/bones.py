"""A dancer's baked motion as keys of the standard MMD bones, in MMD's axes and units.

MMD bones carry no orientation of their own: a key's rotation turns the bone about world-aligned axes
of the model's rest pose, relative to its parent, as Gunbu's local rotations do (the skeleton's rest
frames are world-aligned too, :mod:`gunbu.motion.skeleton`). So most bones are a rename, with four
differences:

1. **Axes and units.** MMD is left-handed (y up, the model faces −z, towards the default camera);
   Gunbu is right-handed (y up, the dancer faces the audience at +z). Mirroring z maps one onto the
   other: a position (x, y, z) becomes (x, y, −z) / 0.08 (1 MMD unit = 8 cm), a rotation quaternion
   (x, y, z, w) becomes (−x, −y, z, w) (a rotation conjugated by the mirror). The dancer facing the
   audience is the MMD model facing the default camera.
2. **A-pose arms.** The standard models rest with their arms sloping down by ``arm_a_pose_deg``; with
   ``A`` that rest rotation of the arm, 腕 = L(upperArm) · A⁻¹ and ひじ, 手首 = A · L · A⁻¹, so every
   arm segment points where Gunbu's does.
3. **Two spine bones for three.** MMD's 上半身 turns about the waist, where 下半身 does (its parent
   グルーブ does not turn with the hips); it aims from there at Gunbu's upper chest (the chest's own
   twist and the minimal swing onto that direction), and 上半身2 takes the rest of the upper chest's
   orientation: neck and shoulders land where Gunbu's are (within the few millimetres by which a
   bent spine is shorter than a straight one).
4. **Root and legs.** センター moves over the floor, グルーブ up and down (hips offsets from their rest
   place); 下半身 and 上半身 turn about world axes (their parent does not turn). The legs get both FK
   keys (足, ひざ, 足首: IK off) and IK keys: 足ＩＫ at the ankle with the foot's orientation, so
   つま先ＩＫ, its child, needs no offset (the toe rides along), the way MMD motions are keyed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from gunbu.motion import SKELETON
from gunbu.motion.skeleton import END_SITES_M

# MMD bone → the Gunbu joint at its pivot (the joint whose rotation it mostly carries).
PIVOTS: dict[str, str] = {
    "センター": "hips",
    "グルーブ": "hips",
    "下半身": "hips",
    "上半身": "spine",
    "上半身2": "upperChest",
    "首": "neck",
    "頭": "head",
}
for _side, _s in (("left", "左"), ("right", "右")):
    PIVOTS.update(
        {
            f"{_s}肩": f"{_side}Shoulder",
            f"{_s}腕": f"{_side}UpperArm",
            f"{_s}ひじ": f"{_side}LowerArm",
            f"{_s}手首": f"{_side}Hand",
            f"{_s}足": f"{_side}UpperLeg",
            f"{_s}ひざ": f"{_side}LowerLeg",
            f"{_s}足首": f"{_side}Foot",
            f"{_s}足ＩＫ": f"{_side}Foot",
            f"{_s}つま先ＩＫ": f"{_side}Toes",
        }
    )
MMD_BONES: tuple[str, ...] = tuple(PIVOTS)
# Bones keyed with a translation (all others only turn).
MOVING_BONES = frozenset({"センター", "グルーブ", "左足ＩＫ", "右足ＩＫ"})


@dataclass(frozen=True)
class BoneTrack:
    """One bone's keys at every VMD frame: positions (F, 3) in MMD units, rotations (F, 4) xyzw."""

    position: np.ndarray
    rotation: np.ndarray


def arm_rest(side: str, a_pose_deg: float) -> Rotation:
    """The rotation that takes Gunbu's T-pose arm (along ±x) to the standard model's A-pose arm."""
    sign = -1.0 if side == "left" else 1.0  # the left arm (+x) turns down about −z, the right about +z
    return Rotation.from_euler("z", sign * a_pose_deg, degrees=True)


def levers_m() -> dict[str, float]:
    """Each MMD bone's lever: the farthest rest-pose point its rotation moves (a joint or end site)."""
    rest = SKELETON.fk(np.zeros((1, 3)), SKELETON.identity_rotations(1))[0]
    points = {name: rest[i] for i, name in enumerate(SKELETON.joint_names)}
    for name, off in END_SITES_M.items():
        points[name + ".end"] = rest[SKELETON.index(name)] + np.asarray(off)

    def descends(point: str, joint: int) -> bool:
        j = SKELETON.index(point.removesuffix(".end"))
        while j >= 0:
            if j == joint:
                return True
            j = int(SKELETON.parents[j])
        return False

    out = {}
    for bone, pivot in PIVOTS.items():
        j = SKELETON.index(pivot)
        reach = [np.linalg.norm(p - rest[j]) for name, p in points.items() if descends(name, j)]
        out[bone] = float(max(reach))
    return out


def _swing(a: np.ndarray, b: np.ndarray) -> Rotation:
    """The shortest rotations taking unit vectors ``a`` onto ``b`` (both (F, 3))."""
    axis = np.cross(a, b)
    sin = np.linalg.norm(axis, axis=1)
    angle = np.arctan2(sin, np.einsum("ij,ij->i", a, b))
    scale = np.divide(angle, sin, out=np.zeros_like(sin), where=sin > 1e-12)
    return Rotation.from_rotvec(axis * scale[:, None])


def gunbu_bone_rotations(
    root_pos: np.ndarray, rotations: np.ndarray, a_pose_deg: float
) -> tuple[dict[str, Rotation], dict[str, np.ndarray]]:
    """Every MMD bone's rotation and the moving bones' offsets (metres), still in Gunbu's axes."""
    pos, glob = SKELETON.fk_matrices(root_pos, rotations)
    j = SKELETON.index

    def local(name: str) -> Rotation:
        return Rotation.from_quat(rotations[:, j(name)])

    def world(name: str) -> Rotation:
        return Rotation.from_matrix(glob[:, j(name)])

    # 3. the upper body turns towards the upper chest, 上半身2 does the rest
    reach = pos[:, j("upperChest")] - pos[:, j("hips")]
    reach /= np.linalg.norm(reach, axis=1, keepdims=True)
    chest = world("chest")
    upper = _swing(chest.apply([0.0, 1.0, 0.0]), reach) * chest
    rot: dict[str, Rotation] = {
        "センター": Rotation.identity(len(root_pos)),
        "グルーブ": Rotation.identity(len(root_pos)),
        "下半身": world("hips"),
        "上半身": upper,
        "上半身2": upper.inv() * world("upperChest"),
        "首": local("neck"),
        "頭": local("head"),
    }
    hips_rest_y = SKELETON.standing_hips_height_m
    moves = {
        "センター": np.column_stack([root_pos[:, 0], np.zeros(len(root_pos)), root_pos[:, 2]]),
        "グルーブ": np.column_stack(
            [np.zeros((len(root_pos), 1)), root_pos[:, 1:2] - hips_rest_y, np.zeros((len(root_pos), 1))]
        ),
    }
    rest = SKELETON.fk(np.array([[0.0, hips_rest_y, 0.0]]), SKELETON.identity_rotations(1))[0]
    for side, s in (("left", "左"), ("right", "右")):
        a = arm_rest(side, a_pose_deg)  # 2. A-pose arms
        rot[f"{s}肩"] = local(f"{side}Shoulder")
        rot[f"{s}腕"] = local(f"{side}UpperArm") * a.inv()
        rot[f"{s}ひじ"] = a * local(f"{side}LowerArm") * a.inv()
        rot[f"{s}手首"] = a * local(f"{side}Hand") * a.inv()
        rot[f"{s}足"] = local(f"{side}UpperLeg")
        rot[f"{s}ひざ"] = local(f"{side}LowerLeg")
        rot[f"{s}足首"] = local(f"{side}Foot")
        rot[f"{s}足ＩＫ"] = world(f"{side}Foot")  # 4. IK: the ankle's place and the foot's turn
        rot[f"{s}つま先ＩＫ"] = Rotation.identity(len(root_pos))
        moves[f"{s}足ＩＫ"] = pos[:, j(f"{side}Foot")] - rest[j(f"{side}Foot")]
    return rot, moves


def continuous(q: np.ndarray) -> np.ndarray:
    """Quaternions (F, 4) with signs chosen frame to frame: q and −q are one rotation, and the
    interpolation between two keys must not take the long way round."""
    flips = np.einsum("ij,ij->i", q[1:], q[:-1]) < 0
    sign = np.concatenate([[1.0], np.where(np.cumsum(flips) % 2 == 1, -1.0, 1.0)])
    return q * sign[:, None]


def to_mmd_axes(rotation: Rotation, offset_m: np.ndarray | None, unit_m: float) -> BoneTrack:
    """1. mirror z: positions (x, y, −z) / unit, quaternions (−x, −y, z, w), signs kept continuous."""
    q = rotation.as_quat()
    q[:, :2] *= -1.0
    q = continuous(q)
    if offset_m is None:
        p = np.zeros((len(q), 3))
    else:
        p = np.asarray(offset_m, dtype=float) * np.array([1.0, 1.0, -1.0]) / unit_m
    return BoneTrack(position=p, rotation=q)


def resample(track: BoneTrack, fps_from: float, fps_to: float) -> BoneTrack:
    """A track at the show's frame rate at VMD frames (lerp for positions, slerp for rotations)."""
    n = len(track.rotation)
    if fps_from == fps_to or n < 2:
        return track
    t_from = np.arange(n) / fps_from
    t_to = np.arange(int(np.floor(t_from[-1] * fps_to + 1e-9)) + 1) / fps_to
    pos = np.column_stack([np.interp(t_to, t_from, track.position[:, i]) for i in range(3)])
    rot = Slerp(t_from, Rotation.from_quat(track.rotation))(t_to).as_quat()
    return BoneTrack(position=pos, rotation=continuous(rot))


def dancer_tracks(
    root_pos: np.ndarray, rotations: np.ndarray, fps: float, unit_m: float, a_pose_deg: float, vmd_fps: int
) -> dict[str, BoneTrack]:
    """One dancer's MMD bone tracks at ``vmd_fps`` (from the show's frames at ``fps``)."""
    rot, moves = gunbu_bone_rotations(np.asarray(root_pos, float), np.asarray(rotations, float), a_pose_deg)
    return {
        bone: resample(to_mmd_axes(rot[bone], moves.get(bone), unit_m), fps, vmd_fps) for bone in MMD_BONES
    }
