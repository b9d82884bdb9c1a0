"""dancers/NN.bvh: one dancer's whole show as BVH (centimetres, y up, root ``hips``; DESIGN.md)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from gunbu.errors import InputError
from gunbu.forked import Forked
from gunbu.motion import SKELETON
from gunbu.motion.bvh import write_bvh
from gunbu.motion.bvh_writer import CM_PER_M, _depth_first, euler_degrees, number_words
from gunbu.show import BakedShow
from gunbu.show.bake import SHARED_JOINTS

# Hundredths of a centimetre and of a degree are far below what a viewer or a rig can show, and keep
# seven dancers' four-minute files near 20 MB instead of 34 MB at six decimals.
BVH_DECIMALS = 2


def _runs(joints: set[int] | frozenset[int]) -> tuple[tuple[int, int], ...]:
    """The joints as runs [start, stop) of consecutive numbers: slices copy faster than index lists."""
    out: list[tuple[int, int]] = []
    for j in sorted(joints):
        if out and out[-1][1] == j:
            out[-1] = (out[-1][0], j + 1)
        else:
            out.append((j, j + 1))
    return tuple(out)


_SHARED = _runs(SHARED_JOINTS)
_OWN = _runs(set(range(SKELETON.n_joints)) - SHARED_JOINTS)


def _gather(a: np.ndarray, runs: tuple[tuple[int, int], ...]) -> np.ndarray:
    """``a[:, joints]`` of the joints in ``runs``."""
    return np.concatenate([a[:, start:stop] for start, stop in runs], axis=1)


def _scatter(out: np.ndarray, runs: tuple[tuple[int, int], ...], values: np.ndarray, offset: int = 0) -> None:
    """``out[:, offset + joints] = values`` of the joints in ``runs``."""
    at = 0
    for start, stop in runs:
        out[:, offset + start : offset + stop] = values[:, at : at + stop - start]
        at += stop - start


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
    angles and their texts are worked out once per pose (issue 17)."""
    n = int(baked.root_pos.shape[0])
    if len(paths) != n:
        raise InputError(f"{len(paths)} BVH paths for {n} dancers")
    if baked.pose_of is None or _depth_first(SKELETON.parents) != list(range(SKELETON.n_joints)):
        return [write_dancer_bvh(baked, k, p) for k, p in enumerate(paths)]
    out: list[Path] = [Path(p) for p in paths]
    poses: dict[int, list[int]] = {}
    for k, pose in enumerate(baked.pose_of.tolist()):
        poses.setdefault(int(pose), []).append(k)
    fps = float(baked.fps)
    for first, members in poses.items():
        shared_euler = euler_degrees(_gather(baked.rotations[first], _SHARED))
        shared = number_words(shared_euler, BVH_DECIMALS)
        for k in members:
            rot, root = baked.rotations[k], baked.root_pos[k]
            own = euler_degrees(_gather(rot, _OWN))
            words = _words(shared, own, np.asarray(root, dtype=float) * CM_PER_M)
            if words is not None:
                write_bvh(out[k], SKELETON, root, rot, fps, BVH_DECIMALS, words=words)
                continue
            # A value beyond the table of texts: the values written whole.
            euler = np.empty((baked.n_frames, SKELETON.n_joints, 3))
            _scatter(euler, _SHARED, shared_euler)
            _scatter(euler, _OWN, own)
            write_bvh(out[k], SKELETON, root, rot, fps, BVH_DECIMALS, euler=euler)
    return out


def _words(shared: np.ndarray | None, own: np.ndarray, root_cm: np.ndarray) -> np.ndarray | None:
    """A dancer's MOTION rows as :func:`number_words` (F, 3 + 3J): its root's and its own joints'
    words with the pose's ``shared`` ones; None when any is beyond the table."""
    own_words = number_words(own, BVH_DECIMALS)
    root_words = number_words(root_cm, BVH_DECIMALS)
    if shared is None or own_words is None or root_words is None:
        return None
    words = np.empty((len(root_cm), 1 + SKELETON.n_joints, 3), dtype=np.uint64)
    words[:, 0] = root_words
    _scatter(words, _SHARED, shared, offset=1)
    _scatter(words, _OWN, own_words, offset=1)
    return words.reshape(len(root_cm), -1)


def background_bvhs(baked: BakedShow, paths: Sequence[str | Path]) -> Forked:
    """:func:`write_dancer_bvhs` in a forked second process while the ``with`` block writes the rest
    of the scene (issue 17: a 20-minute show's 64 BVH files are seconds of work for the second
    core); written when the block ends where there is no second process (:mod:`gunbu.forked`)."""
    return Forked(lambda: write_dancer_bvhs(baked, paths))
