"""Blending the join between two consecutive moves (METHOD §3.6: joins are blended).

The next move starts from where the previous one ended and eases into its own motion over a short
window: the pose offset at the join (per joint, as a rotation; and the hips offset) decays to zero
with a smoothstep. The rest of the next move is untouched, so its hits stay where they are.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from gunbu.errors import InputError
from gunbu.motion import quat
from gunbu.motion.clip import Clip
from gunbu.motion.ik import LEGS, limit_hips_height, solve_legs
from gunbu.motion.skeleton import SKELETON, Skeleton

DEFAULT_BLEND_COUNTS = 0.5
# A foot that must move further than this between two moves steps instead of sliding.
STEP_MIN_M = 0.01


def blend_weights(n_frames: int) -> np.ndarray:
    """1 at the join, easing to 0 after ``n_frames`` frames (smoothstep)."""
    u = np.arange(n_frames) / max(n_frames, 1)
    return 1.0 - u * u * (3.0 - 2.0 * u)


def blend_join(
    prev: Clip, nxt: Clip, n_frames: int | None = None, step_feet: bool = True, skeleton: Skeleton = SKELETON
) -> Clip:
    """``nxt`` with its first ``n_frames`` frames eased out of ``prev``'s last pose.

    Frame 0 of the result equals ``prev``'s last frame (the join), so baking can drop one of the
    two. ``n_frames`` defaults to half a count; both clips should be at the same fps and tempo
    (retime them first). Root x/z offsets are blended too: the baker adds the dancer's position.
    With ``step_feet`` a foot that stands somewhere else in the next move takes a small step there
    rather than sliding (the legs are re-solved by IK), so joins do not skate.
    """
    if prev.rotations.shape[1] != nxt.rotations.shape[1]:
        raise InputError(f"cannot blend {prev.name} into {nxt.name}: different skeletons")
    if n_frames is None:
        n_frames = int(round(DEFAULT_BLEND_COUNTS * (nxt.n_frames - 1) / nxt.counts))
    n = int(min(max(n_frames, 0), nxt.n_frames))
    if n == 0:
        return nxt
    w = blend_weights(n)
    n_joints = nxt.rotations.shape[1]
    # Per-joint offset rotation that takes the next move's first pose onto the previous move's last.
    offset = Rotation.from_quat(prev.rotations[-1]) * Rotation.from_quat(nxt.rotations[0]).inv()
    rotvec = offset.as_rotvec()  # (J, 3), the shortest way round
    rot = nxt.rotations.copy()
    scaled = Rotation.from_rotvec((w[:, None, None] * rotvec[None]).reshape(-1, 3))
    head = Rotation.from_quat(nxt.rotations[:n].reshape(-1, 4))
    rot[:n] = (scaled * head).as_quat().reshape(n, n_joints, 4)
    root = nxt.root_pos.copy()
    root[:n] += w[:, None] * (prev.root_pos[-1] - nxt.root_pos[0])[None, :]
    if step_feet:
        root[:n], rot[:n] = _step_feet(prev, nxt, root[:n], rot[:n], w, skeleton)
    return replace(nxt, root_pos=root, rotations=rot)


def _step_feet(
    prev: Clip, nxt: Clip, root: np.ndarray, rot: np.ndarray, w: np.ndarray, skeleton: Skeleton
) -> tuple[np.ndarray, np.ndarray]:
    """Inside the window, a foot that stands elsewhere in the next move steps there (lift, move,
    place) instead of sliding across the floor; the legs are re-solved by IK."""
    n = len(w)
    last_pos, last_m = skeleton.fk_matrices(prev.root_pos[-1:], prev.rotations[-1:])
    last = last_pos[0]
    last_glob = Rotation.from_matrix(last_m[0]).as_quat()
    pos, glob_m = skeleton.fk_matrices(nxt.root_pos[:n], nxt.rotations[:n])
    glob = Rotation.from_matrix(glob_m.reshape(-1, 3, 3)).as_quat().reshape(n, skeleton.n_joints, 4)
    s = 1.0 - w  # progress of the step, 0 at the join, 1 at the end of the window
    targets = np.empty((n, 2, 3))
    feet = []
    for side, (_u, _l, foot, _t) in enumerate(LEGS):
        j = skeleton.index(foot)
        start, goal = last[j], pos[:, j]
        targets[:, side] = start + s[:, None] * (goal - start)
        shift = float(np.linalg.norm((goal[-1] - start)[[0, 2]]))
        if shift > STEP_MIN_M:
            lift = np.clip(0.45 * shift, 0.02, 0.08)
            targets[:, side, 1] += lift * np.sin(np.pi * s)
        spin = Slerp([0.0, 1.0], Rotation.from_quat(np.stack([last_glob[j], glob[-1, j]])))
        start_to_goal = spin(s)
        # The foot's orientation eases from the last one to the next move's own, frame by frame.
        feet.append(Rotation.from_quat(np.where((s < 1.0)[:, None], start_to_goal.as_quat(), glob[:, j])))
    root = limit_hips_height(skeleton, root, Rotation.from_quat(rot[:, 0]), targets)
    return root, solve_legs(skeleton, root, rot, targets, feet)


# -- inertialization: the join of two captured moves (issue 19) -------------------------------------
# A cap on how far the carried-over velocity may swing a joint within the window (rad), so a join
# after a fast move eases out instead of overshooting.
MAX_CARRY_RAD = 0.5
MAX_CARRY_M = 0.05


def _hermite(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The cubic Hermite weights of the offset (1 at u=0, flat at 1) and of its velocity (0 at both)."""
    u = np.clip(u, 0.0, 1.0)
    return 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u


