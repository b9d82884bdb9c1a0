"""Writing BVH files: Gunbu's skeleton (or any rig with the same fields) and a motion as BVH text.

Centimetres, y up, root joint ``hips`` (DESIGN.md, ``dancers/NN.bvh``), frame time ``1 / fps``;
rotation channels ``Zrotation Xrotation Yrotation`` (``R = Rz · Rx · Ry``, the order most tools
write). The MOTION block is formatted with array operations (:func:`format_numbers`): a show's seven
BVH files hold millions of values. Reading is :mod:`gunbu.motion.bvh`.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Protocol

import numpy as np
from scipy.spatial.transform import Rotation

from gunbu.errors import InputError
from gunbu.motion.clip import Clip
from gunbu.motion.skeleton import END_SITES_M, SKELETON

# The channel order the writer uses for every joint (a common choice of BVH exporters).
WRITE_ROTATION_ORDER = "ZXY"
CM_PER_M = 100.0
# Frame times the reader (gunbu.motion.bvh) takes and the writer writes: 1 to 1000 frames a second
# (capture runs at 24-480 fps). The writer's 7 decimals show 1 ms as 0.0010000, never as 0.
MIN_FRAME_TIME_S = 1e-3
MAX_FRAME_TIME_S = 1.0


class Hierarchy(Protocol):
    """What the BVH writer needs of a skeleton (Gunbu's :class:`~gunbu.motion.skeleton.Skeleton`, or
    any rig with VRM-like names): joint names, parents before children, offsets from the parent (m)."""

    @property
    def joint_names(self) -> tuple[str, ...]: ...

    @property
    def parents(self) -> np.ndarray: ...

    @property
    def offsets_m(self) -> np.ndarray: ...


# Decimals the writer accepts: beyond 9 a float64 has no more digits to give for centimetres.
MAX_DECIMALS = 9
# Every 4-digit group "0000".."9999" as one little block of ASCII, looked up by value.
_DIGIT_GROUPS = np.frombuffer("".join(f"{i:04d}" for i in range(10000)).encode("ascii"), dtype=np.uint32)


def format_numbers(values: np.ndarray, decimals: int) -> bytes:
    """Rows of numbers as ASCII text: ``decimals`` decimals rounded, trailing zeros (and a bare point)
    dropped, one space between values, one newline after each row (``12.3 -0.05 0 100``).

    The same numbers as ``f"{v:.{decimals}f}"`` up to the rounding of exact ties and without "-0",
    built with array operations: a show's BVH files hold millions of values, and formatting them
    one by one in Python was most of the writer's time. Values under ``_TABLE_LIMIT`` in the last
    decimal (a dance's centimetres and degrees at 2 decimals) are looked up whole in a table of
    their texts (issue 17: 64 dancers over 20 minutes are 150 million values).
    """
    v = np.asarray(values, dtype=float)
    if v.ndim != 2:
        raise InputError(f"format_numbers needs a (rows, columns) array, got shape {v.shape}")
    n_rows, n_cols = v.shape
    if v.size == 0:
        value: bytes = b"\n" * n_rows
        return value
    scaled = np.rint(v.reshape(-1) * 10.0**decimals)
    negative = scaled < 0
    np.abs(scaled, out=scaled)
    top = float(scaled.max())
    if top < _TABLE_LIMIT and decimals <= _TABLE_DECIMALS:
        return _by_table(scaled, negative, n_cols, decimals)
    if top >= 2.0**62:  # beyond int64: the slow path (never for a dance, whose values are cm and degrees)

        def one(x: float) -> str:
            text = f"{x:.{decimals}f}"
            text = text.rstrip("0").rstrip(".") if "." in text else text
            return "0" if text == "-0" else text

        return "".join(" ".join(map(one, row)) + "\n" for row in v.tolist()).encode("ascii")
    mag = scaled.astype(np.int32 if top < 2.0**31 else np.int64)
    chars, first, last = _texts(mag, negative, decimals, len(str(int(top))))
    chars.reshape(n_rows, n_cols, -1)[:, -1, -1] = ord("\n")
    value = chars[_kept_columns(first, last, chars.shape[1])].tobytes()
    return value


def _texts(
    mag: np.ndarray, negative: np.ndarray, decimals: int, n_top: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every value's text right-aligned in a row of characters, a space after it: the rows
    (N, width), the first column of each text and its last (trailing zeros dropped). ``mag`` are
    the magnitudes in the last decimal, ``n_top`` the digits of the largest."""
    n_digits = max(n_top, decimals + 1)  # at least one digit before the point
    point = 1 if decimals > 0 else 0
    width = 1 + n_digits + point + 1  # sign, digits, point, separator
    # Each value right-aligned in a row of ``width`` characters; ``first`` is its first column.
    extra = np.full(mag.size, decimals, dtype=np.int8)  # digits beyond the first
    for k in range(decimals + 1, n_digits):
        extra += mag >= 10**k
    n_groups = -(-n_digits // 4)
    groups = np.empty((mag.size, n_groups), dtype=np.uint32)
    rest = mag
    for g in range(n_groups - 1, 0, -1):
        rest, low = np.divmod(rest, 10000)
        groups[:, g] = _DIGIT_GROUPS[low]
    groups[:, 0] = _DIGIT_GROUPS[rest]
    digits = groups.view(np.uint8)[:, 4 * n_groups - n_digits :]
    chars = np.empty((mag.size, width), dtype=np.uint8)
    n_int = n_digits - decimals
    chars[:, 1 : 1 + n_int] = digits[:, :n_int]
    if point:
        chars[:, 1 + n_int] = ord(".")
        chars[:, 2 + n_int : width - 1] = digits[:, n_int:]
    chars[:, -1] = ord(" ")
    first = np.int8(width - 2 - point) - extra - negative
    signed = np.flatnonzero(negative)
    chars[signed, first[signed]] = ord("-")
    last = np.full(mag.size, width - 2, dtype=np.int8)  # the last character before the separator
    if point:
        zero = chars[:, width - 2] == ord("0")
        trailing = zero.astype(np.int8)
        for k in range(2, decimals + 1):
            zero &= chars[:, width - 1 - k] == ord("0")
            trailing += zero
        last -= trailing + zero  # an all-zero fraction loses its point too
    return chars, first, last


# The table of :func:`format_numbers`: magnitudes below this in the last decimal, for up to this many
# decimals, are texts of at most 6 characters (``999.99``), so a sign, the text and the separator fit
# in one 8-byte word.
_TABLE_LIMIT = 100_000
_TABLE_DECIMALS = 4
_TABLES: dict[int, np.ndarray] = {}


def _table(decimals: int) -> np.ndarray:
    """Every text of :func:`format_numbers` under ``_TABLE_LIMIT`` as one 8-byte word: NUL bytes,
    then the text and a space (the positive values, then the negative)."""
    if decimals not in _TABLES:
        mag = np.tile(np.arange(_TABLE_LIMIT, dtype=np.int32), 2)
        negative = np.repeat([False, True], _TABLE_LIMIT)
        negative[_TABLE_LIMIT] = False  # a value is negative only when it is not zero
        chars, first, last = _texts(mag, negative, decimals, len(str(_TABLE_LIMIT - 1)))
        width = chars.shape[1]
        shift = (6 - last).astype(np.intp)  # moves each text's end to column 6, before the space
        words = np.zeros((len(mag), 8), dtype=np.uint8)
        words[:, 7] = ord(" ")
        rows = np.arange(len(mag))
        for col in range(width - 1):
            on = (col >= first) & (col <= last)
            words[rows[on], col + shift[on]] = chars[on, col]
        _TABLES[decimals] = words.view(np.uint64)[:, 0].copy()
    return _TABLES[decimals]


def _by_table(scaled: np.ndarray, negative: np.ndarray, n_cols: int, decimals: int) -> bytes:
    """:func:`format_numbers` of magnitudes ``scaled`` (all under ``_TABLE_LIMIT``): each value's word
    looked up, the row ends made newlines, the NUL bytes before each text left out."""
    code = scaled.astype(np.intp)
    code += negative * _TABLE_LIMIT
    out = _table(decimals)[code]
    out.view(np.uint8).reshape(-1, n_cols, 8)[:, -1, 7] = ord("\n")
    value: bytes = out.tobytes().translate(None, b"\0")
    return value


def _kept_columns(first: np.ndarray, last: np.ndarray, width: int) -> np.ndarray:
    """(N, width) mask: columns ``first..last`` of each row and the separator (the last column)."""
    if width == 8:
        # Rows of 8 one-byte flags are one 64-bit word: look each row's mask up in a table of all
        # (first, last) pairs rather than comparing every column.
        cols = np.arange(8)
        table = (cols[None, None, :] >= cols[:, None, None]) & (
            cols[None, None, :] <= cols[None, :, None]
        ) | (cols == 7)[None, None, :]
        words = np.ascontiguousarray(table.reshape(64, 8)).view(np.uint64)[:, 0]
        code = first.astype(np.intp) * 8 + last
        value: np.ndarray = words[code].view(np.bool_).reshape(-1, 8)
        return value
    cols = np.arange(width, dtype=np.int8)
    keep = (cols >= first[:, None]) & (cols <= last[:, None])
    keep[:, -1] = True
    return keep


def _depth_first(parents: np.ndarray) -> list[int]:
    children: dict[int, list[int]] = {}
    for j, p in enumerate(parents):
        children.setdefault(int(p), []).append(j)
    order: list[int] = []
    todo = list(reversed(children.get(-1, [])))
    while todo:
        j = todo.pop()
        order.append(j)
        todo.extend(reversed(children.get(j, [])))
    return order


def _end_site_offset_m(skeleton: Hierarchy, j: int, ends: Mapping[str, Sequence[float]]) -> np.ndarray:
    """An End Site for a leaf joint: ``ends``' when it names the joint, else the bone continued."""
    name = skeleton.joint_names[j]
    if name in ends:
        return np.asarray(ends[name], dtype=float)
    off = np.asarray(skeleton.offsets_m[j], dtype=float)
    norm = float(np.linalg.norm(off))
    return off / norm * 0.08 if norm > 1e-9 else np.array([0.0, 0.08, 0.0])


def format_bvh(
    skeleton: Hierarchy,
    root_pos: np.ndarray,
    rotations: np.ndarray,
    fps: float,
    decimals: int = 6,
    end_sites_m: Mapping[str, Sequence[float]] = END_SITES_M,
) -> str:
    """The BVH text of a motion on ``skeleton`` (``joint_names``, ``parents``, ``offsets_m``).

    MOTION values are written with at most ``decimals`` decimals (centimetres and degrees), trailing
    zeros dropped; see :func:`format_numbers`. Leaf joints get the End Sites ``end_sites_m`` names
    (Gunbu's skeleton's by default), the others their bone continued.
    """
    return _bvh_bytes(skeleton, root_pos, rotations, fps, decimals, end_sites_m).decode("ascii")


def _bvh_bytes(
    skeleton: Hierarchy,
    root_pos: np.ndarray,
    rotations: np.ndarray,
    fps: float,
    decimals: int,
    end_sites_m: Mapping[str, Sequence[float]] = END_SITES_M,
    euler: np.ndarray | None = None,
) -> bytes:
    root_pos = np.asarray(root_pos, dtype=float)
    rotations = np.asarray(rotations)
    if not np.issubdtype(rotations.dtype, np.floating):
        rotations = rotations.astype(float)
    n_joints = len(skeleton.joint_names)
    if root_pos.ndim != 2 or root_pos.shape[1] != 3 or rotations.shape != (root_pos.shape[0], n_joints, 4):
        raise InputError(
            f"write_bvh needs root_pos (T,3) and rotations (T,{n_joints},4); "
            f"got {root_pos.shape} and {rotations.shape}"
        )
    if root_pos.shape[0] == 0:
        raise InputError("write_bvh: the motion has zero frames")
    if not (np.isfinite(root_pos).all() and np.isfinite(rotations).all()):
        raise InputError("write_bvh: the motion contains NaN or infinite values")
    if not (np.isfinite(fps) and MIN_FRAME_TIME_S <= 1.0 / fps <= MAX_FRAME_TIME_S if fps > 0 else False):
        raise InputError(
            f"write_bvh: fps must be from {1 / MAX_FRAME_TIME_S:g} to {1 / MIN_FRAME_TIME_S:g}, got {fps}"
        )
    if not (isinstance(decimals, int | np.integer) and 0 <= int(decimals) <= MAX_DECIMALS):
        raise InputError(
            f"write_bvh: decimals must be a whole number from 0 to {MAX_DECIMALS}, got {decimals!r}"
        )
    parents = np.asarray(skeleton.parents, dtype=int)
    order = _depth_first(parents)
    has_child = {int(p) for p in parents if p >= 0}
    rot_channels = " ".join(f"{a}rotation" for a in WRITE_ROTATION_ORDER)

    lines = ["HIERARCHY"]
    depth: dict[int, int] = {}
    open_stack: list[int] = []
    for j in order:
        p = int(parents[j])
        while open_stack and open_stack[-1] != p:  # close the finished subtrees
            done = open_stack.pop()
            lines.append("\t" * depth[done] + "}")
        depth[j] = len(open_stack)
        ind = "\t" * depth[j]
        off_cm = np.asarray(skeleton.offsets_m[j], dtype=float) * CM_PER_M
        lines.append(f"{ind}{'ROOT' if p < 0 else 'JOINT'} {skeleton.joint_names[j]}")
        lines.append(ind + "{")
        lines.append(f"{ind}\tOFFSET {off_cm[0]:.6f} {off_cm[1]:.6f} {off_cm[2]:.6f}")
        chans = f"6 Xposition Yposition Zposition {rot_channels}" if p < 0 else f"3 {rot_channels}"
        lines.append(f"{ind}\tCHANNELS {chans}")
        if j not in has_child:
            end = _end_site_offset_m(skeleton, j, end_sites_m) * CM_PER_M
            lines += [
                f"{ind}\tEnd Site",
                f"{ind}\t{{",
                f"{ind}\t\tOFFSET {end[0]:.6f} {end[1]:.6f} {end[2]:.6f}",
                f"{ind}\t}}",
            ]
        open_stack.append(j)
    while open_stack:
        done = open_stack.pop()
        lines.append("\t" * depth[done] + "}")

    n_frames = root_pos.shape[0]
    if euler is None:
        euler = euler_degrees(rotations)
    elif euler.shape != (n_frames, n_joints, 3):
        raise InputError(f"write_bvh: Euler angles of shape {euler.shape} for {rotations.shape} rotations")
    ordered = euler if order == list(range(n_joints)) else euler[:, order]
    values = np.concatenate([root_pos * CM_PER_M, ordered.reshape(n_frames, -1)], axis=1)
    lines += ["MOTION", f"Frames: {n_frames}", f"Frame Time: {1.0 / fps:.7f}"]
    return ("\n".join(lines) + "\n").encode("ascii") + format_numbers(values, int(decimals))


def euler_degrees(rotations: np.ndarray) -> np.ndarray:
    """The BVH channels' angles (..., 3), degrees in ``WRITE_ROTATION_ORDER``, of xyzw quaternions
    (..., 4): each quaternion's on its own, so a part of a motion gives the same numbers as the whole."""
    q = np.asarray(rotations, dtype=float)
    with warnings.catch_warnings():
        # Gimbal lock only means the Euler split is not unique; the composed rotation is still exact.
        warnings.simplefilter("ignore", UserWarning)
        euler = Rotation.from_quat(q.reshape(-1, 4)).as_euler(WRITE_ROTATION_ORDER, degrees=True)
    value: np.ndarray = euler.reshape(*q.shape[:-1], 3)
    return value


def write_bvh(
    path: str | Path,
    skeleton: Hierarchy,
    root_pos: np.ndarray,
    rotations: np.ndarray,
    fps: float,
    decimals: int = 6,
    euler: np.ndarray | None = None,
) -> Path:
    """Write a motion on ``skeleton`` as BVH: centimetres, y up, root ``hips``, frame time ``1/fps``.

    ``root_pos`` (T, 3) metres, ``rotations`` (T, J, 4) local xyzw; MOTION values with at most
    ``decimals`` decimals (2 is a hundredth of a centimetre and of a degree, plenty for dance). Written
    to a temporary file and moved into place, so a failed write never leaves half a file.
    ``euler``: the rotations' :func:`euler_degrees` (T, J, 3) when already known (dancers sharing
    joints compute them once).
    """
    path = Path(path)
    data = _bvh_bytes(skeleton, root_pos, rotations, fps, decimals, euler=euler)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        tmp.write_bytes(data)
        os.replace(tmp, path)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise InputError(f"{path}: cannot write the BVH file ({e.strerror})") from None
    return path


def write_clip(path: str | Path, clip: Clip) -> Path:
    """Write one move (a :class:`~gunbu.motion.clip.Clip` on Gunbu's skeleton) as BVH at its own fps."""
    return write_bvh(path, SKELETON, clip.root_pos, clip.rotations, clip.fps)
