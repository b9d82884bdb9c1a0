"""Quality of Gunbu's shows against the unison and random baselines on the RWC pop dev songs.

For each song: the music analysis, Gunbu's plan (gunbu.choreo.plan) and both baselines
(gunbu.metrics.baseline), each baked with gunbu.show.bake and written as an output folder
(show.json + dancers/*.bvh, no audio, lights, GLB or sheets: they do not enter the measures), then
measured by gunbu.metrics exactly as `gunbu evaluate` measures a folder. BAS is measured against the
song's counts (what the choreography is built on) and against the human beat annotations.

    .venv/bin/python bench/bench_quality.py                # all 50 dev songs (about 7 min on 2 cores)
    .venv/bin/python bench/bench_quality.py --songs 10     # a spread subset
    .venv/bin/python bench/bench_quality.py --songs 3 --jobs 1

Prints the '## Quality' Markdown section to stdout (docs/BENCHMARKS.md convention); progress on stderr.
"""

from __future__ import annotations

import argparse
import datetime as dt
import math
import os
import shutil
import sys
import tempfile
import time
import traceback
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))
sys.path.insert(0, str(REPO / "bench"))

from summary import add_budget_option, finite_mean  # noqa: E402

RWC = REPO.parent / "shared" / "data" / "music" / "rwc_pop_dev"
DEFAULT_SONGS = 50
KINDS = ("gunbu", "unison", "random")
# (metric, label, format, target test or None, target text)
TARGETS = (
    ("bas", "BAS (vs counts)", "{:.3f}", lambda v: v >= 0.30, ">= 0.30"),
    ("bas_human", "BAS (vs human beats)", "{:.3f}", lambda v: v >= 0.30, ">= 0.30"),
    ("pfc", "PFC", "{:.3f}", lambda v: v <= 1.0, "<= 1.0"),
    ("foot_skating_ratio", "foot skating ratio", "{:.1%}", lambda v: v <= 0.05, "<= 5%"),
    ("collision_frame_rate", "collision frame rate", "{:.2%}", lambda v: v == 0, "0"),
    ("crossings_total", "path crossings (total per show)", "{:.2f}", lambda v: v == 0, "0"),
    ("crossings_per_transition", "path crossings / transition", "{:.3f}", lambda v: v == 0, "0"),
    ("min_body_gap_m", "min gap between bodies (m)", "{:.2f}", lambda v: v >= 0, ">= 0"),
    ("off_stage_frame_rate", "frames with a dancer over the stage edge", "{:.2%}", lambda v: v == 0, "0"),
    ("accent_hit_rate", "accent hit rate", "{:.1%}", lambda v: v >= 0.9, ">= 90%"),
    ("accent_motion_hit_rate", "accents marked by a strong stop (motion)", "{:.1%}", None, ""),
    ("accent_motion_lift", "accents marked / counts marked", "{:.2f}", None, ""),
    ("travel_ratio", "travel / optimum", "{:.3f}", None, ""),
    ("transitions", "transitions per show", "{:.1f}", None, ""),
    ("formation_changes_per_section_change", "formation changes / section change", "{:.2f}", None, ""),
    ("mean_formation_length_eights", "mean formation length (eights)", "{:.1f}", None, ""),
    ("min_formation_length_eights", "shortest formation (eights)", "{:.1f}", lambda v: v >= 2, ">= 2"),
    ("non_unison_eight_share", "eights not in pure unison", "{:.1%}", None, ""),
    ("distinct_moves_per_min", "distinct moves / minute", "{:.1f}", None, ""),
    ("distinct_formations", "distinct formations", "{:.1f}", None, ""),
    ("chorus_reuse", "chorus reuse", "{:.1%}", None, ""),
    ("floor_penetration_max_cm", "floor penetration, max (cm)", "{:.1f}", None, ""),
    ("joint_limit_violation_share", "frames over a joint limit", "{:.2%}", None, ""),
    ("max_joint_angular_speed_deg_s", "max joint angular speed (deg/s)", "{:.0f}", None, ""),
)


def log(text: str) -> None:
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


