"""A compact, shippable store of captured moves: quantised takes plus a table of moves cut from them.

Layout of a store folder (``gunbu/data/moves/aist/`` for the AIST++ library):

- ``frames.npy`` — int16 (N, 3 + 3·J): per frame of every kept take, the hips position in
  millimetres, then each joint's local rotation as a rotation vector in units of π/32767 rad
  (|v| ≤ π, so every rotation fits; the quantisation step is 0.0055°).
- ``contacts.npy`` — uint8 (N,): bit 0 the left foot is planted, bit 1 the right.
- ``moves.json`` — ``gunbu.move-store/1``: the joint names, fps, the takes (name, first row, frames,
  tempo) and the moves as columns (one list per field, quick to parse): name, take, first frame in
  the take, frames, counts, tempo, hits and tags (:class:`~gunbu.motion.clip.MoveTags`, a column
  per field);
- ``info.json`` — the build's measures of each move (kind, eight, excursion, …), read on demand.

Moves overlap freely (an eight and its halves share their frames), so each captured frame is stored
once. Reading is one ``np.load`` per array and one JSON parse; :meth:`MoveStore.clips` turns the
moves into :class:`~gunbu.motion.clip.Clip` objects (each starting on its mark, facing +z), all in
a few vectorised numpy passes.
"""

from __future__ import annotations

import gc
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gunbu.errors import DataError
from gunbu.motion.clip import Clip, MoveTags
from gunbu.motion.skeleton import SKELETON, Skeleton

STORE_FORMAT = "gunbu.move-store/1"
ROT_UNIT_RAD = np.pi / 32767.0
ROOT_UNIT_M = 0.001
FRAMES_FILE = "frames.npy"
CONTACTS_FILE = "contacts.npy"
MOVES_FILE = "moves.json"
INFO_FILE = "info.json"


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


def quantise_rotations(rotations: np.ndarray) -> np.ndarray:
    """Local quaternions (T, J, 4) xyzw → int16 rotation vectors (T, J, 3)."""
    q = np.asarray(rotations, dtype=float)
    q = np.where(q[..., 3:4] < 0, -q, q)  # w >= 0: the rotation vector of the short way, |v| <= π
    xyz = q[..., :3]
    s = np.linalg.norm(xyz, axis=-1)
    angle = 2.0 * np.arctan2(s, q[..., 3])
    with np.errstate(invalid="ignore", divide="ignore"):
        k = np.where(s > 1e-12, angle / np.maximum(s, 1e-300), 2.0)
    v = xyz * k[..., None]
    return np.asarray(np.clip(np.round(v / ROT_UNIT_RAD), -32767, 32767).astype(np.int16))


def dequantise_rotations(rotvec_q: np.ndarray) -> np.ndarray:
    """int16 rotation vectors (..., 3) → unit quaternions (..., 4) xyzw (w >= 0), vectorised."""
    v = rotvec_q.astype(np.float64)
    v *= ROT_UNIT_RAD
    angle = np.sqrt(np.einsum("...i,...i->...", v, v))
    half = 0.5 * angle
    # sin(θ/2)/θ, → 1/2 as θ → 0 (a rotation vector of zero is the identity).
    k = np.sin(half)
    np.divide(k, angle, out=k, where=angle > 1e-9)
    k[angle <= 1e-9] = 0.5
    out = np.empty((*v.shape[:-1], 4))
    np.multiply(v, k[..., None], out=out[..., :3])
    np.cos(half, out=out[..., 3])
    return out


