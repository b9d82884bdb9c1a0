"""Feet on the floor for captured motion: contacts, planted feet locked, soles flat, no penetration.

Reconstructed dance (AIST++ fits SMPL to video keypoints) knows where the ankle is but not how the
foot is turned: its ankle rotations are near zero, so the foot follows the shin and a bent knee
dips the toes into the floor; and a planted foot drifts by a few millimetres a frame. An animator
cleans such a take the same way every time, and so does :func:`clean_feet`:

1. **Contacts** (:func:`detect_contacts`): a foot is planted while the lower of its heel and ball
   (the foot held level) is within ``CONTACT_HEIGHT_M`` of the floor and its ball moves slower than
   ``CONTACT_SPEED_M_S`` across the floor (EDGE and PFNN label contacts by the same two tests);
   flickers shorter than ``MIN_CONTACT_S`` are dropped and gaps as short are closed.
2. **The planted foot**: the ball stays where it was put (the median of the contact), the foot keeps
   its captured heading (a pivot on the ball turns it) and is level, or on its ball with the heel
   raised where the captured ankle stands higher than a level foot's (the heel raise solves
   ``ankle height = ball height + the foot's lever``); the toes stay flat on the floor.
3. **The legs** are re-solved by two-bone IK (:func:`gunbu.motion.ik.solve_legs`) to those ankles,
   the knee turned the way the captured knee was; into and out of a contact the targets, the foot
   orientation and the leg rotations blend over ``EDGE_S``, so the foot eases onto its mark.
4. **The floor**: a free foot never goes below the floor (its ankle is lifted), and where the body
   itself would (floor work), the whole body is lifted, smoothly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import binary_closing, binary_opening, gaussian_filter1d, maximum_filter1d
from scipy.spatial.transform import Rotation

from gunbu.motion.body import lowest_body_point_m
from gunbu.motion.ik import LEGS, limit_hips_height, solve_legs
from gunbu.motion.measures import runs
from gunbu.motion.skeleton import SKELETON, SOLE_HEIGHT_M, Skeleton

CONTACT_HEIGHT_M = 0.05
CONTACT_SPEED_M_S = 0.3
MIN_CONTACT_S = 0.1
EDGE_S = 0.15
# Heel raises beyond this are not standing on the ball any more (a foot that high is lifted).
MAX_HEEL_RAISE_DEG = 60.0
# A free foot is carried level up to the first height (m, its sole above the floor), as captured
# from the second, blended between.
FREE_LEVEL_M = (0.05, 0.2)
# The body is lifted out of the floor with this much smoothing of the lift (seconds).
LIFT_SMOOTH_S = 0.1


@dataclass(frozen=True)
class Footing:
    """A cleaned take: root (T, 3), local rotations (T, J, 4), contacts (T, 2) left/right, lift (T,)."""

    root_pos: np.ndarray
    rotations: np.ndarray
    contacts: np.ndarray
    lift_m: np.ndarray  # how far the body was lifted out of the floor per frame


def level_foot_heights(positions_m: np.ndarray, skeleton: Skeleton = SKELETON) -> np.ndarray:
    """Heights (T, 2 feet, 2 points) of the heel and the ball if each foot were held level."""
    out = np.empty((positions_m.shape[0], 2, 2))
    for side, (_u, _l, foot, toes) in enumerate(LEGS):
        out[:, side, 0] = positions_m[:, skeleton.index(foot), 1] - SOLE_HEIGHT_M[foot]
        out[:, side, 1] = positions_m[:, skeleton.index(toes), 1] - SOLE_HEIGHT_M[toes]
    return out


def detect_contacts(positions_m: np.ndarray, fps: float, skeleton: Skeleton = SKELETON) -> np.ndarray:
    """Planted feet (T, 2) from the level-foot sole heights and the balls' speed across the floor."""
    heights = level_foot_heights(positions_m, skeleton).min(axis=2)
    balls = positions_m[:, [skeleton.index(leg[3]) for leg in LEGS]][..., [0, 2]]
    speed = np.linalg.norm(np.gradient(balls, 1.0 / fps, axis=0), axis=-1)
    speed = gaussian_filter1d(speed, 1.0, axis=0, mode="nearest")
    planted = (heights < CONTACT_HEIGHT_M) & (speed < CONTACT_SPEED_M_S)
    width = max(1, int(round(MIN_CONTACT_S * fps)))
    out = np.empty_like(planted)
    for side in range(2):
        m = binary_closing(planted[:, side], structure=np.ones(width), border_value=0) | planted[:, side]
        out[:, side] = binary_opening(m, structure=np.ones(width))
    return np.asarray(out)