def spread_order(n: int) -> list[int]:
    """0 .. n−1 in an order whose every prefix is spread over the range (van der Corput)."""

    def radical_inverse(i: int) -> float:
        x, f = 0.0, 0.5
        while i:
            x += f * (i & 1)
            i >>= 1
            f /= 2
        return x

    order: list[int] = []
    i = 0
    while len(order) < n:
        k = int(radical_inverse(i) * n)
        if k not in order:
            order.append(k)
        i += 1
    return order


def pick_songs(n: int) -> list[Path]:
    """``n`` songs spread over the sorted dev set, in an order whose prefixes are spread too (so a
    run cut short by the time budget still samples the whole set). Deterministic."""
    songs = sorted((RWC / "midi").glob("*.mid"))
    return [songs[i] for i in spread_order(len(songs))[: max(0, n)]]


def measure_song(song: str, dancers: int, seed: int, fps: int, via_folder: bool = False) -> dict:
    """Gunbu and both baselines for one song: {kind: metrics} plus timings, or {'error': text}."""
    from gunbu.choreo import plan as make_plan
    from gunbu.export import write_show_folder
    from gunbu.metrics.baseline import bake_show, baseline_plan
    from gunbu.metrics.evaluate import beat_alignment, load_show, measure, read_beats_file, show_from_baked
    from gunbu.motion import Library
    from gunbu.music import analyze
    from gunbu.stage import Stage

    path = Path(song)
    out: dict = {"song": path.stem, "seconds": {}}
    tmp = Path(tempfile.mkdtemp(prefix=f"gunbu-bench-{path.stem}-"))
    try:
        t0 = time.perf_counter()
        music = analyze(path)
        library = Library.vocabulary()  # the default show's moves (the AIST++ library)
        stage = Stage()
        out["seconds"]["analyze"] = time.perf_counter() - t0
        out["duration_s"] = music.duration_s
        beats_file = RWC / "beats" / f"{path.stem}.csv"
        human = read_beats_file(beats_file) if beats_file.is_file() else None
        for kind in KINDS:
            t0 = time.perf_counter()
            if kind == "gunbu":
                p = make_plan(music, dancers, library, stage, seed)
            else:
                p = baseline_plan(kind, music, dancers, library, stage, seed)
            if via_folder:
                folder = write_show_folder(p, library, tmp / kind, fps)
                t1 = time.perf_counter()
                show = load_show(folder)
            else:
                doc, baked = bake_show(p, library, fps)
                t1 = time.perf_counter()
                show = show_from_baked(doc, baked, f"{path.stem} {kind}")
            res = measure(show, diagnostics=kind == "gunbu")
            metrics = dict(res["metrics"])
            metrics["bas_human"] = beat_alignment(show, human) if human is not None else float("nan")
            out[kind] = metrics
            if kind == "gunbu":
                out["diagnostics"] = res.get("diagnostics", {})
            out["seconds"][kind] = t1 - t0
            out["seconds"][kind + "_measure"] = time.perf_counter() - t1
    except Exception as exc:  # noqa: BLE001 - a benchmark reports failures instead of stopping
        out["error"] = f"{exc.__class__.__name__}: {exc}"
        out["trace"] = traceback.format_exc(limit=4)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out


def fmt(value: float, spec: str) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a"
    return spec.format(value)


def mean_of(rows: list[dict], kind: str, key: str) -> float:
    return finite_mean(r[kind].get(key) for r in rows if kind in r)


def misses(rows: list[dict]) -> list[str]:
    """'song (measure value, …)' for every song whose Gunbu show misses one of the issue's targets."""
    out = []
    for r in rows:
        bad = []
        for key, label, spec, test, _target in TARGETS:
            v = r["gunbu"].get(key)
            if test is None or v is None or (isinstance(v, float) and math.isnan(v)):
                continue
            if not test(v):
                bad.append(f"{label} {fmt(v, spec)}")
        if bad:
            out.append(f"{r['song']} ({'; '.join(bad)})")
    return out


