"""Building the AIST++ move library: convert, clean, beat-cut, filter, tag and merge real dance.

Run by ``scripts/build_move_library.py`` (it needs ``../shared/data/mocap/aistpp``); its output,
``gunbu/data/moves/aist/``, ships in the package (:mod:`gunbu.motion.movestore`) with its
attribution. The steps, each with measured criteria (the numbers are reported by the build and in
docs/MOTION.md):

1. **Convert** each sequence onto Gunbu's skeleton (:func:`gunbu.motion.aistpp.retarget_smpl`) and
   clean its feet (:func:`gunbu.motion.footing.clean_feet`).
2. **Measure every frame**: jitter (the torso's sustained frame-to-frame noise), joint-speed
   spikes, a limb through the body (:func:`gunbu.motion.body.limb_penetration_m`), a planted foot
   that still skates, the body below the floor.
3. **Beat and cut**: the count grid is the music piece's tempo (the README's reading, checked
   against the motion's own beats: :func:`tempo_check`) from the sequence's first frame (every
   sequence is a whole number of counts long at that tempo: 16 for basic, 64 for advanced dance).
   Advanced choreographies (``sFM``) are cut into their eights, kept whole where every frame is
   clean ("holds together"), else into the clean halves, quarters or counts; each kept eight also
   gives its two halves. Basic dance (``sBM``: one basic move repeated) gives one cycle of its
   move (1, 2, 4 or 8 counts, the shortest lag at which the pose repeats), from the count where it
   loops best. Sharp hits give 2-count accent moves (the hit on their count 1).
4. **Tag** every move from its motion (:mod:`gunbu.motion.measures`), **filter** (basic moves
   drifting off their mark without a stepping pattern, travelling accents, planted feet that still
   skate), **merge near-duplicates** (the same basic move danced by the same dancer at several
   tempi; repeated eights).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gunbu.motion import aistpp
from gunbu.motion.aist_cuts import Cut, count_frame, cut_accents, cut_advanced, cut_basic
from gunbu.motion.aist_duplicates import merge_duplicates, move_features
from gunbu.motion.aist_prepare import FPS, Prepared, prepare
from gunbu.motion.aist_tags import move_name, move_tags_and_info
from gunbu.motion.clip import MoveTags
from gunbu.motion.movestore_table import StoredMove
from gunbu.motion.skeleton import SKELETON, Skeleton

# A move whose planted frames skate more often than this is dropped (the IK could not hold the foot).
MAX_SKATE_SHARE = 0.1
# A sequence with more bad frames than this is badly reconstructed and dropped whole. (At 60 % the
# build kept 38 more sequences but only 0.5 % more frames, and four shaky choreographies joined the
# realism bench's floor, which moved it from 25.6 to 16.9 kinetic: kept at 35 %.)
MAX_BAD_SHARE = 0.35


@dataclass(frozen=True)
class Split:
    """Which dancers' sequences the build may use; the others are the held-out evaluation set."""

    held_out_dancers: frozenset[int]

    def is_held_out(self, name: aistpp.SequenceName) -> bool:
        return name.dancer in self.held_out_dancers


def held_out_split(rows: Iterable[dict[str, Any]]) -> Split:
    """Per genre, the dancer with the fewest advanced sequences (ties: the lowest number) is held out.

    All of that dancer's sequences, basic and advanced, stay out of the library: the held-out set
    is a dancer the library never saw, dancing their own choreographies (docs/MOTION.md).
    """
    by_genre: dict[str, dict[int, int]] = {}
    for r in rows:
        n = aistpp.parse_name(str(r["name"]))
        if n is None:
            continue
        counts = by_genre.setdefault(n.genre, {})
        counts[n.dancer] = counts.get(n.dancer, 0) + (1 if n.advanced else 0)
    held = {min(c, key=lambda d: (c[d], d)) for c in by_genre.values()}
    return Split(frozenset(held))


@dataclass
class _Candidate:
    name: str
    seq: str
    cut: Cut
    a: int  # first frame in the sequence
    b: int  # last frame (inclusive)
    tempo_bpm: float
    tags: MoveTags
    hits: tuple[float, ...]
    info: dict[str, Any]
    features: np.ndarray
    quality: float  # lower is better (used to choose among near-duplicates)


@dataclass
class BuildResult:
    """What the build keeps (takes, moves) and its report (the numbers of docs/MOTION.md)."""

    takes: list[tuple[str, np.ndarray, np.ndarray, np.ndarray, float, dict[str, Any]]]
    moves: list[Any]
    report: dict[str, Any]


