"""dancers/NN.bvh: one dancer's whole show as BVH (centimetres, y up, root ``hips``; DESIGN.md)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from gunbu.errors import InputError
from gunbu.forked import Forked
from gunbu.motion import SKELETON
from gunbu.motion.bvh import write_bvh
from gunbu.motion.bvh_writer import euler_degrees
from gunbu.show import BakedShow
from gunbu.show.bake import SHARED_JOINTS

# Hundredths of a centimetre and of a degree are far below what a viewer or a rig can show, and keep
# seven dancers' four-minute files near 20 MB instead of 34 MB at six decimals.
BVH_DECIMALS = 2
_SHARED = np.array(sorted(SHARED_JOINTS))
_OWN = np.array(sorted(set(range(SKELETON.n_joints)) - SHARED_JOINTS))


def write_dancer_bvh(baked: BakedShow, dancer: int, path: str | Path) -> Path:
    """Write the 0-based ``dancer``'s baked motion (stage space, show fps) with gunbu.motion's BVH writer."""
    n = int(baked.root_pos.shape[0])
    if not 0 <= int(dancer) < n:
        raise InputError(f"dancer {dancer} is not in the show (dancers 0..{n - 1})")
    return write_bvh(
        Path(path), SKELETON, baked.root_pos[dancer], baked.rotations[dancer], float(baked.fps), BVH_DECIMALS
    )


def write_dancer_bvhs(baked: BakedShow, paths: Sequence[str | Path]) -> list[Path]:
    """Every dancer's :func:`write_dancer_bvh` (``paths`` in dancer order), the same files: dancers of
    one pose (``BakedShow.pose_of``) share the rotations of every joint but the legs, whose Euler
    angles are worked out once per pose (issue 17)."""
    n = int(baked.root_pos.shape[0])
    if len(paths) != n:
        raise InputError(f"{len(paths)} BVH paths for {n} dancers")
    if baked.pose_of is None:
        return [write_dancer_bvh(baked, k, p) for k, p in enumerate(paths)]
    out: list[Path] = [Path(p) for p in paths]
    poses: dict[int, list[int]] = {}
    for k, pose in enumerate(baked.pose_of.tolist()):
        poses.setdefault(int(pose), []).append(k)
    euler = np.empty((baked.n_frames, SKELETON.n_joints, 3))
    for first, members in poses.items():
        euler[:, _SHARED] = euler_degrees(baked.rotations[first][:, _SHARED])
        for k in members:
            rot = baked.rotations[k]
            euler[:, _OWN] = euler_degrees(rot[:, _OWN])
            write_bvh(out[k], SKELETON, baked.root_pos[k], rot, float(baked.fps), BVH_DECIMALS, euler=euler)
    return out


def background_bvhs(baked: BakedShow, paths: Sequence[str | Path]) -> Forked:
    """:func:`write_dancer_bvhs` in a forked second process while the ``with`` block writes the rest
    of the scene (issue 17: a 20-minute show's 64 BVH files are seconds of work for the second
    core); written when the block ends where there is no second process (:mod:`gunbu.forked`)."""
    return Forked(lambda: write_dancer_bvhs(baked, paths))