def notes(rows: list[dict]) -> list[str]:
    """Reading the table: what the numbers do and do not say (written from the numbers themselves)."""
    out = []
    g, u = mean_of(rows, "gunbu", "bas"), mean_of(rows, "unison", "bas")
    if u > g:
        out.append(
            f"- BAS rewards a motion stop near every music beat: the unison baseline, one chain of "
            f"count-length moves, scores {u:.3f} against Gunbu's {g:.3f}, whose key motions, canons and "
            "travel break the every-count pulse. BAS measures pulse, not choreography (EDGE, Tseng et al. "
            "CVPR 2023, shows the field's automatic metrics to be flawed and relies on a user study)."
        )
    if rows:
        out.append(
            "- The accent hit rate reads the move roles of show.json (a key motion placed on the accent), so "
            "the baselines, whose moves carry no roles, score 0 by construction; the motion-only 'accents "
            "marked by a strong stop' row is the like-for-like comparison."
        )
    return out + [""] if out else []


def diagnostics_lines(rows: list[dict]) -> list[str]:
    """Where Gunbu's PFC and foot skating come from, averaged over the songs."""

    def mean_shares(key: str, top: int = 0) -> str:
        acc: dict[str, float] = {}
        for r in rows:
            for k, v in r.get("diagnostics", {}).get(key, {}).items():
                acc[k] = acc.get(k, 0.0) + v / len(rows)
        items = sorted(acc.items(), key=lambda kv: -kv[1])
        items = items[:top] if top else items
        return ", ".join(f"{k} {v:.0%}" for k, v in items if v >= 0.005) or "-"

    if not any(r.get("diagnostics") for r in rows):
        return []
    return [
        "",
        "Where Gunbu's PFC and foot skating come from (share by move role, mean over songs): frames — "
        f"{mean_shares('frame_share_by_role')}; PFC — {mean_shares('pfc_share_by_role')} (moves: "
        f"{mean_shares('pfc_share_by_move', 5)}); foot skating — {mean_shares('skating_share_by_role')} "
        f"(moves: {mean_shares('skating_share_by_move', 5)}).",
        "",
    ]