def _candidates(prep: Prepared, skeleton: Skeleton = SKELETON) -> tuple[list[_Candidate], dict[str, int]]:
    """The sequence's cuts, tagged, with the moves dropped by a move-level criterion counted."""
    cuts = cut_advanced(prep) if prep.name.advanced else cut_basic(prep, skeleton)
    if prep.name.advanced:
        # Accents come from the choreographies; a basic clip's hits are its one move's, repeated.
        cuts = cuts + cut_accents(prep)
    dropped: dict[str, int] = {}
    out = []
    bad = prep.bad_any()
    for c in cuts:
        a, b = count_frame(prep, c.start_count), count_frame(prep, c.start_count + c.counts)
        tags, hits, info = move_tags_and_info(prep, c, skeleton)
        # A basic move is danced on the spot: one that travels without stepping, jumping or sliding
        # drifts (the reconstruction's root wanders). Choreography may travel: it is tagged instead.
        if c.kind == "basic" and tags.travels and tags.travel_family is None:
            why = "basic move drifts off its mark (no stepping pattern)"
            dropped[why] = dropped.get(why, 0) + 1
            continue
        planted = prep.contacts[a : b + 1].any(axis=1)
        skating = prep.bad["planted_skate"][a : b + 1]
        if planted.any() and skating[planted].mean() > MAX_SKATE_SHARE:
            why = f"planted foot skates (more than {MAX_SKATE_SHARE:.0%} of planted frames)"
            dropped[why] = dropped.get(why, 0) + 1
            continue
        if c.kind == "accent" and tags.travels:
            dropped["accent travels"] = dropped.get("accent travels", 0) + 1
            continue
        # Quality for choosing among near-duplicates: noise and skating near the move, then its seam.
        near = slice(max(0, a - 15), min(prep.n_frames, b + 16))
        quality = float(bad[near].mean()) + float(tags.seam_error_m or 0.0)
        out.append(
            _Candidate(
                # Travel moves are named by how they travel (API.md, show.schema.json: jump_, slide_, walk_).
                name=(f"{tags.travel_kind}_" if tags.travels else "") + move_name(c, prep.name),
                seq=prep.name.name,
                cut=c,
                a=a,
                b=b,
                tempo_bpm=c.counts * 60.0 * FPS / (b - a),
                tags=tags,
                hits=hits,
                info=info,
                features=move_features(prep, c, skeleton),
                quality=quality,
            )
        )
    return out, dropped


def _sequence(path: Path) -> dict[str, Any]:
    """One sequence prepared and cut (a worker's job): what :func:`build` keeps of it."""
    prep = prepare(path, SKELETON)
    share = float(prep.bad_any().mean())
    out: dict[str, Any] = {
        "tempo_check": prep.tempo_check,
        "bad_share": {c: float(m.mean()) for c, m in prep.bad.items()},
        "share": share,
        "repaired_share": float(prep.repaired.mean()),
        "candidates": [],
        "dropped": {},
        "motion": None,
    }
    if share <= MAX_BAD_SHARE:
        out["candidates"], out["dropped"] = _candidates(prep, SKELETON)
        out["motion"] = (prep.root, prep.rotations, prep.contacts, prep.tempo_bpm)
    return out


def _map(fn: Callable[[Path], dict[str, Any]], items: list[Path], jobs: int) -> Iterable[dict[str, Any]]:
    """``fn`` over ``items`` in order, in ``jobs`` processes (the caller's process when 1)."""
    if jobs <= 1:
        yield from map(fn, items)
        return
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=jobs) as pool:
        yield from pool.map(fn, items, chunksize=4)