def angular_velocity(q_now: np.ndarray, q_before: np.ndarray, dt: float) -> np.ndarray:
    """Per-joint angular velocity (..., 3) per unit of ``dt`` from two poses ``dt`` apart (left-multiplied)."""
    value: np.ndarray = (
        quat.to_rotvec(quat.mul(quat.normalize(q_now), quat.inv(quat.normalize(q_before)))) / dt
    )
    return value


def inertialize(
    rot: np.ndarray,
    root: np.ndarray,
    u: np.ndarray,
    join: np.ndarray,
    window: np.ndarray,
    prev: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    nxt: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
) -> tuple[np.ndarray, np.ndarray]:
    """Frames of the next moves eased out of the previous ones by inertialization (Bollo,
    "Inertialization: high-performance animation transitions in Gears of War", GDC 2018): the next
    move plays unchanged and the difference at the join — of pose and of velocity — decays to zero
    over the window (a cubic, flat at its end), so a join neither pops nor freezes the new move the
    way a cross-fade does.

    ``rot`` (M, J, 4), ``root`` (M, 3): the next moves at M frames, ``u`` (M,) each frame's place in
    its window 0..1, ``join`` (M,) its join (an index into the K joins); per join ``window`` (K,) in
    counts, and ``prev`` / ``nxt`` (pose (K, J, 4), angular velocity (K, J, 3) per count, root (K, 3),
    root velocity (K, 3) per count) of the previous move at its end and of the next at its start.
    """
    q_prev, w_prev, r_prev, v_prev = prev
    q_next, w_next, r_next, v_next = nxt
    offset = quat.to_rotvec(quat.mul(quat.normalize(q_prev), quat.inv(quat.normalize(q_next))))
    carry = (w_prev - w_next) * window[:, None, None]
    norm = np.linalg.norm(carry, axis=2, keepdims=True)
    carry *= np.minimum(1.0, MAX_CARRY_RAD / np.maximum(norm, 1e-12))
    h0, h1 = _hermite(u)
    rv = offset[join] * h0[:, None, None] + carry[join] * h1[:, None, None]
    out_rot = quat.mul(quat.from_rotvec(rv), quat.normalize(rot))
    return out_rot, inertialize_root(root, u, join, window, (r_prev, v_prev), (r_next, v_next))


def inertialize_root(
    root: np.ndarray,
    u: np.ndarray,
    join: np.ndarray,
    window: np.ndarray,
    prev: tuple[np.ndarray, np.ndarray],
    nxt: tuple[np.ndarray, np.ndarray],
) -> np.ndarray:
    """The roots of :func:`inertialize` alone (they do not depend on the rotations): ``prev`` and
    ``nxt`` are (root (K, 3), root velocity (K, 3) per count) at each join."""
    (r_prev, v_prev), (r_next, v_next) = prev, nxt
    root_carry = (v_prev - v_next) * window[:, None]
    rn = np.linalg.norm(root_carry, axis=1, keepdims=True)
    root_carry *= np.minimum(1.0, MAX_CARRY_M / np.maximum(rn, 1e-12))
    h0, h1 = _hermite(u)
    out_root: np.ndarray = root + (r_prev - r_next)[join] * h0[:, None] + root_carry[join] * h1[:, None]
    return out_root
