"""Realism of the dance against real dance the library never saw (issue 19, part 8).

The reference is the held-out split of ``../shared/data/mocap/aistpp``: every advanced choreography
(sFM) of the dancers the library build never uses (per genre, the dancer with the fewest advanced
sequences: ``gunbu.motion.aist_library.held_out_split``), put on Gunbu's skeleton the way
``gunbu retarget IN.npz`` does. Against it, with ``gunbu.metrics.realism`` (FID-style kinetic and
pose distances in 3-second windows, and diversity):

- **floor**: real dance vs real dance — the library's own source choreographies (the other dancers'
  sFM, same conversion). A generated show can at best come close to this;
- **library moves**: the library's whole eights (and its basic moves looped), the best a planner
  drawing from the library could do;
- **shows**: Gunbu's default show (the AIST++ moves, ``--style auto``), the same planner with
  ``--library keyframed``, and the random baseline (``gunbu.metrics.baseline``), on RWC dev songs,
  5 dancers;
- physical sanity of each: foot skating (Lodge, every low foot), foot skating on planted frames (the
  moves' contact labels, shows only), floor penetration, joint limits.

    .venv/bin/python bench/bench_realism.py              # 4 songs
    .venv/bin/python bench/bench_realism.py --songs 2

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


def library_items() -> list[tuple[np.ndarray, float, np.ndarray]]:
    """The library's whole eights, and its basic moves looped to a window, as motion."""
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
        if kind not in ("phrase", "basic"):
            continue
        clip = lib.get(m.name)
        if kind == "basic":
            if not m.tags.loopable:
                continue
            need = math.ceil(WINDOW_S * clip.tempo_bpm / 60.0 / clip.counts) * clip.counts
            clip = loop_to(clip, need, clip.tempo_bpm, clip.fps)
        out.append((SKELETON.fk(clip.root_pos, clip.rotations), float(clip.fps), clip.rotations))
    return out


PLANTED: dict[str, list[float]] = {}


def show_items(
    songs: list[Path], kind: str, dancers: int = 5
) -> tuple[list[tuple[np.ndarray, float, np.ndarray]], float]:
    """Every dancer of the shows of ``songs`` ('keyframed', 'aist' or 'random'): motion, and seconds."""
    from gunbu.choreo import plan as make_plan
    from gunbu.metrics.baseline import baseline_plan
    from gunbu.motion import Library
    from gunbu.music import analyze
    from gunbu.show import bake
    from gunbu.stage import Stage

    out = []
    t0 = time.perf_counter()
    for song in songs:
        music = analyze(song)
        library = Library.vocabulary("aist" if kind == "aist" else "keyframed")
        p = (
            baseline_plan("random", music, dancers, library, Stage(), 0)
            if kind == "random"
            else make_plan(music, dancers, library, Stage(), 0)
        )
        baked = bake(p, library, fps=30)
        from gunbu.metrics.contact import planted_skating_ratio

        for d in range(dancers):
            out.append((baked.joint_positions(d), float(baked.fps), baked.rotations[d]))
            if baked.planted is not None:
                PLANTED.setdefault(kind, []).append(
                    planted_skating_ratio(baked.joint_positions(d), baked.planted[d], baked.fps)
                )
    return out, time.perf_counter() - t0


