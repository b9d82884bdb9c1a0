"""Leg inverse kinematics: planted feet stay where they are planted.

Used by the move builder (the legs of built-in moves are solved from foot targets) and by travel
deformation (the legs are re-solved after the root and the feet are moved). Analytic two-bone IK,
vectorised over frames; the knee bends toward the foot's forward direction (knee over toes), so
knees never bend backwards.
"""

from __future__ import annotations

from typing import TypeAlias

import numpy as np
from scipy.spatial.transform import Rotation

from gunbu.motion import quat
from gunbu.motion.skeleton import SOLE_HEIGHT_M, Skeleton

# An orientation per frame: a scipy Rotation, quaternions (T, 4) or matrices (T, 3, 3).
Orientations: TypeAlias = Rotation | np.ndarray

LEGS = (
    ("leftUpperLeg", "leftLowerLeg", "leftFoot", "leftToes"),
    ("rightUpperLeg", "rightLowerLeg", "rightFoot", "rightToes"),
)
# Dancers keep soft knees: the hips never rise so high that a leg must be fully straight.
REACH_FRACTION = 0.99
# Softness (m) of the hips-height limit, so that the hips do not kink when a limit starts to bind.
SOFT_LIMIT_M = 0.01


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    value: np.ndarray = v / np.maximum(n, 1e-9)
    return value


def _frame(bone_dir: np.ndarray, lateral: np.ndarray) -> np.ndarray:
    """Rotation matrices whose local −y is ``bone_dir`` and whose local +x is ``lateral`` (the knee's
    hinge axis)."""
    y = -_unit(bone_dir)
    x = _unit(lateral - np.sum(lateral * y, axis=-1, keepdims=True) * y)
    z = np.cross(x, y)
    return np.stack([x, y, z], axis=-1)


def as_matrices(r: Orientations) -> np.ndarray:
    """(T, 3, 3) rotation matrices of ``r``."""
    if isinstance(r, Rotation):
        return np.asarray(r.as_matrix()).reshape(-1, 3, 3)
    r = np.asarray(r, dtype=float)
    return r if r.shape[-2:] == (3, 3) else quat.to_matrix(r)