def _yaw_of_hips(q: np.ndarray) -> np.ndarray:
    """Yaw (M,) of the hips' forward (+z) direction for quaternions (M, 4) xyzw."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    fx = 2.0 * (x * z + w * y)
    fz = 1.0 - 2.0 * (x * x + y * y)
    return np.asarray(np.arctan2(fx, fz))


def _turn_about_y_many(q: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """Each quaternion (M, 4) rotated by its own ``yaw`` (M,) about the world vertical."""
    c, s = np.cos(0.5 * yaw), np.sin(0.5 * yaw)
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.stack([c * x + s * z, c * y + s * w, c * z - s * x, c * w - s * y], axis=1)


def _turn_about_y(q: np.ndarray, yaw: float) -> np.ndarray:
    """The quaternions (T, 4) rotated by ``yaw`` about the world vertical (left-multiplied)."""
    c, s = np.cos(0.5 * yaw), np.sin(0.5 * yaw)
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    # (0, s, 0, c) ⊗ (x, y, z, w), Hamilton product in xyzw order.
    return np.stack([c * x + s * z, c * y + s * w, c * z - s * x, c * w - s * y], axis=1)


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
        """The table row of a move (a mirror shares its original's row)."""
        return self._row(self._index[name][0])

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
            self._decoded = _decode(self.frames_q, len(self.joint_names))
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
        root, rot = _decode(np.asarray(self.frames_q[rows.ravel()]), len(self.joint_names))
        root = root.reshape(len(names), 4, 3)
        rot = rot.reshape(len(names), 4, len(self.joint_names), 4)
        yaw = _yaw_of_hips(rot[:, 0, 0])
        c, s = np.cos(-yaw)[:, None], np.sin(-yaw)[:, None]
        dx = root[..., 0] - root[:, :1, 0]
        dz = root[..., 2] - root[:, :1, 2]
        root[..., 0] = c * dx + s * dz
        root[..., 2] = -s * dx + c * dz
        hips = rot[:, :, 0].reshape(-1, 4)
        rot[:, :, 0] = _turn_about_y_many(hips, np.repeat(-yaw, 4)).reshape(len(names), 4, 4)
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
            root, rot = _decode(self.frames_q[sl], len(self.joint_names))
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


def _decode(frames_q: np.ndarray, n_joints: int) -> tuple[np.ndarray, np.ndarray]:
    root = frames_q[:, :3].astype(np.float64) * ROOT_UNIT_M
    rot = dequantise_rotations(frames_q[:, 3:].reshape(-1, n_joints, 3))
    return root, rot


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


def write_store(
    path: str | Path,
    takes: list[tuple[str, np.ndarray, np.ndarray, np.ndarray, float, dict[str, Any]]],
    moves: list[StoredMove],
    fps: float,
    meta: dict[str, Any],
    skeleton: Skeleton = SKELETON,
) -> dict[str, int]:
    """Write a store folder: ``takes`` are (name, root (T,3), rotations (T,J,4), contacts (T,2) bool,
    tempo_bpm, info). Returns the byte size of each file written. Written atomically per file."""
    path = Path(path)
    path.mkdir(parents=True, exist_ok=True)
    rows: list[np.ndarray] = []
    bits: list[np.ndarray] = []
    table: dict[str, list[Any]] = {"name": [], "row": [], "frames": [], "tempo_bpm": [], "info": []}
    row = 0
    for name, root, rot, contacts, tempo, info in takes:
        root_q = np.clip(np.round(np.asarray(root) / ROOT_UNIT_M), -32767, 32767).astype(np.int16)
        rot_q = quantise_rotations(rot).reshape(len(root), -1)
        rows.append(np.concatenate([root_q, rot_q], axis=1))
        c = np.asarray(contacts, dtype=bool)
        bits.append((c[:, 0].astype(np.uint8) | (c[:, 1].astype(np.uint8) << 1)).astype(np.uint8))
        for k, v in (
            ("name", name),
            ("row", row),
            ("frames", len(root)),
            ("tempo_bpm", tempo),
            ("info", info),
        ):
            table[k].append(v)
        row += len(root)
    frames = np.concatenate(rows) if rows else np.zeros((0, 3 + 3 * skeleton.n_joints), np.int16)
    contact_bits = np.concatenate(bits) if bits else np.zeros(0, np.uint8)
    take_index = {t: i for i, t in enumerate(table["name"])}
    tag_fields = list(MoveTags.__dataclass_fields__)
    tag_dicts = [m.tags.to_dict() for m in moves]
    tags: dict[str, Any] = {f: [d[f] for d in tag_dicts] for f in tag_fields}
    columns: dict[str, Any] = {
        "name": [m.name for m in moves],
        "take": [take_index[m.take] for m in moves],
        "start": [m.start for m in moves],
        "frames": [m.n_frames for m in moves],
        "counts": [m.counts for m in moves],
        "hits": [[round(h, 4) for h in m.hits] for m in moves],
        "tags": tags,
    }
    # Columns the reader can rebuild are left out (a smaller table parses faster): the style when it
    # is the genre, the source when it is the take's sequence.
    if all(m.tags.style == m.tags.genre for m in moves):
        del tags["style"]
    take_seq = {t: info.get("sequence") for t, info in zip(table["name"], table["info"], strict=True)}
    if all(m.tags.source == take_seq[m.take] for m in moves):
        del tags["source"]
    # Tags with a handful of values (category, focus, level, genre, ...) as codes into their values.
    for tag, values in list(tags.items()):
        vocab = sorted({v for v in values if isinstance(v, str)})
        if vocab and len(vocab) <= 64 and all(v is None or isinstance(v, str) for v in values):
            code = {v: i for i, v in enumerate(vocab)}
            tags[tag] = {"values": vocab, "codes": [-1 if v is None else code[v] for v in values]}
    doc = {
        "format": STORE_FORMAT,
        "joint_names": list(skeleton.joint_names),
        "fps": fps,
        "root_unit_m": ROOT_UNIT_M,
        "rotation_unit_rad": ROT_UNIT_RAD,
        "meta": meta,
        "takes": table,
        "moves": columns,
    }
    info = {m.name: m.info for m in moves}
    sizes = {}
    for fname, writer in (
        (FRAMES_FILE, lambda f: np.save(f, frames)),
        (CONTACTS_FILE, lambda f: np.save(f, contact_bits)),
        (MOVES_FILE, lambda f: f.write(_json_bytes(doc))),
        (INFO_FILE, lambda f: f.write(_json_bytes(info))),
    ):
        tmp = path / f".{fname}.tmp{os.getpid()}"
        with open(tmp, "wb") as out:
            writer(out)
        os.replace(tmp, path / fname)
        sizes[fname] = (path / fname).stat().st_size
    return sizes


def _decoded_column(column: Any) -> list[Any]:
    """A tag column as a list: stored plainly, or as codes into its values (-1 = None)."""
    if isinstance(column, dict):
        values = list(column["values"])
        return [None if c < 0 else values[c] for c in column["codes"]]
    return list(column)


def _json_bytes(doc: Any) -> bytes:
    return (json.dumps(doc, sort_keys=True, separators=(",", ":")) + "\n").encode()


def read_store(path: str | Path, skeleton: Skeleton = SKELETON, mirrors: bool = False) -> MoveStore:
    """Read a store folder; DataError (one line naming the file) when it is damaged or not ours."""
    # The table is a few hundred thousand small objects that all live on: the cyclic garbage
    # collector would walk them again and again while they are made (most of the loading time).
    enabled = gc.isenabled()
    gc.disable()
    try:
        return _read_store(Path(path), skeleton, mirrors)
    finally:
        if enabled:
            gc.enable()


def _read_store(path: Path, skeleton: Skeleton, mirrors: bool) -> MoveStore:
    moves_file = path / MOVES_FILE
    try:
        doc = json.loads(moves_file.read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        raise DataError(f"{moves_file}: cannot read the move table ({e.__class__.__name__})") from None
    if not isinstance(doc, dict) or doc.get("format") != STORE_FORMAT:
        raise DataError(f"{moves_file}: not a {STORE_FORMAT} move table")
    if tuple(doc.get("joint_names", ())) != skeleton.joint_names:
        raise DataError(f"{moves_file}: its joints are not Gunbu's skeleton; rebuild the library")
    n_joints = skeleton.n_joints
    try:
        # Memory-mapped: a clip decodes only the frames it uses, and loading reads no frame at all.
        frames = np.load(path / FRAMES_FILE, mmap_mode="r", allow_pickle=False)
        bits = np.load(path / CONTACTS_FILE, allow_pickle=False)
    except (OSError, ValueError) as e:
        raise DataError(f"{path / FRAMES_FILE}: cannot read the frames ({e.__class__.__name__})") from None
    if frames.dtype != np.int16 or frames.ndim != 2 or frames.shape[1] != 3 + 3 * n_joints:
        raise DataError(f"{path / FRAMES_FILE}: expected int16 (N, {3 + 3 * n_joints}), got {frames.shape}")
    if bits.shape != (frames.shape[0],):
        raise DataError(f"{path / CONTACTS_FILE}: {bits.shape[0]} rows for {frames.shape[0]} frames")
    try:
        t = doc["takes"]
        takes = {
            str(name): Take(str(name), int(row), int(n), float(tempo), dict(info))
            for name, row, n, tempo, info in zip(
                t["name"], t["row"], t["frames"], t["tempo_bpm"], t["info"], strict=True
            )
        }
        columns = dict(doc["moves"])
        columns["take_names"] = list(takes)
        columns["tags"] = {k: _decoded_column(v) for k, v in dict(columns["tags"]).items()}
        tag_cols = columns["tags"]
        if "style" not in tag_cols and "genre" in tag_cols:
            tag_cols["style"] = tag_cols["genre"]
        if "source" not in tag_cols:
            seqs = [takes[t].info.get("sequence") for t in columns["take_names"]]
            tag_cols["source"] = [seqs[int(i)] for i in columns["take"]]
        n_moves = len(columns["name"])
        # A move's tempo is its counts over its frames (the clip contract): not stored.
        columns["tempo_bpm"] = [
            c * 60.0 * float(doc["fps"]) / (n - 1)
            for c, n in zip(columns["counts"], columns["frames"], strict=True)
        ]
        for key in ("take", "start", "frames", "counts", "hits"):
            if len(columns[key]) != n_moves:
                raise ValueError(f"column {key} has {len(columns[key])} rows for {n_moves} moves")
        unknown = sorted(set(columns["tags"]) - set(MoveTags.__dataclass_fields__))
        if unknown:
            raise ValueError(f"unknown move tag(s) {', '.join(unknown)}")
        if any(len(v) != n_moves for v in columns["tags"].values()):
            raise ValueError("a tag column does not have one value per move")
        fps = float(doc["fps"])
        root_unit, rot_unit = float(doc["root_unit_m"]), float(doc["rotation_unit_rad"])
        take_i = np.asarray(columns["take"], dtype=int)
        start = np.asarray(columns["start"], dtype=int)
        n_frames = np.asarray(columns["frames"], dtype=int)
    except (KeyError, TypeError, ValueError) as e:
        raise DataError(f"{moves_file}: malformed move table ({e.__class__.__name__}: {e})") from None
    if abs(root_unit - ROOT_UNIT_M) > 1e-12 or abs(rot_unit - ROT_UNIT_RAD) > 1e-15:
        raise DataError(f"{moves_file}: quantisation units differ from this Gunbu version's")
    take_rows = np.array([tk.row for tk in takes.values()], dtype=int)
    take_frames = np.array([tk.n_frames for tk in takes.values()], dtype=int)
    if len(takes) and ((take_rows < 0) | (take_rows + take_frames > frames.shape[0])).any():
        raise DataError(f"{moves_file}: a take lies outside {FRAMES_FILE}")
    if n_moves:
        bad = (take_i < 0) | (take_i >= len(takes))
        ok = ~bad
        bad[ok] |= (start[ok] < 0) | (n_frames[ok] < 2) | (start[ok] + n_frames[ok] > take_frames[take_i[ok]])
        if bad.any():
            raise DataError(
                f"{moves_file}: move {columns['name'][int(np.argmax(bad))]} lies outside its take"
            )
    if len(set(columns["name"])) != n_moves:
        raise DataError(f"{moves_file}: two moves have the same name")
    return MoveStore(
        path=path,
        joint_names=skeleton.joint_names,
        fps=fps,
        takes=takes,
        frames_q=frames,
        contact_bits=bits,
        meta=dict(doc.get("meta", {})),
        columns=columns,
        mirrors=mirrors,
    )
