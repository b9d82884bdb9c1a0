"""Staging for the house (issue 18) on the RWC pop dev songs × 5, 7 and 12 dancers.

For each song and group size: Gunbu's plan (gunbu.choreo.plan), measured by gunbu.metrics.staging on
the plan's formations, transitions and moves exactly as `gunbu evaluate` reads them from show.json:
hidden share (house view), distinct front-centre dancers, stage depth used, staggered/sequential
transitions, canons (offsets, stage order), featured spans; and the earlier guarantees (crossings by
the one rule of planner and measures, ``gunbu.stage.geometry.path_crossing_pairs``; clearance). With 7 dancers the show is also baked and lit (gunbu.lighting.design_lights) and the
chorus / verse light-intensity ratio is measured on the **human** section labels of the song
(sections/*.sections.txt) as well as on Gunbu's own.

    .venv/bin/python bench/bench_staging.py               # all 50 dev songs
    .venv/bin/python bench/bench_staging.py --songs 10    # a subset (the first 10 by name)
    .venv/bin/python bench/bench_staging.py --every 5     # a deterministic sample: every 5th song by name

The plans dance the default show's moves (the captured AIST++ library, ``Library.vocabulary()``; its
level tags give the levels device its low moves); ``--library keyframed`` measures the keyframed one.
Also measured: levels per song (eights where some dancers go low while the others stand), jump travels
into a section quieter than the song's median count (target 0), the stamina budget (the largest share of
jumps and hops in any 64-count window over every dancer, target ≤ 15 %) and the accent hit rate.

Prints the '## Staging' Markdown section to stdout; progress on stderr.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))
sys.path.insert(0, str(REPO / "bench"))

from summary import Budget, add_budget_option, finite_mean  # noqa: E402

RWC = REPO.parent / "shared" / "data" / "music" / "rwc_pop_dev"
DANCERS = (5, 7, 12)
LIT_DANCERS = 7
KEYS = (
    ("hidden_share", "formation time with a dancer hidden", "{:.1%}", "0"),
    ("front_centre_dancers", "distinct front-centre dancers", "{:.1f}", ">= 3 (7 dancers)"),
    ("depth_share", "stage depth used", "{:.0%}", ">= 60%"),
    ("staggered_share", "transitions staggered or sequential", "{:.0%}", ">= 30%"),
    ("featured_spans", "featured spans per song", "{:.1f}", ">= 1 with a chorus"),
    ("levels", "levels per song (eights with some dancers low)", "{:.1f}", ">= 1"),
    ("calm_jump_travels", "jump travels into calm sections", "{:.0f}", "0"),
    ("max_jump_share_64", "max jump/hop share in a 64-count window", "{:.0%}", "<= 15%"),
    ("canons", "canons per song", "{:.1f}", ""),
    ("canon_stage_order_share", "canons in stage order", "{:.0%}", "100%"),
    ("crossings", "path crossings (total)", "{:.0f}", "0"),
    ("min_clearance_m", "min clearance in transitions (m)", "{:.2f}", ">= 0.60"),
    ("accent_hit_rate", "accents met", "{:.0%}", ">= 90%"),
)


def log(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def human_sections(name: str) -> list[tuple[float, float, str]]:
    rows = []
    for line in (RWC / "sections" / f"{name}.sections.txt").read_text().splitlines():
        parts = line.split("\t")
        if len(parts) >= 3 and parts[0].strip().isdigit():
            rows.append((int(parts[0]) / 100.0, int(parts[1]) / 100.0, parts[2].strip().strip('"')))
    return rows


def plan_doc(p, stage) -> dict:  # noqa: ANN001
    from gunbu.show.document import _plan_entries

    doc = _plan_entries(p)
    doc["music"] = p.music.to_dict()
    doc["stage"] = {
        "width_m": stage.width_m,
        "depth_m": stage.depth_m,
        "min_spacing_m": stage.min_spacing_m,
        "body_radius_m": stage.body_radius_m,
    }
    return doc


def measure_song(path: Path, seed: int, library_name: str = "aist") -> dict:
    from gunbu.choreo import plan as make_plan
    from gunbu.choreo.keymotions import move_table
    from gunbu.lighting import design_lights
    from gunbu.metrics import staging, structure
    from gunbu.metrics.baseline import bake_show
    from gunbu.metrics.stamina import stamina_measures
    from gunbu.metrics.timeline import move_grid
    from gunbu.motion import Library
    from gunbu.music import analyze
    from gunbu.stage import Stage

    music = analyze(path)
    library = Library.vocabulary(library_name)
    info = move_table(library)
    stage = Stage()
    has_chorus = any(s.label == "chorus" for s in music.sections)
    out: dict = {"song": path.stem, "has_chorus": has_chorus}
    for n in DANCERS:
        t0 = time.process_time()
        p = make_plan(music, n, library, stage, seed)
        cpu = time.process_time() - t0
        doc = plan_doc(p, stage)
        m = staging.staging_measures(doc)
        canons = staging.canon_report(doc)
        m["canon_stage_order_share"] = (
            sum(1 for c in canons if c["stage_order"]) / len(canons) if canons else float("nan")
        )
        m["canon_offsets"] = sorted({c["offset_counts"] for c in canons})
        m["crossings"] = sum(len(t.transition.crossing_pairs()) for t in p.transitions)  # the one rule
        m["min_clearance_m"] = min(
            (float(t.transition.min_clearance_m) for t in p.transitions), default=math.inf
        )
        m["plan_cpu_s"] = cpu
        m["levels"] = sum(1 for d in p.decisions if d.rule == "levels")
        st = stamina_measures(doc, info)
        m["calm_jump_travels"] = st["mood_jump_travels_in_calm_sections"]
        m["max_jump_share_64"] = st["stamina_max_jump_share_64"]
        grid = move_grid(doc["moves"], n, music.n_counts, first_dancer=1)
        m["accent_hit_rate"] = structure.accent_hit_rate([a.count for a in music.accents], grid)
        if n == LIT_DANCERS:
            _doc, baked = bake_show(p, library, 30)
            tracks = design_lights(p, baked.energy_per_count, seed)
            own = [(float(s.start_s), float(s.end_s), s.label) for s in music.sections]
            m["light_ratio_human"] = staging.tracks_light_ratio(tracks, human_sections(path.stem))
            m["light_ratio_own"] = staging.tracks_light_ratio(tracks, own)
        out[n] = m
    return out


def mean(rows: list[dict], n: int, key: str) -> float:
    return finite_mean(r[n].get(key) for r in rows)


def section(rows: list[dict], seconds: float, library: str = "aist") -> str:
    lines = [
        "## Staging",
        "",
        f"`bench/bench_staging.py`: {len(rows)} RWC pop dev songs × {', '.join(map(str, DANCERS))} dancers, "
        f"the {library} library, seed 0, default 10 × 8 m stage ({seconds:.0f} s wall on a loaded machine). "
        "Means over the songs; the worst song in brackets.",
        "",
        "| measure | " + " | ".join(f"{n} dancers" for n in DANCERS) + " | target |",
        "|---|" + "---|" * len(DANCERS) + "---|",
    ]
    worst_max = {"hidden_share", "crossings", "calm_jump_travels", "max_jump_share_64"}
    for key, label, spec, target in KEYS:
        cells = []
        for n in DANCERS:
            vals = [r[n][key] for r in rows if math.isfinite(float(r[n][key]))]
            if not vals:
                cells.append("-")
                continue
            worst = max(vals) if key in worst_max else min(vals)
            cells.append(f"{spec.format(float(np.mean(vals)))} ({spec.format(float(worst))})")
        lines.append(f"| {label} | " + " | ".join(cells) + f" | {target} |")
    fc = {n: [r[n]["front_centre_dancers"] for r in rows] for n in DANCERS}
    feat = {n: [r[n]["featured_spans"] for r in rows if r["has_chorus"]] for n in DANCERS}
    offsets = sorted({o for r in rows for n in DANCERS for o in r[n]["canon_offsets"]})
    hum = [
        r[LIT_DANCERS]["light_ratio_human"]
        for r in rows
        if math.isfinite(r[LIT_DANCERS]["light_ratio_human"])
    ]
    own = [
        r[LIT_DANCERS]["light_ratio_own"] for r in rows if math.isfinite(r[LIT_DANCERS]["light_ratio_own"])
    ]
    lines += [
        "",
        "- songs with ≥ 3 front-centre dancers: "
        + ", ".join(f"{sum(1 for v in fc[n] if v >= 3)}/{len(fc[n])} at {n}" for n in DANCERS)
        + "; songs with a chorus and ≥ 1 featured span: "
        + ", ".join(f"{sum(1 for v in feat[n] if v >= 1)}/{len(feat[n])} at {n}" for n in DANCERS)
        + ".",
        f"- canon offsets used (counts): {', '.join(f'{o:g}' for o in offsets) or '-'}.",
        f"- light intensity chorus / verses ({LIT_DANCERS} dancers): human labels mean "
        f"{np.mean(hum):.2f}, median {np.median(hum):.2f}, ≥ 1.2 in {sum(1 for v in hum if v >= 1.2)}/{len(hum)} "
        f"songs (target ≥ 1.2); Gunbu's own labels mean {np.mean(own):.2f}.",
        f"- plan CPU time per song (loaded machine): {mean(rows, 7, 'plan_cpu_s'):.2f} s at 7 dancers, "
        f"{mean(rows, 12, 'plan_cpu_s'):.2f} s at 12.",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--songs", type=int, default=50)
    ap.add_argument("--every", type=int, default=1, help="measure every k-th song by name (a fixed sample)")
    ap.add_argument("--library", default="aist", help="the built-in move library the plans dance")
    ap.add_argument(
        "--rows",
        type=Path,
        help="keep each song's measures in this JSON-lines file as it is done; songs "
        "already in it are not measured again (a run stopped by its budget goes on from there)",
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=1)
    add_budget_option(ap, "start no song after this many seconds (the section says how many were measured)")
    args = ap.parse_args(argv)
    if not (RWC / "midi").is_dir():
        print(f"## Staging\n\n_Skipped: the RWC dev songs are not at {RWC}._\n")
        return 0
    songs = sorted((RWC / "midi").glob("*.mid"))[:: max(1, args.every)][: max(1, args.songs)]
    t0 = time.perf_counter()
    budget = Budget(args.budget_s)  # a song is started only while one more as long as the longest fits
    longest, started = 0.0, {}
    rows = _kept_rows(args.rows, {s.stem for s in songs})
    todo = [s for s in songs if s.stem not in {r["song"] for r in rows}]
    with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        pending: dict = {}
        while todo or pending:
            while todo and len(pending) < max(1, args.jobs) and budget.fits(1.25 * longest):
                s = todo.pop(0)
                fut = pool.submit(measure_song, s, args.seed, args.library)
                pending[fut], started[fut] = s, time.perf_counter()
            if not pending:
                break
            done, _ = wait(list(pending), return_when=FIRST_COMPLETED)
            for f in done:
                s = pending.pop(f)
                longest = max(longest, time.perf_counter() - started.pop(f))
                try:
                    r = f.result()
                except Exception as exc:  # noqa: BLE001 - a benchmark reports failures instead of stopping
                    log(f"staging: {s.stem} failed: {exc.__class__.__name__}: {exc}")
                    continue
                rows.append(r)
                _log_row(r)
                if args.rows is not None:
                    with args.rows.open("a") as fh:
                        fh.write(json.dumps(r) + "\n")
    rows.sort(key=lambda r: r["song"])
    if rows:
        print(section(rows, time.perf_counter() - t0, args.library))
        print(budget.note(len(rows), len(songs), "songs", "bench/bench_staging.py --jobs 2"))
    return 0


def _kept_rows(path: Path | None, wanted: set[str]) -> list[dict]:
    """The rows of ``path`` (JSON lines) for the songs in ``wanted``, with the dancer keys as ints."""
    if path is None or not path.exists():
        return []
    out = []
    for line in path.read_text().splitlines():
        r = json.loads(line)
        if r["song"] in wanted:
            out.append({(int(k) if k.isdigit() else k): v for k, v in r.items()})
    return out


def _log_row(r: dict) -> None:
    g = r[7]
    log(
        f"staging: {r['song']} hidden {g['hidden_share']:.0%} centre {g['front_centre_dancers']} "
        f"depth {g['depth_share']:.0%} staggered {g['staggered_share']:.0%} featured {g['featured_spans']} "
        f"levels {g['levels']} calm jumps {g['calm_jump_travels']} jump share {g['max_jump_share_64']:.0%} "
        f"accents {g['accent_hit_rate']:.0%} 12: centre {r[12]['front_centre_dancers']} featured {r[12]['featured_spans']} "
        f"light {g['light_ratio_human']:.2f}/{g['light_ratio_own']:.2f}"
    )


if __name__ == "__main__":
    raise SystemExit(main())