def _relative(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Quaternions of ``a⁻¹ b`` for rotation matrices (T, 3, 3)."""
    # aᵀ b as three broadcast products summed in order: the numbers of einsum("tki,tkj->tij"),
    # ten times faster for (T, 3, 3) (issue 17: twelve of these per dancer-frame of a show).
    ab = a[:, 0, :, None] * b[:, 0, None, :]
    ab += a[:, 1, :, None] * b[:, 1, None, :]
    ab += a[:, 2, :, None] * b[:, 2, None, :]
    return quat.from_matrix(ab)


def leg_lengths(skeleton: Skeleton) -> tuple[float, float]:
    thigh = float(np.linalg.norm(skeleton.offsets_m[skeleton.index("leftLowerLeg")]))
    shin = float(np.linalg.norm(skeleton.offsets_m[skeleton.index("leftFoot")]))
    return thigh, shin


def soft_min(a: np.ndarray, b: np.ndarray, k: float = SOFT_LIMIT_M) -> np.ndarray:
    m = np.minimum(a, b)
    value: np.ndarray = m - k * np.log(np.exp(-(a - m) / k) + np.exp(-(b - m) / k))
    return value


def limit_hips_height(
    skeleton: Skeleton, root_pos: np.ndarray, hips_rot: Orientations, ankle_targets: np.ndarray
) -> np.ndarray:
    """Root positions with the hips lowered where a leg could not reach its ankle target.

    ``ankle_targets`` (T, 2, 3) for the left and right foot. This is the foot lock: rather than let
    a planted foot lift or slide, the hips come down (METHOD-free, standard animation practice).
    """
    thigh, shin = leg_lengths(skeleton)
    reach = REACH_FRACTION * (thigh + shin)
    y = root_pos[:, 1].copy()
    hips = as_matrices(hips_rot)
    for side, (upper, *_rest) in enumerate(LEGS):
        off = hips @ skeleton.offsets_m[skeleton.index(upper)]
        hip = root_pos + off
        horiz = np.linalg.norm((ankle_targets[:, side] - hip)[:, [0, 2]], axis=1)
        vert = np.sqrt(np.maximum(reach**2 - horiz**2, 0.0))
        y = soft_min(y, ankle_targets[:, side, 1] + vert - off[:, 1])
    out = root_pos.copy()
    out[:, 1] = y
    return out


def solve_legs(
    skeleton: Skeleton,
    root_pos: np.ndarray,
    rotations: np.ndarray,
    ankle_targets: np.ndarray,
    foot_global: list[Orientations],
    knee_poles: np.ndarray | None = None,
    sides: tuple[int, ...] = (0, 1),
) -> np.ndarray:
    """Rotations with both legs solved so the ankles reach ``ankle_targets`` (T, 2, 3).

    ``foot_global`` gives each foot's orientation in stage space (left, right; Rotations,
    quaternions (T, 4) or matrices (T, 3, 3)); the knee bends
    toward that foot's forward (+z) direction, or toward ``knee_poles`` (T, 2, 3) when given (a
    direction from the hip, e.g. the captured knee's, so motion capture keeps its knees' turn-in
    and turn-out). Only the legs of ``sides`` (0 left, 1 right) are solved. Returns a new (T, J, 4)
    array.
    """
    rot = np.array(rotations, dtype=float, copy=True)
    hips = quat.to_matrix(rot[:, 0])
    for side in sides:
        pole = None if knee_poles is None else knee_poles[:, side]
        joints, solved = solve_leg(
            skeleton, root_pos, hips, ankle_targets[:, side], foot_global[side], pole, side
        )
        for j, q in zip(joints, solved, strict=True):
            rot[:, j] = q
    return rot


def solve_leg(
    skeleton: Skeleton,
    root_pos: np.ndarray,
    hips: np.ndarray,
    ankle_target: np.ndarray,
    foot_global: Orientations,
    knee_pole: np.ndarray | None,
    side: int,
) -> tuple[tuple[int, int, int], tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """One leg of :func:`solve_legs` (0 left, 1 right): its upper leg, lower leg and foot joints and
    their local rotations (T, 4), from the hips' orientations (T, 3, 3), the ankle's target (T, 3),
    the foot's orientation and the knee's pole (T, 3) or None."""
    thigh_len, shin_len = leg_lengths(skeleton)
    upper, lower, foot, _toes = LEGS[side]
    iu, il, iff = skeleton.index(upper), skeleton.index(lower), skeleton.index(foot)
    foot_m = as_matrices(foot_global)
    hip = root_pos + hips @ skeleton.offsets_m[iu]
    to_target = ankle_target - hip
    dist = np.linalg.norm(to_target, axis=1)
    reach = np.clip(dist, abs(thigh_len - shin_len) + 1e-4, (thigh_len + shin_len) * 0.99999)
    u = _unit(to_target)
    # Knee over toes: the foot's forward direction, flattened onto the floor (a pointed foot
    # in a kick still has the knee facing the way the toes face).
    if knee_pole is not None:
        pole = np.array(knee_pole, dtype=float)
    else:
        pole = foot_m[:, :, 2].copy()
        pole[:, 1] = 0.0
        flat = np.linalg.norm(pole, axis=1) < 1e-3
        pole[flat] = [0.0, 0.0, 1.0]
    v = pole - np.sum(pole * u, axis=1, keepdims=True) * u
    # A target straight ahead of the hip (a high kick) leaves no bend direction from the toes:
    # the knee then bends upward, as in a kick.
    weak = np.linalg.norm(v, axis=1) < 1e-3
    up = np.tile([0.0, 1.0, 0.0], (int(weak.sum()), 1))
    v[weak] = up - np.sum(up * u[weak], axis=1, keepdims=True) * u[weak]
    v = _unit(v)
    cos_a = np.clip((thigh_len**2 + reach**2 - shin_len**2) / (2 * thigh_len * reach), -1.0, 1.0)
    sin_a = np.sqrt(1.0 - cos_a**2)
    knee = hip + thigh_len * (cos_a[:, None] * u + sin_a[:, None] * v)
    ankle = hip + reach[:, None] * u
    # The knee is a hinge: both bones share the axis normal to the leg's plane (+x at rest).
    hinge = np.cross(v, u)
    thigh_g = _frame(knee - hip, hinge)
    shin_g = _frame(ankle - knee, hinge)
    return (iu, il, iff), (_relative(hips, thigh_g), _relative(thigh_g, shin_g), _relative(shin_g, foot_m))


def sole_points(skeleton: Skeleton, root_pos: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """Heel and ball of each foot on the sole, (T, 2 feet, 2 points, 3): the floor contact points."""
    return soles_of(skeleton, *skeleton.fk_matrices(root_pos, rotations))


def soles_of(skeleton: Skeleton, pos: np.ndarray, glob: np.ndarray) -> np.ndarray:
    """:func:`sole_points` from joint positions (T, J, 3) and orientations (T, J, 3, 3) already known:
    each ankle and toe joint's sole point lies ``SOLE_HEIGHT_M`` down its own y axis."""
    out = np.empty((pos.shape[0], 2, 2, 3))
    for side, (_u, _l, foot, toes) in enumerate(LEGS):
        for k, joint in enumerate((foot, toes)):
            j = skeleton.index(joint)
            out[:, side, k] = pos[:, j] - glob[:, j, :, 1] * SOLE_HEIGHT_M[joint]
    return out


def sole_heights(skeleton: Skeleton, root_pos: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """Height above the floor of the lowest sole point of each foot, (T, 2) for left, right."""
    value: np.ndarray = sole_points(skeleton, root_pos, rotations)[..., 1].min(axis=2)
    return value