def section(
    rows: list[dict],
    failed: list[dict],
    args: argparse.Namespace,
    n_planned: int,
    skipped: int,
    seconds: float,
) -> str:
    lines = ["## Quality", ""]
    cmd = f".venv/bin/python bench/bench_quality.py --songs {args.songs} --dancers {args.dancers}"
    lines += [
        f"Command: `{cmd}` (part of `make bench`). Date {dt.datetime.now(dt.UTC):%Y-%m-%d %H:%M} UTC, "
        f"{os.cpu_count()} cores, {args.jobs} worker process(es), {seconds:.0f} s.",
        "",
    ]
    lines += [
        f"Songs: {len(rows)} of the 50 RWC pop dev songs (`../shared/data/music/rwc_pop_dev`, "
        f"{n_planned} planned, spread over the sorted list; {len(failed)} failed, {skipped} not run "
        f"within the time budget), {args.dancers} dancers, seed {args.seed}, {args.fps} fps. Each show is "
        "baked and measured by `gunbu.metrics` with the functions `gunbu evaluate` uses ("
        + (
            "through an output folder, show.json + dancers/*.bvh"
            if args.via_folder
            else "in memory, skipping the BVH round trip, which changes the measures only at the BVH's text "
            "precision; `--via-folder` goes through the files"
        )
        + "); the baselines are generated from the same music analysis "
        "(`gunbu evaluate OUTDIR --baseline unison|random`).",
        "",
    ]
    if not rows:
        lines += ["_No song could be measured._", ""]
    else:
        lines += [
            "Mean over songs (targets are the issue's; a ✓ marks a Gunbu mean that meets its target):",
            "",
            "| measure | Gunbu | unison baseline | random baseline | target | met |",
            "|---|---:|---:|---:|---|---|",
        ]
        for key, label, spec, test, target in TARGETS:
            g = mean_of(rows, "gunbu", key)
            u = mean_of(rows, "unison", key)
            r = mean_of(rows, "random", key)
            met = "" if test is None or math.isnan(g) else ("✓" if test(g) else "✗")
            lines.append(f"| {label} | {fmt(g, spec)} | {fmt(u, spec)} | {fmt(r, spec)} | {target} | {met} |")
        lines += ["", "Songs where Gunbu misses a target: " + (", ".join(misses(rows)) or "none") + ".", ""]
        lines += notes(rows)
        lines += [
            "References (from the literature, as quoted in issue 9): BAS — AIST++ ground truth 0.2374, "
            "Bailando++ 0.272, EDGE 0.2334, Lodge 0.2423; PFC — EDGE 1.536, Bailando 1.754; foot skating "
            "— FineDance ground truth 6.22 % (Lodge); trajectory-intersection frequency of learned group "
            "models 0.10–0.36.",
            "",
        ]
        lines += [
            "Per song (Gunbu / unison / random):",
            "",
            "| song | s | BAS | PFC | foot skating | collision frames | crossings | accent hits |",
            "|---|---:|---|---|---|---|---|---|",
        ]
        for r in rows:

            def trio(key: str, spec: str, row: dict = r) -> str:
                return " / ".join(fmt(row[k].get(key), spec) for k in KINDS)

            lines.append(
                f"| {r['song']} | {r['duration_s']:.0f} | {trio('bas', '{:.3f}')} | {trio('pfc', '{:.2f}')} | "
                f"{trio('foot_skating_ratio', '{:.1%}')} | {trio('collision_frame_rate', '{:.1%}')} | "
                f"{trio('crossings_total', '{:.0f}')} | {trio('accent_hit_rate', '{:.0%}')} |"
            )
        lines += diagnostics_lines(rows)
        t = {
            k: float(np.mean([r["seconds"].get(k, 0.0) for r in rows]))
            for k in ("analyze", "gunbu", "unison", "random", "gunbu_measure")
        }
        lines += [
            "",
            f"Time per song (mean): analysis {t['analyze']:.1f} s; plan + bake"
            + (" + write" if args.via_folder else "")
            + f": Gunbu "
            f"{t['gunbu']:.1f} s, unison {t['unison']:.1f} s, random {t['random']:.1f} s; measuring "
            f"{t['gunbu_measure']:.1f} s per show.",
            "",
        ]
    for f in failed:
        lines.append(f"- {f['song']}: failed — {f['error']}")
    if failed:
        lines.append("")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "--songs",
        type=int,
        default=DEFAULT_SONGS,
        help=f"how many dev songs (default {DEFAULT_SONGS}, all; under make bench as many as fit its "
        "time budget, in a spread order)",
    )
    ap.add_argument("--dancers", type=int, default=7)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--fps", type=int, default=30)
    ap.add_argument(
        "--via-folder",
        action="store_true",
        help="write every show as a folder and read it back (as gunbu evaluate does; slower)",
    )
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    add_budget_option(
        ap, "stop starting songs after this many seconds (default: $GUNBU_BENCH_BUDGET_S, else none)"
    )
    args = ap.parse_args(argv)
    if not (RWC / "midi").is_dir():
        print(
            f"## Quality\n\n_Skipped: the RWC dev songs are not at {RWC} (they are in CI, not in a fresh clone)._\n"
        )
        return 0
    songs = pick_songs(max(1, args.songs))
    t0 = time.perf_counter()
    # Leave a margin for the songs still running when the budget is reached.
    deadline = t0 + args.budget_s * 0.85 if args.budget_s > 0 else math.inf
    rows: list[dict] = []
    failed: list[dict] = []
    done = 0
    with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        pending = {}
        todo = list(songs)
        while todo or pending:
            while todo and len(pending) < max(1, args.jobs) and time.perf_counter() < deadline:
                s = todo.pop(0)
                pending[
                    pool.submit(measure_song, str(s), args.dancers, args.seed, args.fps, args.via_folder)
                ] = s
            if not pending:
                break
            finished = [f for f in pending if f.done()]
            if not finished:
                time.sleep(0.2)
                continue
            for f in finished:
                pending.pop(f)
                res = f.result()
                done += 1
                if "error" in res:
                    failed.append(res)
                    log(f"quality: {res['song']} failed: {res['error']}\n{res.get('trace', '')}")
                else:
                    rows.append(res)
                    g = res["gunbu"]
                    log(
                        f"quality: {res['song']} BAS {g['bas']:.3f} PFC {g['pfc']:.2f} "
                        f"skate {g['foot_skating_ratio']:.1%} collide {g['collision_frame_rate']:.1%} "
                        f"cross {g['crossings_total']} accents {g['accent_hit_rate']:.0%} "
                        f"({time.perf_counter() - t0:.0f} s)"
                    )
        skipped = len(todo)
    rows.sort(key=lambda r: r["song"])
    print(section(rows, failed, args, len(songs), skipped, time.perf_counter() - t0))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