def floor_offset_m(positions_m: np.ndarray, fps: float, skeleton: Skeleton = SKELETON) -> float:
    """Where the floor is under a take: the median height of the lower level foot while it stands still.

    A planted foot's height is noisy by a centimetre or two around the true floor; the median of
    its heights over the frames where it does not move puts the floor in the middle of that noise
    (a low percentile would leave every planted foot hovering). Takes with no still foot (floor
    work throughout) fall back to the 5th percentile of the lower foot.
    """
    heights = level_foot_heights(positions_m, skeleton).min(axis=2)  # (T, 2)
    balls = positions_m[:, [skeleton.index(leg[3]) for leg in LEGS]][..., [0, 2]]
    speed = np.linalg.norm(np.gradient(balls, 1.0 / fps, axis=0), axis=-1)
    lower = np.argmin(heights, axis=1)
    h = heights[np.arange(len(heights)), lower]
    still = speed[np.arange(len(heights)), lower] < CONTACT_SPEED_M_S
    if still.sum() >= max(3, 0.1 * len(h)):
        return float(np.median(h[still]))
    return float(np.percentile(h, 5))


def _edge_weights(contact: np.ndarray, n_edge: int) -> np.ndarray:
    """1 in a contact, easing (smoothstep) to 0 over ``n_edge`` frames before and after it."""
    idx = np.flatnonzero(contact)
    if len(idx) == 0:
        return np.zeros(len(contact))
    frames = np.arange(len(contact))
    pos = np.searchsorted(idx, frames)
    left = np.abs(frames - idx[np.clip(pos - 1, 0, len(idx) - 1)])
    right = np.abs(idx[np.clip(pos, 0, len(idx) - 1)] - frames)
    dist = np.minimum(left, right).astype(float)
    u = np.clip(1.0 - dist / max(n_edge, 1), 0.0, 1.0)
    return np.asarray(u * u * (3.0 - 2.0 * u))


def contact_offsets(values: np.ndarray, contact: np.ndarray, wanted: np.ndarray) -> np.ndarray:
    """Offsets (T, k) that take ``values`` to ``wanted`` during contacts and ease between them.

    In a contact the offset is exactly ``wanted - values`` (the foot stays on its mark); through each
    swing it eases (smoothstep) from the offset the foot left with to the one it lands with, so the
    correction never jumps; before the first and after the last contact it is held.
    """
    out = np.zeros_like(values, dtype=float)
    spans = runs(contact)
    if not spans:
        return out
    out[contact] = (wanted - values)[contact]
    first, last = spans[0], spans[-1]
    out[: first[0]] = out[first[0]]
    out[last[1] :] = out[last[1] - 1]
    for (_a0, b0), (a1, _b1) in zip(spans[:-1], spans[1:], strict=True):
        gap = a1 - b0
        u = (np.arange(1, gap + 1) / (gap + 1))[:, None]
        u = u * u * (3.0 - 2.0 * u)
        out[b0:a1] = (1.0 - u) * out[b0 - 1] + u * out[a1]
    return out


def _heel_raise_rad(ankle_above_ball_m: np.ndarray, lever: np.ndarray) -> np.ndarray:
    """Pitch (heel up, rad) that puts the ankle this high above the toe joint on a foot of ``lever``.

    ``lever`` is the ankle's rest offset from the toe joint (y up, z back: (0, 0.05, -0.13) for
    Gunbu): pitching by φ lifts it to y·cos φ − z·sin φ.
    """
    y, z = float(lever[1]), float(lever[2])
    radius = float(np.hypot(y, z))
    base = float(np.arctan2(y, -z))
    target = np.clip(ankle_above_ball_m / radius, -1.0, 1.0)
    phi = np.arcsin(target) - base
    return np.clip(phi, 0.0, np.radians(MAX_HEEL_RAISE_DEG))


def _yaw_matrix(forward: np.ndarray) -> Rotation:
    """Rotations about y that turn +z onto the horizontal part of ``forward`` (T, 3)."""
    yaw = np.arctan2(forward[:, 0], forward[:, 2])
    return Rotation.from_rotvec(np.stack([np.zeros_like(yaw), yaw, np.zeros_like(yaw)], axis=1))


def _blend_rotations(a: Rotation, b: Rotation, w: np.ndarray) -> Rotation:
    """Per-frame slerp from ``a`` (w = 0) to ``b`` (w = 1)."""
    rel = (a.inv() * b).as_rotvec()
    return a * Rotation.from_rotvec(rel * w[:, None])


def _floor_lift(skeleton: Skeleton, root: np.ndarray, rot: np.ndarray, fps: float) -> np.ndarray:
    """Per frame, how far to lift the whole body out of the floor (floor work: hands, knees, back),
    smoothly: the deepest point below the floor nearby, eased over LIFT_SMOOTH_S."""
    pos, glob = skeleton.fk_matrices(root, rot)
    depth = np.maximum(0.0, -lowest_body_point_m(pos, glob))
    lift = maximum_filter1d(depth, size=max(1, int(round(2 * LIFT_SMOOTH_S * fps)) + 1))
    lift = gaussian_filter1d(lift, LIFT_SMOOTH_S * fps / 2.0, mode="nearest")
    return np.asarray(np.maximum(lift, depth))


