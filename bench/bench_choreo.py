"""Choreography planner benchmark: speed and the issue's plan checks on the RWC dev songs.

Run: .venv/bin/python bench/bench_choreo.py [--songs N]
Prints one Markdown section (``## Choreography``) to stdout; progress goes to stderr. Exits 0.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))
sys.path.insert(0, str(REPO / "bench"))

from gunbu.choreo import plan  # noqa: E402
from gunbu.choreo.checks import check_plan  # noqa: E402
from gunbu.motion import Library  # noqa: E402
from gunbu.music import analyze  # noqa: E402
from gunbu.stage import Stage  # noqa: E402
from summary import Budget  # noqa: E402

RWC = REPO.parent / "shared" / "data" / "music" / "rwc_pop_dev"
DANCERS = (3, 5, 7, 12)


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def best_of(fn, repeats: int = 5) -> tuple[float, float]:  # noqa: ANN001
    """(best wall time, CPU time of that run): the machine is shared, so the CPU time shows the cost
    without the waiting for the other jobs."""
    best = (float("inf"), float("inf"))
    for _ in range(repeats):
        t, c = time.perf_counter(), time.process_time()
        fn()
        run = (time.perf_counter() - t, time.process_time() - c)
        best = min(best, run)
    return best


def four_minute_song() -> tuple[str, object]:
    """The RWC dev song whose length is nearest to 4 minutes (analysis not timed)."""
    best = None
    for f in sorted((RWC / "midi").glob("*.mid")):
        m = analyze(f)
        score = abs(m.duration_s - 240.0)
        if best is None or score < best[0]:
            best = (score, f.stem, m)
        if score < 10:
            break
    assert best is not None
    return best[1], best[2]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--songs", type=int, default=50, help="how many RWC dev songs to check (default all 50)")
    args = ap.parse_args()
    budget = Budget()  # make bench's share: a song starts only while one as long as the longest fits
    out = [
        "## Choreography",
        "",
        "Command: `.venv/bin/python bench/bench_choreo.py` (machine: 2 cores shared with other jobs; "
        f"date {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}).",
        "",
    ]
    library = Library.vocabulary()  # the default show's moves (the AIST++ library)
    if not RWC.is_dir():
        out.append(f"Skipped: {RWC} is absent.")
        print("\n".join(out))
        return 0

    # --- speed: a ~4-minute song, 7 and 64 dancers (64 on a 16 x 12 m stage so they can move) ---
    name, music = four_minute_song()
    plan(music, 7, library, Stage(), 0)  # warm the move network (built once per library)
    t7, c7 = best_of(lambda: plan(music, 7, library, Stage(), 0))
    big = Stage(width_m=16.0, depth_m=12.0)
    short = budget.seconds > 0  # under make bench's budget one run of each 64-dancer plan
    t64, c64 = best_of(lambda: plan(music, 64, library, big, 0), repeats=1 if short else 3)
    t64s, c64s = best_of(lambda: plan(music, 64, library, Stage(), 0), repeats=1 if short else 2)

    def row(n: int, stage: str, wall: float, cpu: float, target: float) -> str:
        return (
            f"| {name} | {music.duration_s:.0f} s | {n} | {stage} | {wall:.3f} s | {cpu:.3f} s | < {target:g} s: "
            f"wall {'met' if wall < target else 'MISSED'}, CPU {'met' if cpu < target else 'MISSED'} |"
        )

    out += [
        "### Speed (planning only; the music analysis is not timed)",
        "",
        "| song | length | dancers | stage | wall time (best run) | CPU time of that run | target |",
        "|---|---:|---:|---|---:|---:|---|",
        row(7, "10 x 8 m", t7, c7, 0.5),
        row(64, "16 x 12 m", t64, c64, 3.0),
        row(64, "10 x 8 m", t64s, c64s, 3.0),
        "",
        f"Load average while measuring: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (wall time counts "
        "the waiting for other jobs; CPU time is the planner's own cost).",
        "",
        "On the 10 x 8 m stage 64 dancers fill the stage, so every formation is the same grid and the "
        "planner keeps it (no transitions); the 16 x 12 m stage lets them travel.",
        "",
    ]

    # --- the checks on every song and group size ---
    files = sorted((RWC / "midi").glob("*.mid"))[: args.songs]
    rows = {
        n: {
            "plans": 0,
            "tiling": 0,
            "short": 0,
            "crossings": 0,
            "clear_min": float("inf"),
            "unmet": 0,
            "unison_fail": 0,
            "needs": 0,
            "nonuni": [],
            "time": [],
            "squeezed": 0,
            "speed_max": 0.0,
            "met": [],
            "longest_s": 0.0,
        }
        for n in DANCERS
    }
    failures: list[str] = []
    for f in budget.take(files):
        music = analyze(f)
        for n in DANCERS:
            t = time.perf_counter()
            p = plan(music, n, library, Stage(), 0)
            r = rows[n]
            r["time"].append(time.perf_counter() - t)
            c = check_plan(p)
            r["plans"] += 1
            r["tiling"] += bool(c["tiling_problems"])
            r["short"] += bool(c["short_formations"])
            r["crossings"] += c["crossings"]
            r["clear_min"] = min(r["clear_min"], c["min_clearance_m"])
            r["unmet"] += len(c["unmet_accents"])
            r["nonuni"].append(c["non_unison_eights"])
            r["squeezed"] += len(c["squeezed_travels"])
            r["speed_max"] = max(
                [
                    r["speed_max"],
                    *(float(t.transition.longest_distance_m) / t.n_counts for t in p.transitions),
                ]
            )
            starts = [f0.start_count for f0 in p.formations]
            bounds = [sec.start_count for sec in music.sections[1:]]
            if bounds:  # section changes met by a new formation within half an eight (as gunbu evaluate)
                r["met"].append(sum(any(abs(a - b) <= 4 for a in starts[1:]) for b in bounds) / len(bounds))
            cs = music.counts_s
            r["longest_s"] = max(
                [
                    r["longest_s"],
                    *((cs[min(f0.end_count, len(cs) - 1)] - cs[f0.start_count]) for f0 in p.formations),
                ]
            )
            if c["squeezed_travels"]:
                failures.append(
                    f"{f.stem} n={n}: travels faster than a walkable step {c['squeezed_travels']}"
                )
            if c["needs_non_unison"]:
                r["needs"] += 1
                if c["non_unison_eights"] < 0.25:
                    r["unison_fail"] += 1
                    failures.append(f"{f.stem} n={n}: non-unison eights {c['non_unison_eights']:.2f}")
            if c["unmet_accents"]:
                failures.append(f"{f.stem} n={n}: accents not met at counts {c['unmet_accents']}")
            if c["short_formations"]:
                failures.append(f"{f.stem} n={n}: formations shorter than 16 counts {c['short_formations']}")
            if c["min_clearance_m"] < 0.6 - 1e-6 or c["crossings"]:
                failures.append(
                    f"{f.stem} n={n}: crossings {c['crossings']}, clearance {c['min_clearance_m']:.3f} m"
                )
        log(f"{f.stem} done ({budget.taken}/{len(files)})")

    out += [
        f"### Plan checks on {budget.taken} RWC dev songs (seed 0, default 10 x 8 m stage)",
        "",
        "| dancers | plans | every count one move | formations ≥ 16 counts | crossings | min clearance (m) "
        "| accents ≥ 0.5 unmet | songs needing non-unison | of those < 25 % non-unison eights "
        "| mean non-unison eights | squeezed travels (> step +5 %) | fastest travel (m/count) "
        "| section changes met by a formation change | longest formation (s) | mean plan time (s) |",
        "|---:|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for n in DANCERS:
        r = rows[n]
        if not r["plans"]:
            continue
        out.append(
            f"| {n} | {r['plans']} | {r['plans'] - r['tiling']}/{r['plans']} | {r['plans'] - r['short']}/"
            f"{r['plans']} | {r['crossings']} | {r['clear_min']:.3f} | {r['unmet']} | {r['needs']} | "
            f"{r['unison_fail']} | {sum(r['nonuni']) / len(r['nonuni']):.2f} | {r['squeezed']} | "
            f"{r['speed_max']:.2f} | {sum(r['met']) / max(1, len(r['met'])):.0%} | {r['longest_s']:.0f} | "
            f"{sum(r['time']) / len(r['time']):.3f} |"
        )
    out.append("")
    if failures:
        out += ["Plans missing a target:", ""] + [f"- {x}" for x in failures[:30]]
        if len(failures) > 30:
            out.append(f"- … and {len(failures) - 30} more")
    else:
        out.append("Every plan met every target.")
    out.append("")
    out.append(budget.note(budget.taken, len(files), "songs", "bench/bench_choreo.py"))
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
