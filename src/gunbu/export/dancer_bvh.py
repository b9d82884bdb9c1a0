"""dancers/NN.bvh: one dancer's whole show as BVH (centimetres, y up, root ``hips``; DESIGN.md)."""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from gunbu.errors import InputError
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


class BackgroundBvhs:
    """:func:`write_dancer_bvhs` in a forked child process while this one writes the rest of the
    scene (issue 17: a 20-minute show's 64 BVH files are seconds of work for the second core). The
    child reads the baked show from the pages it shares with this process, so nothing is copied.

    Used as a context manager around the work done meanwhile; leaving it waits for the child. Where
    there is no fork (not Linux), or another thread runs (the sound's render: forking a process with
    threads risks locks they hold, and the synthesiser has the other core), the files are written
    here when the block ends. A child that fails to write says why (the same ``InputError``); one that
    dies is replaced by writing here.
    """

    def __init__(self, baked: BakedShow, paths: Sequence[str | Path]) -> None:
        self.baked, self.paths = baked, list(paths)
        self.pid = 0
        self.read_fd = -1

    def __enter__(self) -> BackgroundBvhs:
        if sys.platform != "linux" or threading.active_count() > 1 or len(self.paths) < 2:
            return self
        read_fd, write_fd = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: write, say what went wrong, and leave without the parent's exit work
            status = 0
            try:
                os.close(read_fd)
                write_dancer_bvhs(self.baked, self.paths)
            except InputError as e:
                os.write(write_fd, str(e).encode("utf-8", "replace"))
                status = 3
            except BaseException:
                status = 4
            finally:
                os._exit(status)
        os.close(write_fd)
        self.pid, self.read_fd = pid, read_fd
        return self

    def __exit__(self, kind: type[BaseException] | None, *_rest: object) -> None:
        if not self.pid:
            if kind is None:
                write_dancer_bvhs(self.baked, self.paths)
            return
        if kind is not None:  # the work beside it failed: the child's files are not wanted
            os.kill(self.pid, signal.SIGKILL)
        with os.fdopen(self.read_fd, "rb") as pipe:
            message = pipe.read().decode("utf-8", "replace")
        status = os.waitstatus_to_exitcode(os.waitpid(self.pid, 0)[1])
        if kind is not None:
            return
        if status == 3:
            raise InputError(message)
        if status != 0:
            write_dancer_bvhs(self.baked, self.paths)
