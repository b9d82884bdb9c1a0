"""Reading and writing a move-store folder (its layout: :mod:`gunbu.motion.movestore_layout`).

:func:`write_store` writes a store from the library build's takes and moves
(:mod:`gunbu.motion.aist_library`); :func:`read_store` reads one into a
:class:`~gunbu.motion.movestore_table.MoveStore`, checking every table against the frames, and
refuses a damaged or foreign store with one line naming the file.
"""

from __future__ import annotations

import gc
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from gunbu.errors import DataError
from gunbu.motion.clip import MoveTags
from gunbu.motion.movestore_layout import (
    CONTACTS_FILE,
    FRAMES_FILE,
    INFO_FILE,
    MOVES_FILE,
    ROOT_UNIT_M,
    ROT_UNIT_RAD,
    STORE_FORMAT,
    quantise_rotations,
)
from gunbu.motion.movestore_table import MoveStore, StoredMove, Take
from gunbu.motion.skeleton import SKELETON, Skeleton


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
    frames, contact_bits, table = _take_rows(takes, skeleton)
    columns = _move_columns(moves, table)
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


def _take_rows(
    takes: list[tuple[str, np.ndarray, np.ndarray, np.ndarray, float, dict[str, Any]]], skeleton: Skeleton
) -> tuple[np.ndarray, np.ndarray, dict[str, list[Any]]]:
    """The takes' quantised frames (N, 3 + 3J), contact bits (N,) and table (a column per field)."""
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
    return frames, contact_bits, table


def _move_columns(moves: list[StoredMove], table: dict[str, list[Any]]) -> dict[str, Any]:
    """The move table as columns (one list per field), the tags compacted where they can be."""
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
    return columns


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
    frames, bits = _read_frames(path, skeleton.n_joints)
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
    _check_spans(moves_file, frames, takes, columns, take_i, start, n_frames)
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


def _read_frames(path: Path, n_joints: int) -> tuple[np.ndarray, np.ndarray]:
    """The store's frames (memory-mapped) and contact bits, their shapes checked."""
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
    return frames, bits


def _check_spans(
    moves_file: Path,
    frames: np.ndarray,
    takes: dict[str, Take],
    columns: dict[str, Any],
    take_i: np.ndarray,
    start: np.ndarray,
    n_frames: np.ndarray,
) -> None:
    """Every take inside the frames, every move inside its take, no two moves of one name."""
    n_moves = len(columns["name"])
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
