"""The move store in memory: the quantised frames and the move table, decoded on demand.

Read from a store folder by :func:`gunbu.motion.movestore.read_store` (layout:
:mod:`gunbu.motion.movestore_layout`). Reading is one ``np.load`` per array and one JSON parse;
:meth:`MoveStore.clip` turns a move into a :class:`~gunbu.motion.clip.Clip` (starting on its mark,
facing +z) and :meth:`MoveStore.join_frames` gives many moves' ends at once, in a few vectorised
numpy passes.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from gunbu.errors import DataError
from gunbu.motion.clip import Clip, MoveTags
from gunbu.motion.movestore_layout import INFO_FILE, MOVES_FILE, decode_frames
from gunbu.motion.skeleton import SKELETON


@dataclass(frozen=True)
class StoredMove:
    """One move of a store: ``n_frames`` frames of take ``take`` from its frame ``start``."""

    name: str
    take: str
    start: int
    n_frames: int
    counts: int
    tempo_bpm: float
    tags: MoveTags
    hits: tuple[float, ...] = ()
    info: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Take:
    """A kept span of a captured sequence, as stored: rows ``row .. row + n_frames`` of the arrays."""

    name: str
    row: int
    n_frames: int
    tempo_bpm: float
    info: dict[str, Any] = field(default_factory=dict)


def _yaw_of_hips(q: np.ndarray) -> np.ndarray:
    """Yaw (M,) of the hips' forward (+z) direction for quaternions (M, 4) xyzw."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    fx = 2.0 * (x * z + w * y)
    fz = 1.0 - 2.0 * (x * x + y * y)
    return np.asarray(np.arctan2(fx, fz))


def _turn_about_y(q: np.ndarray, yaw: float | np.ndarray) -> np.ndarray:
    """The quaternions (T, 4) rotated by ``yaw`` about the world vertical (left-multiplied); ``yaw`` is
    one angle, or one per quaternion (T,)."""
    c, s = np.cos(0.5 * yaw), np.sin(0.5 * yaw)
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    # (0, s, 0, c) ⊗ (x, y, z, w), Hamilton product in xyzw order.
    return np.stack([c * x + s * z, c * y + s * w, c * z - s * x, c * w - s * y], axis=1)


