"""BVH motion capture files: a small reader and writer over numpy arrays.

A BVH file is a joint hierarchy (offsets, per-joint channel lists, End Sites) followed by a MOTION
block of one row of channel values per frame. The reader returns the hierarchy as arrays
(:class:`BvhSkeleton`) and the MOTION block as one (F, C) array; :func:`local_rotations` and
:func:`forward_kinematics` turn those into quaternions and global positions, vectorised over frames.

Conventions (the BVH de-facto standard, as Biovision, CMU's converters, MotionBuilder and Blender
read it): a joint's rotation channels, listed e.g. ``Zrotation Xrotation Yrotation``, compose as
``R = Rz · Rx · Ry`` acting on column vectors in the joint's frame, i.e. *intrinsic* rotations in
the listed order, scipy's upper-case Euler sequence ``"ZXY"``. A joint with position channels takes
them as its local translation (replacing its OFFSET); joints without take their OFFSET.

The writer (:mod:`gunbu.motion.bvh_writer`, whose functions this module also offers) exports
Gunbu's skeleton in centimetres, y up, root joint ``hips`` (DESIGN.md, ``dancers/NN.bvh``), frame
time ``1 / fps``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from gunbu.errors import InputError
from gunbu.limits import MAX_SONG_S
from gunbu.motion.bvh_writer import MAX_FRAME_TIME_S, MIN_FRAME_TIME_S
from gunbu.motion.skeleton import forward_kinematics as chain_kinematics

# Files above this size are refused before reading: the longest real takes (minutes at 120 fps with
# ~100 channels) are tens of MB; a 1 GB "BVH" is a mistake, and reading it would exhaust memory.
MAX_BVH_BYTES = 256 * 1024 * 1024
# Limits checked while reading, before the work they would cause (issue 17). Real skeletons have 20 to
# 150 joints (with fingers), nested 10 to 20 deep; a take of 10 minutes at 120 fps with 70 joints is
# 5 million joint-frames, which forward kinematics turns into ~0.5 GB of rotation matrices.
MAX_BVH_JOINTS = 1000
MAX_BVH_DEPTH = 64
MAX_BVH_FRAMES = 100_000
MAX_BVH_JOINT_FRAMES = 6_000_000
MAX_BVH_SECONDS = MAX_SONG_S  # the one length limit of every input

_POSITION_CHANNELS = ("Xposition", "Yposition", "Zposition")
_ROTATION_CHANNELS = ("Xrotation", "Yrotation", "Zrotation")


@dataclass(frozen=True)
class BvhSkeleton:
    """The HIERARCHY of a BVH file as arrays, in file (depth-first) order.

    ``offsets`` and ``end_offsets`` are in the file's own units; ``end_offsets[j]`` is the End Site
    of joint ``j`` (NaN when it has none). ``channels[j]`` lists joint ``j``'s channel names in file
    order; its values are columns ``channel_start[j] : channel_start[j] + len(channels[j])`` of the
    motion array.
    """

    names: tuple[str, ...]
    parents: np.ndarray  # (J,) int, -1 for the root
    offsets: np.ndarray  # (J, 3)
    channels: tuple[tuple[str, ...], ...]
    end_offsets: np.ndarray  # (J, 3), NaN rows where a joint has no End Site
    frame_time_s: float
    source: str = "<bvh>"

    @property
    def n_joints(self) -> int:
        return len(self.names)

    @property
    def n_channels(self) -> int:
        return int(sum(len(c) for c in self.channels))

    @property
    def channel_start(self) -> np.ndarray:
        sizes = np.array([len(c) for c in self.channels], dtype=int)
        return np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(int)

    @property
    def fps(self) -> float:
        return 1.0 / self.frame_time_s

    def index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise InputError(f"{self.source}: no joint named {name!r}") from None


# -- reading ---------------------------------------------------------------------------------------


def read_bvh(path: str | Path) -> tuple[BvhSkeleton, np.ndarray]:
    """Read a BVH file: its hierarchy and its motion, an (F, C) array of channel values.

    Raises :class:`InputError` (one line naming the file) for a missing, oversized or malformed file.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such BVH file")
    size = path.stat().st_size
    if size > MAX_BVH_BYTES:
        raise InputError(
            f"{path}: file is {size / 2**20:.0f} MiB; BVH files above "
            f"{MAX_BVH_BYTES // 2**20} MiB are refused (split the take into shorter files)"
        )
    raw = path.read_bytes()
    if b"\0" in raw[:4096]:
        raise InputError(f"{path}: not a BVH text file (binary data); give a .bvh motion capture file")
    return parse_bvh(raw.decode("utf-8", errors="replace"), source=str(path))


