"""Benchmark of the longest song Gunbu takes (issue 17): a 20-minute MIDI with 64 dancers.

The song is the built-in demo `long` (3 minutes) played over and over to just under the 20-minute
limit (gunbu.limits.MAX_SONG_S). One ``gunbu generate --dancers 64 --no-audio`` runs in a child
process; its wall and CPU time and its peak memory (the child's maximum resident set) are reported
against the issue's targets: at most 60 s and 2 GB. On a loaded machine the CPU time is the
measure to compare (the table gives the load average).

    .venv/bin/python bench/bench_long.py [--dancers 64] [--minutes 19.8]
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mido

from gunbu.demo import write_demo_song
from gunbu.limits import MAX_SONG_S

NEEDS_S = 300.0  # CPU seconds the run takes on the 2-core machine, with margin
TARGET_S = 60.0
TARGET_GB = 2.0


def long_midi(path: Path, minutes: float) -> float:
    """The demo song repeated, its tempo slowed a little (under 10 %) to last ``minutes``; returns
    the song's length in seconds."""
    with tempfile.TemporaryDirectory() as tmp:
        demo = mido.MidiFile(str(write_demo_song("long", Path(tmp) / "long.mid")))
    one = demo.length
    repeats = max(1, int(minutes * 60 // one))
    slower = minutes * 60 / (repeats * one)
    merged = mido.merge_tracks(demo.tracks)
    for m in merged:
        if m.type == "set_tempo":
            m.tempo = min(int(m.tempo * slower), 0xFFFFFF)
    events: list[mido.Message] = [m for m in merged if m.type != "end_of_track"]
    span = sum(m.time for m in merged)
    out = mido.MidiFile(type=0, ticks_per_beat=demo.ticks_per_beat)
    track = mido.MidiTrack()
    for k in range(repeats):
        used = sum(m.time for m in events)
        for i, m in enumerate(events):
            if k > 0 and m.type == "track_name":
                continue
            track.append(m.copy(time=m.time + (span - used if k > 0 and i == 0 else 0)))
    track.append(mido.MetaMessage("end_of_track", time=0))
    out.tracks.append(track)
    out.save(str(path))
    return float(mido.MidiFile(str(path)).length)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dancers", type=int, default=64)
    ap.add_argument("--minutes", type=float, default=MAX_SONG_S / 60 - 0.3)
    args = ap.parse_args()
    budget = float(os.environ.get("GUNBU_BENCH_BUDGET_S", "0") or 0)
    if 0 < budget < NEEDS_S:  # under make bench's collector, which cannot spare it the time
        print("## Long songs\n")
        print(
            f"_Not run by `make bench` (its share of the budget, {budget:.0f} s, is less than the "
            f"{NEEDS_S:.0f} s it needs): run `.venv/bin/python bench/bench_long.py`._"
        )
        return 0
    with tempfile.TemporaryDirectory(prefix="gunbu-bench-long-") as tmp:
        song = Path(tmp) / "twenty.mid"
        length = long_midi(song, args.minutes)
        cmd = [sys.executable, "-m", "gunbu.cli", "-q", "generate", str(song), "--dancers", str(args.dancers)]
        cmd += ["--no-audio", "--out", str(Path(tmp) / "show")]
        print(f"bench_long: {length / 60:.1f}-minute song, {args.dancers} dancers …", file=sys.stderr)
        load = os.getloadavg()[0]  # on a shared machine the wall time says more about the load
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        run = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        peak_gb = after.ru_maxrss / 2**20  # kB on Linux
        size_mb = sum(f.stat().st_size for f in (Path(tmp) / "show").rglob("*") if f.is_file()) / 2**20
    ok = run.returncode == 0
    print("## Long songs\n")
    print(
        f"`gunbu generate` of a {length / 60:.1f}-minute MIDI (the demo song repeated) with "
        f"{args.dancers} dancers, `--no-audio`, in one child process "
        f"(`.venv/bin/python bench/bench_long.py`).\n"
    )
    print("| measure | value | target |\n|---|---|---|")
    print(f"| exit status | {run.returncode} | 0 |")
    print(f"| wall time | {wall:.1f} s | ≤ {TARGET_S:.0f} s |")
    print(f"| CPU time (user + system, every process of the run) | {cpu:.1f} s | |")
    print(f"| peak memory (largest process's resident set) | {peak_gb:.2f} GB | ≤ {TARGET_GB:.0f} GB |")
    print(f"| output folder | {size_mb:.0f} MB | |")
    print(f"| machine load (1-minute load average at the start, {os.cpu_count()} cores) | {load:.1f} | |")
    if not ok:
        print(f"\nstderr: `{run.stderr.strip()[:300]}`")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
