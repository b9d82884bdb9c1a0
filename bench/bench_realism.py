"""Realism of the dance against real dance the library never saw (issue 19, part 8).

The reference is the held-out split of ``../shared/data/mocap/aistpp``: every advanced choreography
(sFM) of the dancers the library build never uses (per genre, the dancer with the fewest advanced
sequences: ``gunbu.motion.aist_library.held_out_split``), put on Gunbu's skeleton the way
``gunbu retarget IN.npz`` does. Against it, with ``gunbu.metrics.realism`` (FID-style kinetic and
pose distances in 3-second windows, and diversity):

- **floor**: real dance vs real dance — every advanced choreography (sFM) of the other dancers (the
  ones not held out) in the compared genres, as ``gunbu retarget`` converts them: a fixed set, chosen
  without the library build's quality filter, so the floor does not move when a rebuild keeps other
  sequences as sources (``floor_sequences``). Beside it, for comparison with earlier numbers, the
  library's own source choreographies (the floor before: it moved 2.06 -> 1.65 pose with a rebuild).
  A generated show can at best come close to the floor;
- **library moves**: the library's whole eights (and its basic moves looped), the best a planner
  drawing from the library could do;
- **shows**: Gunbu's default library danced as the independent check dances it — one song per genre,
  ``--style GENRE`` (10 songs: every genre; fewer songs: the first genres, and then the reference and
  the floor are those genres' real dance only, so the ratios stay like for like) — then the same songs
  with ``--style auto``, with ``--library keyframed``, and the random baseline
  (``gunbu.metrics.baseline``); RWC dev songs, 5 dancers;
- physical sanity of each: foot skating (Lodge, every low foot), foot skating on planted frames (the
  moves' contact labels, shows only), floor penetration, joint limits.

    .venv/bin/python bench/bench_realism.py              # 10 songs, one per genre
    .venv/bin/python bench/bench_realism.py --songs 2    # 2 genres (break, pop), against those genres' real dance

Prints the '## Realism' Markdown section to stdout (docs/BENCHMARKS.md convention).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))
AIST = REPO.parent / "shared" / "data" / "mocap" / "aistpp"
RWC = REPO.parent / "shared" / "data" / "music" / "rwc_pop_dev"
# The targets: a show within these ratios of the floor.
TARGET_DISTANCE_RATIO = 1.4
TARGET_DIVERSITY_RATIO = 0.85


def log(text: str) -> None:
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


def sequence_positions(names: list[str]) -> list[tuple[np.ndarray, float, np.ndarray]]:
    """(positions, fps, rotations) of AIST++ sequences on Gunbu's skeleton (gunbu retarget's conversion)."""
    from gunbu.motion.aistpp import load_sequence
    from gunbu.motion.skeleton import SKELETON

    out = []
    for n in names:
        r = load_sequence(AIST / "clips" / f"{n}.npz")
        out.append((SKELETON.fk(r.root_pos, r.rotations), float(r.fps), r.rotations))
    return out


def physical(items: list[tuple[np.ndarray, float, np.ndarray]]) -> dict[str, float]:
    from gunbu.metrics import contact, physical
    from gunbu.motion.skeleton import SKELETON

    skate = [contact.foot_skating_ratio(p, fps) for p, fps, _ in items]
    pen = [contact.floor_penetration(p)["max_depth_m"] for p, _, _ in items]
    lim = [physical.joint_limit_violations(r, SKELETON.joint_names)["frame_share"] for _, _, r in items]
    return {
        "foot_skating_ratio": float(np.mean(skate)),
        "floor_penetration_max_cm": 100.0 * float(np.max(pen)),
        "joint_limit_share": float(np.mean(lim)),
    }


def library_items(genres: set[str] | None = None) -> list[tuple[np.ndarray, float, np.ndarray]]:
    """The library's whole eights, and its basic moves looped to a window, as motion (of ``genres``)."""
    from gunbu.metrics.realism import WINDOW_S
    from gunbu.motion.library import Library, aist_store_dir
    from gunbu.motion.movestore import read_store
    from gunbu.motion.skeleton import SKELETON
    from gunbu.motion.travel import loop_to

    lib = Library.load("aist")
    store = read_store(aist_store_dir())
    out = []
    for m in store.moves:
        kind = store.info(m.name).get("kind")
        if kind not in ("phrase", "basic") or (genres is not None and m.tags.genre not in genres):
            continue
        clip = lib.get(m.name)
        if kind == "basic":
            if not m.tags.loopable:
                continue
            need = math.ceil(WINDOW_S * clip.tempo_bpm / 60.0 / clip.counts) * clip.counts
            clip = loop_to(clip, need, clip.tempo_bpm, clip.fps)
        out.append((SKELETON.fk(clip.root_pos, clip.rotations), float(clip.fps), clip.rotations))
    return out