def parse_bvh(text: str, source: str = "<bvh>") -> tuple[BvhSkeleton, np.ndarray]:
    """Parse BVH text (see :func:`read_bvh`); ``source`` names it in error messages."""
    head, sep, tail = text.partition("MOTION")
    if not sep:
        raise InputError(f"{source}: no MOTION section; a BVH file needs HIERARCHY then MOTION")
    names, parents, offsets, channels, end_offsets = _parse_hierarchy(head, source)
    n_channels = sum(len(c) for c in channels)
    frame_time_s, motion = _parse_motion(tail, n_channels, len(names), source)
    skel = BvhSkeleton(
        names=tuple(names),
        parents=np.array(parents, dtype=int),
        offsets=np.array(offsets, dtype=float).reshape(-1, 3),
        channels=tuple(channels),
        end_offsets=np.array(end_offsets, dtype=float).reshape(-1, 3),
        frame_time_s=frame_time_s,
        source=source,
    )
    return skel, motion


def _parse_hierarchy(
    head: str, source: str
) -> tuple[list[str], list[int], list[list[float]], list[tuple[str, ...]], list[list[float]]]:
    """(names, parents, offsets, channels, End Site offsets) of the HIERARCHY block."""
    h = _Hierarchy(head.split(), source)
    if not h.tokens or h.tokens[0] != "HIERARCHY":
        raise InputError(f"{source}: does not start with HIERARCHY; not a BVH file")
    h.i = 1
    while h.i < len(h.tokens):
        tok = h.tokens[h.i]
        step = h.STEPS.get(tok)
        if step is None:
            raise InputError(f"{source}: unexpected {tok!r} in HIERARCHY")
        step(h, tok)
    if not h.names:
        raise InputError(f"{source}: HIERARCHY has no ROOT joint")
    if h.stack or h.pending is not None:
        raise InputError(f"{source}: HIERARCHY has unbalanced braces; the file is truncated or malformed")
    return h.names, h.parents, h.offsets, h.channels, h.end_offsets


class _Hierarchy:
    """The state of reading a HIERARCHY block token by token (one method per keyword)."""

    def __init__(self, tokens: list[str], source: str) -> None:
        self.tokens, self.source, self.i = tokens, source, 0
        self.names: list[str] = []
        self.known: set[str] = set()  # the names, for a check in constant time (100,000 joints)
        self.parents: list[int] = []
        self.offsets: list[list[float]] = []
        self.channels: list[tuple[str, ...]] = []
        self.end_offsets: list[list[float]] = []
        self.stack: list[int] = []  # joint indices; -2 marks an End Site block
        self.pending: int | None = None  # a joint (or -2) declared, waiting for its "{"

    def need(self, k: int) -> list[str]:
        if self.i + k > len(self.tokens):
            raise InputError(f"{self.source}: HIERARCHY ends in the middle of a joint; the file is truncated")
        return self.tokens[self.i : self.i + k]

    def floats(self, vals: list[str], what: str) -> list[float]:
        try:
            out = [float(v) for v in vals]
        except ValueError:
            raise InputError(f"{self.source}: bad number in {what}: {' '.join(vals)}") from None
        if not np.isfinite(out).all():
            raise InputError(f"{self.source}: NaN or infinite value in {what}")
        return out

    def joint(self, tok: str) -> None:
        source, names, stack = self.source, self.names, self.stack
        if tok == "ROOT" and names:
            raise InputError(f"{source}: more than one ROOT; only single-skeleton BVH files are supported")
        if tok == "JOINT" and not stack:
            raise InputError(f"{source}: JOINT outside the ROOT block")
        (name,) = self.need(2)[1:]
        if name in self.known:
            raise InputError(f"{source}: joint name {name!r} appears twice")
        if len(names) >= MAX_BVH_JOINTS:
            raise InputError(
                f"{source}: more than {MAX_BVH_JOINTS} joints; a dancer's skeleton has far fewer"
            )
        names.append(name)
        self.known.add(name)
        self.parents.append(stack[-1] if stack else -1)
        if self.parents[-1] == -2:
            raise InputError(f"{source}: a joint inside an End Site block")
        self.offsets.append([0.0, 0.0, 0.0])
        self.channels.append(())
        self.end_offsets.append([np.nan] * 3)
        self.pending = len(names) - 1
        self.i += 2

    def end_site(self, tok: str) -> None:
        if not self.stack or self.stack[-1] < 0:
            raise InputError(f"{self.source}: End Site outside a joint")
        self.pending = -2
        self.i += 2  # "End Site"

    def open_block(self, tok: str) -> None:
        if self.pending is None:
            raise InputError(f"{self.source}: unexpected '{{' in HIERARCHY")
        if len(self.stack) >= MAX_BVH_DEPTH + 1:  # + 1: an End Site block inside the deepest joint
            raise InputError(
                f"{self.source}: joints nested more than {MAX_BVH_DEPTH} deep; a dancer's skeleton is "
                "far shallower"
            )
        self.stack.append(self.pending)
        self.pending = None
        self.i += 1

    def close_block(self, tok: str) -> None:
        if not self.stack:
            raise InputError(f"{self.source}: unbalanced '}}' in HIERARCHY")
        self.stack.pop()
        self.i += 1

    def offset(self, tok: str) -> None:
        if not self.stack:
            raise InputError(f"{self.source}: OFFSET outside a joint")
        vals = self.floats(self.need(4)[1:], "an OFFSET")
        if self.stack[-1] == -2:
            self.end_offsets[self.stack[-2]] = vals
        else:
            self.offsets[self.stack[-1]] = vals
        self.i += 4

    def channel_list(self, tok: str) -> None:
        source, stack = self.source, self.stack
        if not stack or stack[-1] < 0:
            raise InputError(f"{source}: CHANNELS outside a joint")
        try:
            n = int(self.need(2)[1])
        except ValueError:
            raise InputError(f"{source}: CHANNELS must be followed by a count") from None
        chans = tuple(self.need(2 + n)[2:])
        bad = [c for c in chans if c not in _POSITION_CHANNELS + _ROTATION_CHANNELS]
        if bad or len(set(chans)) != len(chans) or not 0 <= n <= 6:
            raise InputError(f"{source}: joint {self.names[stack[-1]]!r} has bad CHANNELS {' '.join(chans)}")
        self.channels[stack[-1]] = chans
        self.i += 2 + n

    STEPS: dict[str, Callable[[_Hierarchy, str], None]] = {
        "ROOT": joint,
        "JOINT": joint,
        "End": end_site,
        "{": open_block,
        "}": close_block,
        "OFFSET": offset,
        "CHANNELS": channel_list,
    }