def _on_mark(root: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """Turn and move a move in place (``rot``'s hips too) so it starts at x = z = 0 facing +z."""
    yaw = float(_yaw_of_hips(rot[:1, 0])[0])
    c, s = np.cos(-yaw), np.sin(-yaw)
    dx = root[:, 0] - root[0, 0]
    dz = root[:, 2] - root[0, 2]
    root[:, 0] = c * dx + s * dz
    root[:, 2] = -s * dx + c * dz
    rot[:, 0] = _turn_about_y(rot[:, 0], -yaw)
    return root


@dataclass
class MoveStore:
    """A store read into memory: the quantised frames and the move table (as columns); the rows, their
    tags and the clips are built on demand, so a table of thousands of moves loads in milliseconds.

    With ``mirrors``, every mirrorable move also has a ``<name>_mirror`` (reflected left/right,
    :meth:`Clip.mirrored`), decoded on demand too.
    """

    path: Path
    joint_names: tuple[str, ...]
    fps: float
    takes: dict[str, Take]
    frames_q: np.ndarray  # (N, 3 + 3J) int16, as stored
    contact_bits: np.ndarray  # (N,) uint8
    meta: dict[str, Any]
    columns: dict[str, Any]  # the move table: name, take, start, frames, counts, tempo_bpm, hits, tags
    mirrors: bool = False
    _index: dict[str, tuple[int, bool]] = field(default_factory=dict, repr=False)
    _rows: dict[int, StoredMove] = field(default_factory=dict, repr=False)
    _decoded: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)
    _info: dict[str, dict[str, Any]] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        names = self.columns["name"]
        self._index.update({n: (i, False) for i, n in enumerate(names)})
        if self.mirrors:
            mirrorable = self.columns["tags"].get("mirrorable", [True] * len(names))
            self._index.update({f"{n}_mirror": (i, True) for i, n in enumerate(names) if mirrorable[i]})
        self._take_list = [self.takes[t] for t in self.columns["take_names"]]

    def names(self) -> list[str]:
        return sorted(self._index)

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def __len__(self) -> int:
        return len(self._index)

    @property
    def moves(self) -> list[StoredMove]:
        """Every stored move's row (not the mirrors), in table order."""
        return [self._row(i) for i in range(len(self.columns["name"]))]

    def entry(self, name: str) -> StoredMove:
        """The table row of a move (a mirror shares its original's row and name, its tags reflected)."""
        i, mirror = self._index[name]
        row = self._row(i)
        return replace(row, tags=row.tags.mirrored()) if mirror else row

    def info(self, name: str) -> dict[str, Any]:
        """The build's measures of a move (``info.json``, read on first use)."""
        if self._info is None:
            path = self.path / INFO_FILE
            try:
                self._info = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}
            except (OSError, ValueError) as e:
                raise DataError(f"{path}: cannot read the move measures ({e.__class__.__name__})") from None
        return dict(self._info.get(self.entry(name).name, {}))

    def _row(self, i: int) -> StoredMove:
        row = self._rows.get(i)
        if row is None:
            c = self.columns
            tags = {k: v[i] for k, v in c["tags"].items()}
            try:
                move_tags = MoveTags(**tags)
            except (TypeError, DataError) as e:
                raise DataError(f"{self.path / MOVES_FILE}: move {c['name'][i]}: {e}") from None
            row = StoredMove(
                name=c["name"][i],
                take=c["take_names"][int(c["take"][i])],
                start=int(c["start"][i]),
                n_frames=int(c["frames"][i]),
                counts=int(c["counts"][i]),
                tempo_bpm=float(c["tempo_bpm"][i]),
                tags=move_tags,
                hits=tuple(float(h) for h in c["hits"][i]),
            )
            self._rows[i] = row
        return row

    def frames_of(self, move: StoredMove) -> slice:
        take = self.takes[move.take]
        return slice(take.row + move.start, take.row + move.start + move.n_frames)

    def contacts(self, name: str) -> np.ndarray:
        """Planted feet (T, 2) left/right over the move's frames (swapped for a mirror)."""
        i, mirror = self._index[name]
        bits = self.contact_bits[self._slice(i)]
        out = np.stack([(bits & 1) > 0, (bits & 2) > 0], axis=1)
        return out[:, ::-1].copy() if mirror else out

    def _slice(self, i: int) -> slice:
        take = self._take_list[int(self.columns["take"][i])]
        a = take.row + int(self.columns["start"][i])
        return slice(a, a + int(self.columns["frames"][i]))

    @property
    def root_m(self) -> np.ndarray:
        return self.decoded()[0]

    @property
    def rotations(self) -> np.ndarray:
        return self.decoded()[1]

    def decoded(self) -> tuple[np.ndarray, np.ndarray]:
        """All frames decoded at once (root (N, 3) m, rotations (N, J, 4)); kept for later calls."""
        if self._decoded is None:
            self._decoded = decode_frames(self.frames_q, len(self.joint_names))
        return self._decoded

    def join_frames(self, names: list[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The first two and last two frames of each move on its mark (root (M, 4, 3), rotations
        (M, 4, J, 4)) and each move's counts per frame (M,), decoding only those rows, all at once
        (the transition network's join features)."""
        idx = [self._index[n] for n in names]
        i = np.array([k for k, _ in idx], dtype=int)
        mirror = np.array([m for _, m in idx], dtype=bool)
        take_row = np.array([t.row for t in self._take_list], dtype=int)
        a = (
            take_row[np.asarray(self.columns["take"], dtype=int)[i]]
            + np.asarray(self.columns["start"], dtype=int)[i]
        )
        n_frames = np.asarray(self.columns["frames"], dtype=int)[i]
        rows = np.stack([a, a + 1, a + n_frames - 2, a + n_frames - 1], axis=1)
        root, rot = decode_frames(np.asarray(self.frames_q[rows.ravel()]), len(self.joint_names))
        root = root.reshape(len(names), 4, 3)
        rot = rot.reshape(len(names), 4, len(self.joint_names), 4)
        yaw = _yaw_of_hips(rot[:, 0, 0])
        c, s = np.cos(-yaw)[:, None], np.sin(-yaw)[:, None]
        dx = root[..., 0] - root[:, :1, 0]
        dz = root[..., 2] - root[:, :1, 2]
        root[..., 0] = c * dx + s * dz
        root[..., 2] = -s * dx + c * dz
        hips = rot[:, :, 0].reshape(-1, 4)
        rot[:, :, 0] = _turn_about_y(hips, np.repeat(-yaw, 4)).reshape(len(names), 4, 4)
        if mirror.any():
            m = rot[mirror][:, :, SKELETON.mirror_index]
            m[..., 1] *= -1.0
            m[..., 2] *= -1.0
            rot[mirror] = m
            root[mirror, :, 0] *= -1.0
        counts = np.asarray(self.columns["counts"], dtype=float)[i]
        return root, rot, counts / (n_frames - 1)

    def clip(self, name: str) -> Clip:
        """One move as a Clip on its mark: the hips start at x = z = 0 facing the audience (+z)."""
        i, mirror = self._index[name]
        move = self._row(i)
        sl = self._slice(i)
        if self._decoded is not None:
            root, rot = self._decoded[0][sl].copy(), self._decoded[1][sl].copy()
        else:
            root, rot = decode_frames(self.frames_q[sl], len(self.joint_names))
        clip = Clip(
            name=move.name,
            root_pos=_on_mark(root, rot),
            rotations=rot,
            fps=self.fps,
            counts=move.counts,
            tempo_bpm=move.tempo_bpm,
            tags=move.tags,
            hits=move.hits,
        )
        return clip.mirrored() if mirror else clip