def clean_feet(
    root_pos: np.ndarray, rotations: np.ndarray, fps: float, skeleton: Skeleton = SKELETON
) -> Footing:
    """Contacts found, planted feet locked and level (or on the ball), the legs re-solved, no floor
    penetration; the rest of the body untouched. See the module docstring for the steps."""
    root = np.array(root_pos, dtype=float)
    rot = np.array(rotations, dtype=float)
    n = len(root)
    pos, glob = skeleton.fk_matrices(root, rot)
    floor = floor_offset_m(pos, fps, skeleton)
    root[:, 1] -= floor
    pos[..., 1] -= floor
    contacts = detect_contacts(pos, fps, skeleton)
    n_edge = max(1, int(round(EDGE_S * fps)))
    targets = np.empty((n, 2, 3))
    feet_global: list[Rotation] = []
    toes_local: list[Rotation] = []
    weights = np.zeros((n, 2))
    knee_poles = np.empty((n, 2, 3))
    for side, (upper, lower, foot, toes) in enumerate(LEGS):
        ju, jl, jf, jt = (skeleton.index(x) for x in (upper, lower, foot, toes))
        ankle, ball = pos[:, jf], pos[:, jt]
        foot_g = Rotation.from_matrix(glob[:, jf])
        lever = -skeleton.offsets_m[jt]  # the ankle seen from the toe joint, in the foot's frame
        # The knee bends the way the captured thigh faces (its rest +z), robust even when straight.
        knee_poles[:, side] = glob[:, ju, :, 2]
        w = _edge_weights(contacts[:, side], n_edge)
        weights[:, side] = w
        # The planted foot: heading from the capture, level or on the ball.
        forward = foot_g.apply(np.array([0.0, 0.0, 1.0]))
        heading = _yaw_matrix(forward)
        phi = _heel_raise_rad(ankle[:, 1] - SOLE_HEIGHT_M[toes], lever)
        planted_g = heading * Rotation.from_rotvec(np.stack([phi, 0 * phi, 0 * phi], axis=1))
        # The ball stays on its mark through each contact (the median of where the capture had it,
        # on the floor), the ankle where that foot orientation puts it; the correction of the ankle
        # eases through the swings between contacts, the foot's orientation over EDGE_S.
        lock = ball.copy()
        for a, b in runs(contacts[:, side]):
            lock[a:b, [0, 2]] = np.median(ball[a:b][:, [0, 2]], axis=0)
        lock[:, 1] = SOLE_HEIGHT_M[toes]
        wanted = lock + planted_g.apply(lever)
        target = ankle + contact_offsets(ankle, contacts[:, side], wanted)
        # A free foot near the floor is carried level (real feet clear the floor in a step; the
        # capture's foot, following the shin, would point its toes into it); higher up, in a kick
        # or a pointed foot, it keeps the captured orientation.
        above = ankle[:, 1] - SOLE_HEIGHT_M[foot]
        u = np.clip((above - FREE_LEVEL_M[0]) / (FREE_LEVEL_M[1] - FREE_LEVEL_M[0]), 0.0, 1.0)
        free_g = _blend_rotations(heading, foot_g, u * u * (3.0 - 2.0 * u))
        foot_now = _blend_rotations(free_g, planted_g, w)
        # Toes flat on the floor while planted: undo the heel raise at the toe joint.
        toe_l = Rotation.from_quat(rot[:, jt])
        flat_toes = Rotation.from_rotvec(np.stack([-phi, 0 * phi, 0 * phi], axis=1))
        toes_now = _blend_rotations(toe_l, flat_toes, w)
        # A free foot never goes below the floor: lift its ankle by the depth of its lowest sole point
        # (heel or ball, with the orientation it will have).
        heel_y = target[:, 1] - foot_now.apply(np.array([0.0, SOLE_HEIGHT_M[foot], 0.0]))[:, 1]
        toe_y = target[:, 1] + foot_now.apply(skeleton.offsets_m[jt])[:, 1]
        ball_y = toe_y - (foot_now * toes_now).apply(np.array([0.0, SOLE_HEIGHT_M[toes], 0.0]))[:, 1]
        free_depth = np.maximum(0.0, -np.minimum(heel_y, ball_y)) * (1.0 - w)
        target[:, 1] += free_depth
        targets[:, side] = target
        feet_global.append(foot_now)
        toes_local.append(toes_now)
    # The legs are solved on every frame (a free foot's target is where it was captured, so its leg
    # keeps its shape; a knee's captured twist, which video fits cannot see, is dropped), and the
    # hips come down only where a leg cannot reach its planted foot.
    hips_rot = Rotation.from_quat(rot[:, 0])
    new_root = limit_hips_height(skeleton, root, hips_rot, targets)
    out = solve_legs(skeleton, new_root, rot, targets, feet_global, knee_poles=knee_poles)
    for side, leg in enumerate(LEGS):
        out[:, skeleton.index(leg[3])] = toes_local[side].as_quat()
    lift = _floor_lift(skeleton, new_root, out, fps)
    new_root = new_root.copy()
    new_root[:, 1] += lift
    out[out[..., 3] < 0] *= -1.0
    return Footing(root_pos=new_root, rotations=out, contacts=contacts, lift_m=lift)