def _parse_motion(tail: str, n_channels: int, n_joints: int, source: str) -> tuple[float, np.ndarray]:
    lines = tail.split("\n")
    header: dict[str, str] = {}
    k = 1  # lines[0] is what followed the word MOTION on its line
    while k < len(lines) and len(header) < 2:
        line = lines[k].strip()
        k += 1
        if not line:
            continue
        key, colon, value = line.partition(":")
        key = " ".join(key.split())
        if not colon or key not in ("Frames", "Frame Time"):
            raise InputError(f"{source}: MOTION needs 'Frames:' and 'Frame Time:' lines, found {line[:40]!r}")
        header[key] = value.strip()
    try:
        n_frames = int(header["Frames"])
        frame_time_s = float(header["Frame Time"])
    except (KeyError, ValueError):
        raise InputError(
            f"{source}: MOTION needs a whole number after 'Frames:' and seconds after 'Frame Time:'"
        ) from None
    if n_frames <= 0:
        raise InputError(f"{source}: has zero frames of motion; nothing to import")
    if not (np.isfinite(frame_time_s) and MIN_FRAME_TIME_S <= frame_time_s <= MAX_FRAME_TIME_S):
        raise InputError(
            f"{source}: Frame Time must be from {MIN_FRAME_TIME_S:g} to {MAX_FRAME_TIME_S:g} s "
            f"(1 to 1000 frames a second), got {header['Frame Time'][:20]}"
        )
    _check_amount(source, n_frames, frame_time_s, n_joints)
    rows = [ln for ln in lines[k:] if ln.strip()]
    if len(rows) != n_frames:
        raise InputError(f"{source}: 'Frames: {n_frames}' but the MOTION block has {len(rows)} rows")
    if n_channels == 0:
        return frame_time_s, np.zeros((n_frames, 0))
    try:
        # np.loadtxt parses in C and checks that every row has the same number of columns.
        motion = np.loadtxt(rows, dtype=float, ndmin=2)
    except ValueError:
        raise InputError(f"{source}: {_first_bad_row(rows, n_channels)}") from None
    if motion.shape[1] != n_channels:
        raise InputError(
            f"{source}: MOTION rows have {motion.shape[1]} values but the HIERARCHY declares "
            f"{n_channels} channels"
        )
    bad = ~np.isfinite(motion)
    if bad.any():
        frame = int(np.argwhere(bad)[0, 0])
        raise InputError(f"{source}: NaN or infinite value in MOTION frame {frame + 1} of {n_frames}")
    return frame_time_s, motion


def _check_amount(source: str, n_frames: int, frame_time_s: float, n_joints: int) -> None:
    """Refuse a take over the limits from its header, before its rows are read."""
    seconds = n_frames * frame_time_s
    if n_frames > MAX_BVH_FRAMES or seconds > MAX_BVH_SECONDS:
        raise InputError(
            f"{source}: {n_frames} frames ({seconds / 60:.0f} minutes); Gunbu reads takes of up to "
            f"{MAX_BVH_FRAMES} frames and {MAX_BVH_SECONDS / 60:.0f} minutes, split the take into shorter files"
        )
    if n_frames * n_joints > MAX_BVH_JOINT_FRAMES:
        raise InputError(
            f"{source}: {n_frames} frames of {n_joints} joints is more motion than Gunbu reads at once; "
            "split the take into shorter files"
        )


