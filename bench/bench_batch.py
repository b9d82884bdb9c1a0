"""Batch benchmark (issue 16): a catalogue of songs with `gunbu batch` on Ray against a plain loop.

    .venv/bin/python bench/bench_batch.py              # 20 RWC songs, 5 dancers, no audio, 2 workers
    .venv/bin/python bench/bench_batch.py --songs 6    # a quicker look

The same songs are made twice from fresh processes: once by a sequential shell-style loop of
`gunbu generate SONG --dancers 5 --no-audio` (one process per song), once by
`gunbu batch SONGS --workers 2` (a local Ray started by the command). Reported: wall seconds and
songs per minute of each, the speed-up (target >= 1.7x), Ray's start-up, and Ray's overhead per song:
the batch's wall time beyond its start-up and the songs' own task seconds shared over the workers.
Under the collector's budget (GUNBU_BENCH_BUDGET_S) the song count shrinks to fit.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
RWC = REPO.parent / "shared" / "data" / "music" / "rwc_pop_dev" / "midi"
GUNBU = [sys.executable, "-m", "gunbu.cli", "-q"]
N_SONGS, DANCERS, WORKERS, TARGET = 20, 5, 2, 1.7
BUDGET_S = float(os.environ.get("GUNBU_BENCH_BUDGET_S", "0") or 0)
# Both runs of one song take roughly this many seconds here (a 4-minute RWC song, 5 dancers).
SECONDS_PER_SONG_BOTH_RUNS = 9.0


def log(text: str) -> None:
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


def sequential(songs: list[Path], out: Path) -> float:
    t0 = time.perf_counter()
    for i, song in enumerate(songs, 1):
        cmd = GUNBU + ["generate", str(song), "--dancers", str(DANCERS), "--no-audio"]
        subprocess.run(cmd + ["--out", str(out / song.stem)], check=True, capture_output=True)
        log(f"  loop {i}/{len(songs)} {song.stem}: {time.perf_counter() - t0:.1f} s")
    return time.perf_counter() - t0


def ray_start_s() -> float:
    """Seconds for this machine to start (and stop) a local Ray: what every `gunbu batch` pays once."""
    code = (
        "import time; t=time.perf_counter(); import ray; "
        f"ray.init(num_cpus={WORKERS}, include_dashboard=False, log_to_driver=False, logging_level='error'); "
        "print(time.perf_counter()-t); ray.shutdown()"
    )
    res = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return float(res.stdout.strip().splitlines()[-1])


def batch(songs: list[Path], out: Path) -> tuple[float, list[dict]]:
    t0 = time.perf_counter()
    cmd = GUNBU + ["batch", *map(str, songs), "--out", str(out), "--dancers", str(DANCERS), "--no-audio"]
    subprocess.run(cmd + ["--workers", str(WORKERS)], check=True, capture_output=True)
    wall = time.perf_counter() - t0
    return wall, json.loads((out / "manifest.json").read_text())["songs"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--songs", type=int, default=N_SONGS)
    args = ap.parse_args()
    lines = ["## Batch", ""]
    if not RWC.is_dir():
        print("\n".join(lines + [f"Skipped: {RWC} is absent."]))
        return
    try:
        import ray  # noqa: F401
    except ImportError:
        print("\n".join(lines + ["Skipped: Ray is not installed (pip install 'gunbu[batch]')."]))
        return
    n = args.songs
    if BUDGET_S > 0:
        n = max(4, min(n, int((BUDGET_S - 30) / SECONDS_PER_SONG_BOTH_RUNS)))
    songs = sorted(RWC.glob("*.mid"))[:n]
    with tempfile.TemporaryDirectory(prefix="gunbu-bench-batch-") as tmp:
        log(f"batch bench: {len(songs)} songs, sequential loop")
        t_loop = sequential(songs, Path(tmp) / "loop")
        log("batch bench: gunbu batch on Ray")
        t_ray, entries = batch(songs, Path(tmp) / "ray")
        start = ray_start_s()
    ok = sum(e["status"] == "ok" for e in entries)
    task_s = sum(e["seconds"] or 0.0 for e in entries)
    overhead = (t_ray - start - task_s / WORKERS) / len(songs)
    speedup = t_loop / t_ray
    lines += [
        f"Command: `.venv/bin/python bench/bench_batch.py{'' if n == N_SONGS else f' --songs {n}'}` — "
        f"the first {len(songs)} RWC-MDB-P-2001 MIDI files, {DANCERS} dancers, `--no-audio`, from fresh "
        f"processes on {os.cpu_count()} cores.",
        "",
        "| run | wall s | songs per minute |",
        "|---|---|---|",
        f"| sequential loop of `gunbu generate` | {t_loop:.1f} | {60 * len(songs) / t_loop:.1f} |",
        f"| `gunbu batch --workers {WORKERS}` (local Ray) | {t_ray:.1f} | {60 * len(songs) / t_ray:.1f} |",
        "",
        f"Speed-up {speedup:.2f}x (target >= {TARGET}x: {'met' if speedup >= TARGET else 'NOT met'}); "
        f"{ok}/{len(songs)} shows ok. Ray's start-up {start:.1f} s once per batch; its overhead per song "
        f"(batch wall - start-up - task seconds / {WORKERS} workers, over {len(songs)} songs) "
        f"{overhead:.2f} s; a song's task took {task_s / len(songs):.2f} s on average inside a worker "
        "(its imports paid once per worker).",
    ]
    print("\n".join(lines))


if __name__ == "__main__":
    main()