def pick_songs(n: int) -> list[Path]:
    songs = sorted((RWC / "midi").glob("*.mid"))
    if not songs:
        return []
    step = max(1, len(songs) // max(n, 1))
    return songs[::step][:n]


def fmt(v: float, spec: str = "{:.1f}") -> str:
    return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) else spec.format(v)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--songs", type=int, default=4)
    args = ap.parse_args(argv)
    if not (AIST / "index.json").is_file():
        print("## Realism\n\n_Skipped: needs ../shared/data/mocap/aistpp._\n")
        return 0
    from gunbu.metrics.realism import HOP_S, WINDOW_S, Yardstick, features, realism
    from gunbu.motion import aistpp
    from gunbu.motion.aist_library import held_out_split
    from gunbu.motion.movestore import read_store

    t_start = time.perf_counter()
    rows = json.loads((AIST / "index.json").read_text(encoding="utf-8"))
    split = held_out_split(rows)
    parsed = [n for n in (aistpp.parse_name(str(r["name"])) for r in rows) if n is not None]
    held = sorted(n.name for n in parsed if n.advanced and split.is_held_out(n))
    store = read_store(REPO / "src" / "gunbu" / "data" / "moves" / "aist")
    sources = sorted({t.info["sequence"] for t in store.takes.values()})
    floor_names = [s for s in sources if "_sFM_" in s]
    log(f"reference: {len(held)} held-out sequences; floor: {len(floor_names)} library sources")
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

    add("floor: real dance (library sources) vs held-out", floor_items)
    add("reference itself (held-out, physical measures)", ref_items)
    add("library moves (whole eights, looped basic moves)", library_items())
    songs = pick_songs(args.songs)
    for kind, label in (
        ("aist", "Gunbu show, default (AIST++ moves, --style auto)"),
        ("keyframed", "Gunbu show, --library keyframed"),
        ("random", "random baseline (keyframed library)"),
    ):
        if not songs:
            break
        items, secs = show_items(songs, kind)
        add(label, items)
        if kind in PLANTED:
            results[label]["planted_skating_ratio"] = float(np.nanmean(PLANTED[kind]))
    floor = results["floor: real dance (library sources) vs held-out"]
    lines = [
        "## Realism",
        "",
        f"FID-style distances to **held-out real dance**: {len(held)} advanced AIST++ choreographies of the "
        f"dancers the library never saw ({', '.join(f'd{d:02d}' for d in sorted(split.held_out_dancers))}), on "
        f"Gunbu's skeleton as `gunbu retarget` puts them, in {WINDOW_S:g}-second windows every {HOP_S:g} s "
        "(`gunbu.metrics.realism`: kinetic features = per-joint horizontal and vertical kinetic energy and mean "
        "acceleration; pose features = joints relative to the pelvis, facing removed, 5 per second; both "
        "standardised by the held-out set). Shows: "
        + (", ".join(s.stem for s in songs) if songs else "none (no RWC songs)")
        + ", 5 dancers, seed 0.",
        "",
        "| motion | windows | kinetic FID | × floor | pose FID | × floor | diversity | × floor | foot skating | on planted frames | floor pen. (cm) | joint limits |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for label, r in results.items():
        kin_ratio = r["kinetic_fid"] / floor["kinetic_fid"]
        pose_ratio = r["pose_fid"] / floor["pose_fid"]
        div_ratio = r["diversity"] / floor["diversity"]
        ref_row = label.startswith("reference")
        lines.append(
            f"| {label} | {r['windows']} | {'—' if ref_row else fmt(r['kinetic_fid'])} | "
            f"{'—' if ref_row else fmt(kin_ratio, '{:.2f}')} | {'—' if ref_row else fmt(r['pose_fid'])} | "
            f"{'—' if ref_row else fmt(pose_ratio, '{:.2f}')} | {fmt(r['diversity'], '{:.2f}')} | "
            f"{fmt(div_ratio, '{:.2f}')} | {r['foot_skating_ratio']:.1%} | "
            f"{fmt(100 * r.get('planted_skating_ratio', float('nan')), '{:.1f} %')} | "
            f"{r['floor_penetration_max_cm']:.1f} | {r['joint_limit_share']:.2%} |"
        )
    lines += [
        "",
        f"Targets of issue 19 for a show: kinetic and pose FID ≤ {TARGET_DISTANCE_RATIO} × floor, diversity ≥ "
        f"{TARGET_DIVERSITY_RATIO} × floor (the planner's work, part 6). The 'reference' row is the held-out set "
        "itself (its distances to itself are 0 by construction; its diversity is real dance's own).",
        "",
        f"Command: `.venv/bin/python bench/bench_realism.py --songs {args.songs}` "
        f"({time.strftime('%Y-%m-%d')}, {time.perf_counter() - t_start:.0f} s, budget "
        f"{os.environ.get('GUNBU_BENCH_BUDGET_S', 'none')}).",
    ]
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