FLOOR = "floor: real dance (every advanced choreography not held out) vs held-out"
OLD_FLOOR = "real dance, the library's source choreographies only (the floor before)"
PLANTED: dict[str, list[float]] = {}
# Danced counts of the default-library shows by what the move is (the store's kind: phrase, half,
# piece, basic, accent; "mirrored" on top; travel and keyframed moves), to see how the fill samples.
COMPOSITION: dict[str, dict[str, int]] = {}


def tally(kind: str, plan: object) -> None:
    """Add a plan's danced counts to COMPOSITION[kind] by the kind of move they dance."""
    from gunbu.motion.library import aist_store_dir
    from gunbu.motion.movestore import read_store

    store = read_store(aist_store_dir(), mirrors=True)
    out = COMPOSITION.setdefault(kind, {})
    for slot in plan.slots:  # type: ignore[attr-defined]
        n = slot.end_count - slot.start_count
        what = str(store.info(slot.move).get("kind", "?")) if slot.move in store else "keyframed"
        out[what] = out.get(what, 0) + n
        out["all"] = out.get("all", 0) + n
        if slot.move.endswith("_mirror"):
            out["mirrored"] = out.get("mirrored", 0) + n


_MUSIC: dict[Path, object] = {}


def show_items(
    songs: list[tuple[Path, str]], kind: str, dancers: int = 5
) -> tuple[list[tuple[np.ndarray, float, np.ndarray]], float]:
    """Every dancer of the shows of ``songs`` ((song, genre) pairs) by ``kind``: 'style' (the default
    AIST++ library, ``--style GENRE``, as the independent check dances), 'auto' (``--style auto``),
    'keyframed' or 'random': motion, and seconds."""
    from gunbu.choreo import plan as make_plan
    from gunbu.metrics.baseline import baseline_plan
    from gunbu.metrics.contact import planted_skating_ratio
    from gunbu.motion import Library
    from gunbu.music import analyze
    from gunbu.show import bake
    from gunbu.stage import Stage

    out = []
    t0 = time.perf_counter()
    library = Library.vocabulary("keyframed" if kind in ("keyframed", "random") else "aist")
    for song, genre in songs:
        if song not in _MUSIC:
            _MUSIC[song] = analyze(song)  # each song is analysed once for all the rows
        music = _MUSIC[song]
        if kind == "random":
            p = baseline_plan("random", music, dancers, library, Stage(), 0)  # type: ignore[arg-type]
        else:
            style = genre if kind == "style" else "auto"
            p = make_plan(music, dancers, library, Stage(), 0, style=style)  # type: ignore[arg-type]
        baked = bake(p, library, fps=30)
        if kind in ("style", "auto"):
            tally(kind, p)
        for d in range(dancers):
            out.append((baked.joint_positions(d), float(baked.fps), baked.rotations[d]))
            if baked.planted is not None:
                PLANTED.setdefault(kind, []).append(
                    planted_skating_ratio(baked.joint_positions(d), baked.planted[d], baked.fps)
                )
    return out, time.perf_counter() - t0


def song_genres(songs: list[Path]) -> list[tuple[Path, str]]:
    """One genre per song in ``GENRES`` order, as the independent check dances one song per genre."""
    from gunbu.genres import GENRES

    return [(s, GENRES[i % len(GENRES)]) for i, s in enumerate(songs)]