def _first_bad_row(rows: list[str], n_channels: int) -> str:
    """What is wrong with the first MOTION row numpy could not read (only called on failure)."""
    for k, row in enumerate(rows):
        values = row.split()
        if len(values) != n_channels:
            return (
                f"MOTION frame {k + 1} of {len(rows)} has {len(values)} values but the HIERARCHY "
                f"declares {n_channels} channels"
            )
        for v in values:
            try:
                float(v)
            except ValueError:
                return f"MOTION frame {k + 1} of {len(rows)} has a value that is not a number: {v[:20]!r}"
    return f"MOTION block is not {n_channels} numbers per frame"


# -- interpreting ----------------------------------------------------------------------------------


def local_rotations(skel: BvhSkeleton, motion: np.ndarray) -> np.ndarray:
    """Local joint rotations (F, J, 4) xyzw from the rotation channels (identity where absent)."""
    motion = np.asarray(motion, dtype=float)
    n_frames = motion.shape[0]
    quats = np.zeros((n_frames, skel.n_joints, 4))
    quats[..., 3] = 1.0
    starts = skel.channel_start
    # Group joints by their rotation order so each group is one vectorised scipy call.
    groups: dict[str, list[tuple[int, list[int]]]] = {}
    for j, chans in enumerate(skel.channels):
        cols = [int(starts[j]) + c for c, name in enumerate(chans) if name in _ROTATION_CHANNELS]
        if not cols:
            continue
        order = "".join(chans[c - int(starts[j])][0] for c in cols)  # e.g. "ZXY"
        groups.setdefault(order, []).append((j, cols))
    for order, members in sorted(groups.items()):
        joints = [j for j, _ in members]
        # Row-major (frame, joint, axis) -> one Euler triple per (frame, joint).
        angles = motion[:, [c for _, cols in members for c in cols]].reshape(-1, len(order))
        # Upper case = intrinsic: R = R_first · R_second · R_third, BVH's composition.
        rot = Rotation.from_euler(order, angles, degrees=True)
        quats[:, joints] = rot.as_quat().reshape(n_frames, len(joints), 4)
    return quats


def local_translations(skel: BvhSkeleton, motion: np.ndarray) -> np.ndarray:
    """Local joint translations (F, J, 3): position channels where a joint has them, else its OFFSET."""
    motion = np.asarray(motion, dtype=float)
    trans = np.tile(skel.offsets, (motion.shape[0], 1, 1))
    starts = skel.channel_start
    for j, chans in enumerate(skel.channels):
        for c, name in enumerate(chans):
            if name in _POSITION_CHANNELS:
                trans[:, j, _POSITION_CHANNELS.index(name)] = motion[:, starts[j] + c]
    return trans


def forward_kinematics(skel: BvhSkeleton, motion: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Global joint positions (F, J, 3), global rotations (F, J, 4) and End Site positions (F, J, 3).

    Positions are in the file's units. End Site rows are NaN for joints without one.
    """
    trans = local_translations(skel, motion)
    root = int(np.flatnonzero(skel.parents < 0)[0])
    pos, glob = chain_kinematics(skel.parents, trans[:, root], local_rotations(skel, motion), trans)
    ends = np.full(pos.shape, np.nan)
    has_end = np.isfinite(skel.end_offsets).all(axis=1)
    ends[:, has_end] = pos[:, has_end] + np.einsum(
        "fjik,jk->fji", glob[:, has_end], skel.end_offsets[has_end]
    )
    glob_q = Rotation.from_matrix(glob.reshape(-1, 3, 3)).as_quat().reshape(pos.shape[0], pos.shape[1], 4)
    return pos, glob_q, ends


# The writer's functions, so that ``bvh.write_bvh`` reads as before (defined in bvh_writer).
from gunbu.motion.bvh_writer import (  # noqa: E402
    CM_PER_M,
    MAX_DECIMALS,
    WRITE_ROTATION_ORDER,
    Hierarchy,
    format_bvh,
    format_numbers,
    write_bvh,
    write_clip,
)

__all__ = [
    "CM_PER_M",
    "MAX_BVH_BYTES",
    "MAX_DECIMALS",
    "WRITE_ROTATION_ORDER",
    "BvhSkeleton",
    "Hierarchy",
    "format_bvh",
    "format_numbers",
    "forward_kinematics",
    "local_rotations",
    "local_translations",
    "parse_bvh",
    "read_bvh",
    "write_bvh",
    "write_clip",
]
