"""``gunbu import-bvh`` and ``gunbu retarget``: motion capture in, Gunbu moves or BVH out.

``import_bvh_files`` reads each BVH, retargets it to Gunbu's skeleton, finds its motion beats and
tempo, cuts it into 1/2/4/8-count primitives (METHOD §2, [1]), tags them and writes one ``.npz``
per move (``Clip.save_npz``) plus ``index.json`` into a user library folder for
``generate --library DIR``. Everything is written to a temporary folder first and moved into place
only when every file has been read, so a bad file leaves the library as it was.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gunbu.destination import DestinationLock
from gunbu.errors import InputError
from gunbu.motion import bvh, segment
from gunbu.motion.aistpp import load_sequence
from gunbu.motion.clip import Clip
from gunbu.motion.retarget import Retargeted, retarget
from gunbu.motion.skeleton import SKELETON
from gunbu.progress import Progress

INDEX_NAME = "index.json"
INDEX_FORMAT = "gunbu.library-index/1"
# Imported moves are kept at this frame rate (the paper's 30 fps basis, METHOD eq. 2): higher
# capture rates are decimated by a whole factor, which also keeps user libraries small.
LIBRARY_FPS = 30.0


class TooShortError(InputError):
    """A well-formed take too short to hold two counts of motion."""


@dataclass(frozen=True)
class ImportedTake:
    """One BVH file turned into moves."""

    source: Path
    retargeted: Retargeted
    grid: segment.BeatGrid
    clips: tuple[Clip, ...]


def nominal_fps(fps: float) -> float:
    """BVH frame times are printed to a few decimals (0.0083333): snap to the whole rate they mean."""
    whole = round(fps)
    return float(whole) if whole > 0 and abs(fps - whole) < 1e-3 * fps else float(fps)


def _move_stem(path: Path) -> str:
    stem = re.sub(r"[^a-z0-9]+", "_", path.stem.lower()).strip("_") or "take"
    return stem if stem[0].isalpha() else f"mocap_{stem}"


def load_retargeted(path: str | Path) -> Retargeted:
    """Read a BVH file (or an AIST++ ``.npz`` of SMPL rotations) and retarget it to Gunbu's skeleton
    (InputError on bad files)."""
    if Path(path).suffix.lower() == ".npz":
        return load_sequence(path)
    skel, motion = bvh.read_bvh(path)
    return retarget(skel, motion)


def import_take(path: str | Path, tempo_bpm: float | None = None) -> ImportedTake:
    """Retarget, beat-analyse, cut and tag one BVH file (nothing is written).

    ``tempo_bpm``: the tempo the take was danced to, when known; otherwise it is detected.
    """
    path = Path(path)
    if tempo_bpm is not None and not (np.isfinite(tempo_bpm) and 30.0 <= tempo_bpm <= 300.0):
        raise InputError(f"tempo {tempo_bpm} BPM is out of range; give the dance tempo in BPM (30-300)")
    result = load_retargeted(path)
    fps = nominal_fps(result.fps)
    step = max(1, int(fps // LIBRARY_FPS))
    root, rot = result.root_pos[::step], result.rotations[::step]
    fps_out = fps / step
    if len(root) < 8:
        raise TooShortError(
            f"{path}: the take is too short ({len(result.root_pos)} frames) to cut into moves"
        )
    positions = SKELETON.fk(root, rot)
    grid = segment.beat_grid(positions, fps_out, tempo_bpm=tempo_bpm)
    stem = _move_stem(path)
    clips = []
    for k, piece in enumerate(segment.cut(grid)):
        r, q = segment.normalize_start(root[piece.start : piece.end + 1], rot[piece.start : piece.end + 1])
        tags = segment.tag(r, q, fps_out, piece.counts)
        # The piece's own tempo makes its frame count exactly the clip contract's
        # round(counts·60·fps/tempo) + 1 (cuts fall on whole frames).
        tempo = piece.counts * 60.0 * fps_out / (piece.end - piece.start)
        prefix = f"{tags.travel_kind}_" if tags.travels else ""
        clips.append(
            Clip(
                name=f"{prefix}{stem}_{k:02d}",
                root_pos=r,
                rotations=q,
                fps=fps_out,
                counts=piece.counts,
                tempo_bpm=tempo,
                tags=tags,
            )
        )
    if not clips:
        raise TooShortError(
            f"{path}: found no beat to cut the take into moves (it is shorter than two counts)"
        )
    return ImportedTake(source=path, retargeted=result, grid=grid, clips=tuple(clips))


def _read_index(out_dir: Path) -> dict[str, Any]:
    path = out_dir / INDEX_NAME
    if not path.is_file():
        return {"format": INDEX_FORMAT, "sources": {}, "moves": {}}
    try:
        d = json.loads(path.read_text(encoding="utf-8"))
        if d.get("format") != INDEX_FORMAT:
            raise ValueError(d.get("format"))
        value: dict[str, Any] = d
        return value
    except (ValueError, OSError):
        # An unreadable index is rebuilt from what this import writes; the moves themselves stay.
        return {"format": INDEX_FORMAT, "sources": {}, "moves": {}}


def _index_entries(take: ImportedTake) -> tuple[dict[str, Any], dict[str, Any]]:
    r = take.retargeted
    source = {
        "naming": r.mapping,
        "fps": nominal_fps(r.fps),
        "frames": int(len(r.root_pos)),
        "tempo_bpm": round(take.grid.tempo_bpm, 2),
        "beat_coherence": round(take.grid.coherence, 3),
        "scale": round(r.scale, 4),
        "unmapped_bones": list(r.unmapped_bones),
        "unused_joints": list(r.unused_joints),
        "moves": [c.name for c in take.clips],
    }
    moves = {
        c.name: {
            "file": f"{c.name}.npz",
            "source": take.source.name,
            "counts": c.counts,
            "tempo_bpm": round(c.tempo_bpm, 3),
            "tags": c.tags.to_dict(),
        }
        for c in take.clips
    }
    return source, moves


def expand_inputs(files: Sequence[str | Path]) -> list[Path]:
    """The BVH files to import: files as given, folders as their ``*.bvh`` files (sorted)."""
    out: list[Path] = []
    for f in map(Path, files):
        if f.is_dir():
            found = sorted(p for p in f.iterdir() if p.suffix.lower() == ".bvh")
            if not found:
                raise InputError(f"{f}: folder has no .bvh files to import")
            out += found
        else:
            out.append(f)
    if not out:
        raise InputError("import-bvh needs at least one BVH file (or a folder of them)")
    return out


def import_bvh_files(
    files: Sequence[str | Path],
    out_dir: str | Path,
    progress: Progress,
    tempo_bpm: float | None = None,
) -> list[Clip]:
    """Import BVH takes (files, or folders of them) into the user library ``out_dir`` (created if
    needed); returns the new moves. ``tempo_bpm`` fixes the tempo when the user knows it."""
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError(f"{out_dir}: --out must be a folder, and this is a file")
    files = expand_inputs(files)
    progress.start(len(files) + 1)
    takes = []
    skipped: list[str] = []
    for f in files:
        try:
            take = import_take(f, tempo_bpm=tempo_bpm)
        except TooShortError as e:
            # Not malformed, just too short to hold a count: the other takes still import.
            skipped.append(str(e))
            progress.step(f"{f.name}: skipped (too short)")
            continue
        takes.append(take)
        r = take.retargeted
        progress.step(f"{f.name}: {len(take.clips)} moves at {take.grid.tempo_bpm:.1f} BPM ({r.summary()})")
    for why in skipped:
        progress.info(f"note: skipped {why}")
    if not takes:
        raise InputError(
            f"no moves to import: {skipped[0]}"
            if len(skipped) == 1
            else f"no moves to import: all {len(skipped)} takes are shorter than two counts"
        )
    names = [c.name for t in takes for c in t.clips]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise InputError(f"two input files give moves the same name ({dupes[0]}); rename one of the files")

    _write_library(takes, out_dir)
    progress.step("library written")
    clips = [c for t in takes for c in t.clips]
    _report(takes, clips, out_dir, progress)
    return clips


def _write_library(takes: list[ImportedTake], out_dir: Path) -> None:
    """The takes' moves and the updated index into ``out_dir``, through a temporary folder beside it,
    holding the folder's lock (two imports into one library would lose one's index entries)."""
    try:
        out_dir.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise InputError(f"{out_dir}: cannot create the move library there ({e.strerror})") from None
    with DestinationLock(out_dir):
        _remove_dead_imports(out_dir)
        try:
            tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.import-", dir=out_dir.parent))
        except OSError as e:
            raise InputError(f"{out_dir}: cannot create the move library there ({e.strerror})") from None
        _write_into(takes, out_dir, tmp)


def _remove_dead_imports(out_dir: Path) -> None:
    """Temporary folders of killed imports into ``out_dir`` (under its lock: their runs are gone),
    when they hold nothing but moves and an index."""
    pattern = re.compile(re.escape(f".{out_dir.name}.import-") + "[a-z0-9_]{8}")
    for entry in out_dir.parent.iterdir():
        if pattern.fullmatch(entry.name) and entry.is_dir() and not entry.is_symlink():
            if all(f.is_file() and f.suffix in (".npz", ".json") for f in entry.iterdir()):
                shutil.rmtree(entry, ignore_errors=True)


def _write_into(takes: list[ImportedTake], out_dir: Path, tmp: Path) -> None:
    index = _read_index(out_dir)
    stale: list[str] = []
    try:
        for t in takes:
            for c in t.clips:
                c.save_npz(tmp / f"{c.name}.npz")
            # Re-importing a take replaces all its old moves, even if it now cuts into fewer.
            old = index["sources"].get(t.source.name, {}).get("moves", [])
            for name in old:
                index["moves"].pop(name, None)
            source, moves = _index_entries(t)
            index["sources"][t.source.name] = source
            index["moves"].update(moves)
            stale += [n for n in old if n not in moves]
        index["sources"] = dict(sorted(index["sources"].items()))
        index["moves"] = dict(sorted(index["moves"].items()))
        (tmp / INDEX_NAME).write_text(json.dumps(index, indent=1, sort_keys=True) + "\n", encoding="utf-8")
        out_dir.mkdir(exist_ok=True)
        for f in sorted(tmp.iterdir()):
            os.replace(f, out_dir / f.name)
        for name in stale:
            (out_dir / f"{name}.npz").unlink(missing_ok=True)
    except OSError as e:
        raise InputError(f"{out_dir}: cannot write the move library ({e.strerror})") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _report(takes: list[ImportedTake], clips: list[Clip], out_dir: Path, progress: Progress) -> None:
    counts = {n: sum(c.counts == n for c in clips) for n in segment.PRIMITIVE_COUNTS}
    by_counts = ", ".join(f"{v}×{k}" for k, v in sorted(counts.items(), reverse=True) if v)
    cats = sorted({c.tags.category for c in clips})
    for t in takes:
        r = t.retargeted
        if r.unmapped_bones or r.unused_joints:
            # A partly mapped rig imports; the user should know what was left (not with --quiet, issue 17).
            missing = f"not mapped (kept at rest): {', '.join(r.unmapped_bones)}" if r.unmapped_bones else ""
            unused = f"source joints not used: {', '.join(r.unused_joints)}" if r.unused_joints else ""
            progress.info(f"note: {t.source.name}: " + "; ".join(x for x in (missing, unused) if x))
    progress.result(
        f"imported {len(clips)} moves ({by_counts} counts; {', '.join(cats)}) from {len(takes)} "
        f"file(s) into {out_dir}; use it with: gunbu generate SONG --library {out_dir}"
    )


def retarget_file(in_path: str | Path, out_path: str | Path, progress: Progress) -> Retargeted:
    """Write the whole take ``in_path`` retargeted to Gunbu's skeleton as BVH at ``out_path``."""
    in_path, out_path = Path(in_path), Path(out_path)
    progress.start(2)
    result = load_retargeted(in_path)
    progress.step(f"{in_path.name}: {result.summary()}")
    if out_path.exists() and out_path.is_dir():
        raise InputError(f"{out_path}: is a folder; give the BVH file to write")
    if not out_path.parent.is_dir():
        raise InputError(f"{out_path.parent}: folder does not exist; create it first")
    bvh.write_bvh(out_path, SKELETON, result.root_pos, result.rotations, nominal_fps(result.fps))
    progress.step("BVH written")
    extra = f" ({', '.join(result.unmapped_bones)} not mapped, kept at rest)" if result.unmapped_bones else ""
    progress.result(
        f"retargeted BVH: {out_path} ({len(result.root_pos)} frames at "
        f"{nominal_fps(result.fps):g} fps, {result.mapping} naming){extra}"
    )
    return result


def summary_table(takes: Sequence[ImportedTake]) -> str:
    """One line per take: tempo, moves and tags (used by the benchmark and for review)."""
    lines = []
    for t in takes:
        energy = np.mean([c.tags.energy for c in t.clips])
        lines.append(
            f"{t.source.name}: {t.grid.tempo_bpm:.1f} BPM, {len(t.clips)} moves, energy {energy:.2f}"
        )
    return "\n".join(lines)