def floor_sequences(parsed: list, split: object, genres: set[str] | None) -> list[str]:
    """The floor's real dance: every advanced choreography of a dancer not held out, in ``genres``
    (all when None) — fixed by the data set and the split alone, never by what the build kept."""
    return sorted(
        n.name
        for n in parsed
        if n.advanced and not split.is_held_out(n) and (genres is None or n.genre_name in genres)  # type: ignore[attr-defined]
    )


def genre_of(sequence: str) -> str:
    """The genre of an AIST++ sequence name (``gBR_…`` → break)."""
    from gunbu.motion import aistpp

    n = aistpp.parse_name(sequence)
    return "" if n is None else n.genre_name


def pick_songs(n: int) -> list[Path]:
    songs = sorted((RWC / "midi").glob("*.mid"))
    if not songs:
        return []
    step = max(1, len(songs) // max(n, 1))
    return songs[::step][:n]


def fmt(v: float, spec: str = "{:.1f}") -> str:
    return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) else spec.format(v)


def section(
    results: dict[str, dict[str, float]],
    n_held: int,
    n_floor: tuple[int, int],
    held_dancers: list[int],
    songs: list[tuple[Path, str]],
    genres: set[str] | None,
    n_songs: int,
    t_start: float,
) -> str:
    """The '## Realism' Markdown section."""
    from gunbu.metrics.realism import HOP_S, WINDOW_S

    floor = results[FLOOR]
    old = results.get(OLD_FLOOR, floor)
    which = "every genre" if genres is None else f"the danced genres only ({', '.join(sorted(genres))})"
    lines = [
        "## Realism",
        "",
        f"FID-style distances to **held-out real dance**: {n_held} advanced AIST++ choreographies of the "
        f"dancers the library never saw ({', '.join(f'd{d:02d}' for d in held_dancers)}; {which}), on "
        f"Gunbu's skeleton as `gunbu retarget` puts them, in {WINDOW_S:g}-second windows every {HOP_S:g} s "
        "(`gunbu.metrics.realism`: kinetic features = per-joint horizontal and vertical kinetic energy and mean "
        "acceleration; pose features = joints relative to the pelvis, 5 per second, with the facing removed "
        "and in world axes; all standardised by the held-out set). Shows: "
        + (", ".join(f"{s.stem} ({g})" for s, g in songs) if songs else "none (no RWC songs)")
        + ", 5 dancers, seed 0; the genre is the first row's `--style` (one song per genre, as the "
        "independent check dances), the other rows dance the same songs.",
        "",
        f"**The floor** is {n_floor[0]} advanced choreographies: every one of the dancers not held out, in "
        "the compared genres, as `gunbu retarget` converts them — a fixed set, chosen without the library "
        "build's quality filter, so it does not move when a rebuild keeps other sequences. The floor "
        f"before (the {n_floor[1]} of them the library has moves from) is the row below it, and the last "
        "columns give each row's ratios to it.",
        "",
        "| motion | windows | kinetic FID | × floor | pose FID | × floor | pose FID, world axes | × floor "
        "| diversity | × floor | foot skating | on planted frames | floor pen. (cm) | joint limits "
        "| kinetic / pose / diversity × floor before |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for label, r in results.items():
        ref_row = label.startswith("reference")
        cells = []
        for key in ("kinetic_fid", "pose_fid", "pose_world_fid"):
            spec = "{:.1f}" if key == "kinetic_fid" else "{:.2f}"  # pose floors are near 1
            cells += ["—", "—"] if ref_row else [fmt(r[key], spec), fmt(r[key] / floor[key], "{:.2f}")]
        lines.append(
            f"| {label} | {r['windows']} | {' | '.join(cells)} | {fmt(r['diversity'], '{:.2f}')} | "
            f"{fmt(r['diversity'] / floor['diversity'], '{:.2f}')} | {r['foot_skating_ratio']:.1%} | "
            f"{fmt(100 * r.get('planted_skating_ratio', float('nan')), '{:.1f} %')} | "
            f"{r['floor_penetration_max_cm']:.1f} | {r['joint_limit_share']:.2%} | "
            + (
                "—"
                if ref_row
                else " / ".join(
                    fmt(r[key] / old[key], "{:.2f}") for key in ("kinetic_fid", "pose_fid", "diversity")
                )
            )
            + " |"
        )
    lines += [
        "",
        f"Targets of issue 19 for a show: kinetic and pose FID ≤ {TARGET_DISTANCE_RATIO} × floor, diversity ≥ "
        f"{TARGET_DIVERSITY_RATIO} × floor. The 'reference' row is the held-out set itself (its distances to "
        "itself are 0 by construction; its diversity is real dance's own). Why the pose distance is what it "
        "is: docs/MOTION.md, 'Why the pose distance is above the floor'.",
        "",
        f"Command: `.venv/bin/python bench/bench_realism.py --songs {n_songs}` "
        f"({time.strftime('%Y-%m-%d')}, {time.perf_counter() - t_start:.0f} s, budget "
        f"{os.environ.get('GUNBU_BENCH_BUDGET_S', 'none')}).",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "--songs", type=int, default=10, help="songs, one genre each in --style order (10: every genre)"
    )
    args = ap.parse_args(argv)
    if not (AIST / "index.json").is_file():
        print("## Realism\n\n_Skipped: needs ../shared/data/mocap/aistpp._\n")
        return 0
    from gunbu.metrics.realism import Yardstick, features, realism
    from gunbu.motion import aistpp
    from gunbu.motion.aist_library import held_out_split
    from gunbu.motion.movestore import read_store

    t_start = time.perf_counter()
    rows = json.loads((AIST / "index.json").read_text(encoding="utf-8"))
    split = held_out_split(rows)
    parsed = [n for n in (aistpp.parse_name(str(r["name"])) for r in rows) if n is not None]
    songs = song_genres(pick_songs(args.songs))
    # Fewer songs than genres: real dance of the danced genres only, on both sides of the floor.
    genres = {g for _, g in songs} if 0 < len(songs) < 10 else None
    held = sorted(
        n.name
        for n in parsed
        if n.advanced and split.is_held_out(n) and (genres is None or n.genre_name in genres)
    )
    store = read_store(REPO / "src" / "gunbu" / "data" / "moves" / "aist")
    sources = {t.info["sequence"] for t in store.takes.values()}
    floor_names = floor_sequences(parsed, split, genres)
    old_floor = [s for s in floor_names if s in sources]
    log(
        f"reference: {len(held)} held-out sequences; floor: {len(floor_names)} choreographies "
        f"({len(old_floor)} of them library sources)"
    )
    ref_items = sequence_positions(held)
    floor_items = sequence_positions(floor_names)
    yard = Yardstick.of(features((p, f) for p, f, _ in ref_items))
    results: dict[str, dict[str, float]] = {}

    def add(label: str, items: list[tuple[np.ndarray, float, np.ndarray]]) -> None:
        if not items:
            log(f"{label}: no motion to measure")
            return
        r = realism(yard, features((p, f) for p, f, _ in items))
        r.update(physical(items))
        results[label] = r
        log(f"{label}: {r}")

    add(FLOOR, floor_items)
    add(OLD_FLOOR, [it for name, it in zip(floor_names, floor_items, strict=True) if name in sources])
    add("reference itself (held-out, physical measures)", ref_items)
    add("library moves (whole eights, looped basic moves)", library_items(genres))
    for kind, label in (
        ("style", "Gunbu show, default library, one song per genre (--style GENRE)"),
        ("auto", "Gunbu show, default library, --style auto"),
        ("keyframed", "Gunbu show, --library keyframed"),
        ("random", "random baseline (keyframed library)"),
    ):
        if not songs:
            break
        items, secs = show_items(songs, kind)
        add(label, items)
        if kind in PLANTED:
            results[label]["planted_skating_ratio"] = float(np.nanmean(PLANTED[kind]))
    for kind, c in COMPOSITION.items():
        log(
            f"{kind}: danced counts by move kind "
            + ", ".join(f"{k} {v / c['all']:.1%}" for k, v in sorted(c.items()))
        )
    print(
        section(
            results,
            len(held),
            (len(floor_names), len(old_floor)),
            sorted(split.held_out_dancers),
            songs,
            genres,
            args.songs,
            t_start,
        )
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
