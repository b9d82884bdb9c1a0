"""The bake's second pass: every dancer's feet locked and soles lifted onto the floor.

Dancers of one pose (the same sources on the same counts, :mod:`gunbu.show.bake`) read it and
compose its orientations once; each then has its own foot lock (:func:`gunbu.motion.footlock.lock_feet`),
the orientations of the legs it solved, the lift of its lowest sole onto the floor and its joint
speeds. A long show's poses are split between this process and a forked second one
(:mod:`gunbu.forked`, issue 17: the second core), which writes its dancers' results into arrays
shared with this one; every dancer's numbers are the same whichever process computes them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from gunbu.forked import Forked, can_fork, shared_array
from gunbu.motion import SKELETON
from gunbu.motion.footlock import lock_feet
from gunbu.motion.ik import LEGS
from gunbu.motion.skeleton import SOLE_HEIGHT_M

# The joints the foot lock solves again (the legs); the rest of a pose's orientations stay as danced.
LEG_JOINTS = tuple(SKELETON.index(name) for leg in LEGS for name in leg[:3])
# The joints whose rotations dancers of one pose share to the bit (the writers compute them once).
SHARED_JOINTS = frozenset(range(SKELETON.n_joints)) - frozenset(LEG_JOINTS)
_SOLE_JOINTS = tuple((SKELETON.index(name), SOLE_HEIGHT_M[name]) for leg in LEGS for name in leg[2:])
# Dancer-frames from which the pass is split between two processes (64 dancers over 52 s, 7 over
# 8 minutes): below it the fork costs more than it saves.
SPLIT_DANCER_FRAMES = 100_000
# What reading and composing a pose costs, in dancers' locks (profiled: about 0.9).
_POSE_COST = 1.0


def joint_speed_sum(joints: np.ndarray) -> np.ndarray:
    """One dancer's joint speeds summed over the joints, per frame step (F-1,), in metres per frame."""
    step = joints[1:] - joints[:-1]
    out: np.ndarray = np.sqrt(np.einsum("fjk,fjk->fj", step, step)).sum(axis=1)
    return out


def lock_and_lift(
    groups: Sequence[Sequence[int]],
    pose: Callable[[int], np.ndarray],
    root_all: np.ndarray,
    contacts: Sequence[tuple[np.ndarray, np.ndarray]],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every dancer's feet locked and soles lifted. ``groups``: the dancers of each pose; ``pose(k)``
    the rotations (F, J, 4) of dancer ``k``'s pose; ``root_all`` (N, F, 3) the placed roots;
    ``contacts`` each dancer's contact labels and where they are known (F, 2), (F,). Returns the
    lifted roots (N, F, 3), the rotations (N, F, J, 4) as float32, the planted feet the lock used
    (N, F, 2) and every dancer's joint speeds (N, F-1) (:func:`joint_speed_sum`)."""
    n, n_frames = root_all.shape[0], root_all.shape[1]
    split = can_fork() and len(groups) > 1 and n * n_frames >= SPLIT_DANCER_FRAMES
    make = shared_array if split else np.zeros
    out = (
        make(root_all.shape, np.float64),
        make((n, n_frames, SKELETON.n_joints, 4), np.float32),
        make((n, n_frames, 2), np.bool_),
        make((n, max(n_frames - 1, 0)), np.float64),
    )

    def run(part: Sequence[Sequence[int]]) -> None:
        for members in part:
            rot = pose(members[0])
            glob = SKELETON.orientations(rot)
            for k in members:
                _lock_one(k, rot, glob, root_all, contacts[k], out)
            del rot, glob

    if split:
        here, there = _halves(groups)
        with Forked(lambda: run(there)):
            run(here)
    else:
        run(groups)
    return out


def _halves(groups: Sequence[Sequence[int]]) -> tuple[list[Sequence[int]], list[Sequence[int]]]:
    """The poses in two parts of about equal work (the largest first, each to the lighter part)."""
    parts: tuple[list[Sequence[int]], list[Sequence[int]]] = ([], [])
    load = [0.0, 0.0]
    for members in sorted(groups, key=len, reverse=True):
        side = 0 if load[0] <= load[1] else 1
        parts[side].append(members)
        load[side] += _POSE_COST + len(members)
    return parts


def _lock_one(
    k: int,
    rot: np.ndarray,
    glob: np.ndarray,
    root_all: np.ndarray,
    contact: tuple[np.ndarray, np.ndarray],
    out: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
) -> None:
    """Dancer ``k``'s feet locked and soles lifted onto the floor, from the pose ``rot`` and its
    orientations ``glob``, into ``out``'s rows ``k`` (:func:`lock_and_lift`); ``root_all`` is only
    read, so a dancer done again gives the same numbers."""
    lifted, rots, used, speeds = out
    labels, known = contact
    root, new_rot, planted = lock_feet(SKELETON, root_all[k], rot, labels, known, orientations=glob)
    used[k] = planted
    rots[k] = new_rot
    # Only the legs were solved again: every other joint keeps the pose's orientations.
    legs = glob if new_rot is rot else SKELETON.reoriented(glob, new_rot, LEG_JOINTS)
    del new_rot
    pos_cm = SKELETON.positions(root, legs)
    lowest = np.minimum.reduce([pos_cm[j, 1] - legs[j][1, 1] * h for j, h in _SOLE_JOINTS])
    pos = np.ascontiguousarray(pos_cm.transpose(2, 0, 1))
    del pos_cm, legs
    lift = np.maximum(0.0, -lowest)
    lifted[k] = root
    lifted[k, :, 1] += lift
    pos[..., 1] += lift[:, None]
    speeds[k] = joint_speed_sum(pos)