def build(
    data_dir: Path,
    progress: Callable[[str], None] = lambda s: None,
    limit: int | None = None,
    jobs: int = 1,
) -> BuildResult:
    """Build the library from ``data_dir`` (the AIST++ folder: ``index.json`` and ``clips/``).

    ``jobs`` > 1 prepares and cuts the sequences in that many worker processes (the result is the
    same, in the same order: each sequence is prepared on its own)."""
    rows = json.loads((data_dir / "index.json").read_text(encoding="utf-8"))
    split = held_out_split(rows)
    names = sorted(str(r["name"]) for r in rows)
    parsed = [n for n in (aistpp.parse_name(x) for x in names) if n is not None]
    used = [n for n in parsed if not split.is_held_out(n)]
    if limit is not None:
        used = used[:: max(1, len(used) // limit)][:limit]
    report: dict[str, Any] = {
        "sequences_total": len(parsed),
        "held_out_dancers": sorted(split.held_out_dancers),
        "held_out_sequences": sorted(n.name for n in parsed if split.is_held_out(n)),
        "sequences_used": 0,
        "sequences_dropped": {},
        "frames_bad_share": {},
        "moves_dropped": {},
        "tempo": [],
    }
    candidates: list[_Candidate] = []
    preps: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, float]] = {}
    bad_share: dict[str, list[float]] = {}
    repaired: list[float] = []
    paths = [data_dir / "clips" / f"{n.name}.npz" for n in used]
    for k, (n, res) in enumerate(zip(used, _map(_sequence, paths, jobs), strict=True)):
        report["tempo"].append(
            {
                "name": n.name,
                **res["tempo_check"],
                "bad_share": round(res["share"], 4),
                "repaired_share": round(res["repaired_share"], 4),
            }
        )
        repaired.append(res["repaired_share"])
        for crit, value in res["bad_share"].items():
            bad_share.setdefault(crit, []).append(value)
        share = res["share"]
        if share > MAX_BAD_SHARE:
            worst = max(res["bad_share"], key=lambda c: res["bad_share"][c])
            why = f"badly reconstructed (more than {MAX_BAD_SHARE:.0%} bad frames; mostly {worst.replace('_', ' ')})"
            report["sequences_dropped"][why] = report["sequences_dropped"].get(why, 0) + 1
            progress(f"[{k + 1}/{len(used)}] {n.name}: dropped ({share:.0%} bad frames, mostly {worst})")
            continue
        report["sequences_used"] += 1
        cands, dropped = res["candidates"], res["dropped"]
        for why, n_dropped in dropped.items():
            report["moves_dropped"][why] = report["moves_dropped"].get(why, 0) + n_dropped
        if not cands:
            why = "no clean move left (every span had a bad frame or was dropped)"
            report["sequences_dropped"][why] = report["sequences_dropped"].get(why, 0) + 1
        candidates += cands
        preps[n.name] = res["motion"]
        progress(f"[{k + 1}/{len(used)}] {n.name}: {len(cands)} moves, {share:.0%} bad frames")
    report["frames_bad_share"] = {c: round(float(np.mean(v)), 4) for c, v in bad_share.items()}
    report["frames_repaired_share"] = round(float(np.mean(repaired)), 4) if repaired else 0.0
    # Near-duplicates: best first (fewest nearby bad frames, best seam), then by name for stability.
    order = sorted(range(len(candidates)), key=lambda i: (candidates[i].quality, candidates[i].name))
    groups = [
        (c.cut.counts, "basic" if c.cut.kind == "basic" else "accent" if c.cut.kind == "accent" else "cut")
        for c in candidates
    ]
    kept, merged = merge_duplicates([c.features for c in candidates], order, groups)
    report["moves_candidates"] = len(candidates)
    report["moves_dropped"]["near-duplicate of a kept move"] = len(merged)
    keep = sorted(kept, key=lambda i: candidates[i].name)
    takes, moves = _stored(candidates, keep, preps)
    report["moves_kept"] = len(moves)
    return BuildResult(takes=takes, moves=moves, report=report)


def _stored(
    candidates: list[_Candidate],
    keep: list[int],
    preps: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, float]],
) -> tuple[list[tuple[str, np.ndarray, np.ndarray, np.ndarray, float, dict[str, Any]]], list[StoredMove]]:
    """The takes and moves to store for the kept candidates ``keep`` (in the store's order)."""
    # Store only the frames the kept moves use: per sequence, the union of their spans.
    spans: dict[str, list[tuple[int, int]]] = {}
    for i in keep:
        c = candidates[i]
        spans.setdefault(c.seq, []).append((c.a, c.b))
    takes = []
    take_of: dict[tuple[str, int], tuple[str, int]] = {}
    for seq in sorted(spans):
        root, rot, contacts, tempo = preps[seq]
        for a, b in _union(spans[seq]):
            take = f"{seq}@{a}"
            takes.append(
                (
                    take,
                    root[a : b + 1],
                    rot[a : b + 1],
                    contacts[a : b + 1],
                    tempo,
                    {"sequence": seq, "first_frame": a},
                )
            )
            for i in keep:
                c = candidates[i]
                if c.seq == seq and a <= c.a and c.b <= b:
                    take_of[(seq, i)] = (take, a)
    moves = []
    for i in keep:
        c = candidates[i]
        take, a0 = take_of[(c.seq, i)]
        moves.append(
            StoredMove(
                name=c.name,
                take=take,
                start=c.a - a0,
                n_frames=c.b - c.a + 1,
                counts=c.cut.counts,
                tempo_bpm=c.tempo_bpm,
                tags=c.tags,
                hits=c.hits,
                info=c.info,
            )
        )
    return takes, moves


def _union(spans: list[tuple[int, int]]) -> list[tuple[int, int]]:
    out: list[list[int]] = []
    for a, b in sorted(spans):
        if out and a <= out[-1][1] + 1:
            out[-1][1] = max(out[-1][1], b)
        else:
            out.append([a, b])
    return [(a, b) for a, b in out]
