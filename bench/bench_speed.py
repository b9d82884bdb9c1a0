"""Speed benchmark (issue 16): a fresh `gunbu generate` as a user runs it, and where its time goes.

    .venv/bin/python bench/bench_speed.py            # 4-minute RWC song, 7 dancers: 5 runs + 1 with sound
    .venv/bin/python bench/bench_speed.py --runs 3 --no-sound

1. Fresh processes: `gunbu generate SONG --dancers 7 --no-audio`, median of the runs: wall seconds and
   CPU seconds of the command and every process it started (the formation sheet's), peak memory
   (targets 1.5 s wall, 2 s CPU, 600 MB).
2. Per step, in one process: CPU seconds of the imports (`python -X importtime` of gunbu.build) and of
   each stage of gunbu.build.build_show, so the fresh-process figure can be read; and the CPU of the
   formation sheet's second process alone (it runs beside the bake).
   The sources are byte-compiled first, as a wheel's installation does (a checkout run with
   PYTHONDONTWRITEBYTECODE=1 compiles every module again in every process).
3. With sound: one fresh `gunbu generate SONG --dancers 7` (FluidSynth on one thread and
   LAME at quality 7, in a second process started before the stages load): wall seconds (target 8 s),
   CPU of every process (FluidSynth's too) and the MP3's size; the song's kept render is removed
   first, and a second run shows a show of a song rendered before (its sound copied from the cache).

The song is RWC-MDB-P-2001 No. 4 (241 s) from ../shared/data when present, else the built-in demo.
The machine may be shared: CPU seconds are the steadier figure; the load average is printed.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))
RWC_SONG = REPO.parent / "shared" / "data" / "music" / "rwc_pop_dev" / "midi" / "RWC_P004.mid"
GUNBU = [sys.executable, "-m", "gunbu.cli", "-q"]
DANCERS = 7
TARGET_WALL_S, TARGET_CPU_S, TARGET_MB, TARGET_SOUND_S = 1.5, 2.0, 600.0, 8.0


def log(text: str) -> None:
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


def fresh_run(cmd: list[str]) -> tuple[float, float, float]:
    """(wall s, CPU s of the command and its children, peak RSS MB of the largest) of one command."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, after.ru_maxrss / 1024


def compile_sources() -> None:
    """Byte-compile src/gunbu as an installed wheel is (pip compiles it on install). A checkout run
    with PYTHONDONTWRITEBYTECODE=1 has no caches there and every fresh process compiled every module
    it loaded again: about 0.3 s of CPU in the show's process, more over the sheet's and the sound's."""
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(REPO / "src" / "gunbu")], check=True,
                   stdout=subprocess.DEVNULL)  # fmt: skip


def import_cpu_s() -> float:
    code = "import time; c=time.process_time(); import gunbu.build; print(time.process_time()-c)"
    res = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return float(res.stdout.strip())


def sheet_process_cpu_s(song: Path, folder: Path) -> float:
    """CPU seconds of the formation sheet's second process alone (a fresh process, as generate spawns
    it: gunbu.export.sheet_file with the pickled plan)."""
    import pickle

    from gunbu.choreo import plan
    from gunbu.motion import Library
    from gunbu.music import analyze
    from gunbu.stage import Stage

    the_plan = plan(analyze(song), DANCERS, Library.vocabulary(), Stage(), 0)
    folder.mkdir(parents=True, exist_ok=True)
    plan_file = folder / "plan.pickle"
    plan_file.write_bytes(pickle.dumps(the_plan, protocol=pickle.HIGHEST_PROTOCOL))
    code = (
        "from gunbu.export.sheet_file import draw_sheet_file\n"
        f"draw_sheet_file({str(plan_file)!r}, {str(folder / 'f.pdf')!r}, {str(folder / 'f.png')!r})"
    )
    return fresh_run([sys.executable, "-c", code])[1]


def step_times(song: Path, folder: Path) -> list[tuple[str, float]]:
    """CPU seconds of each stage of build_show, in this process (imports excluded)."""
    import gunbu.build as build
    from gunbu.options import ShowOptions
    from gunbu.progress import Progress

    rows: list[tuple[str, float]] = []

    class Timed(Progress):
        def __init__(self) -> None:
            super().__init__(quiet=True)
            self.c = time.process_time()

        def step(self, what: str) -> None:
            now = time.process_time()
            rows.append((what.split(":")[0], now - self.c))
            self.c = now

    folder.mkdir(parents=True, exist_ok=True)
    build.build_show(song, folder, ShowOptions(dancers=DANCERS, no_audio=True), Timed())
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--no-sound", action="store_true", help="skip the run with sound")
    args = ap.parse_args()
    compile_sources()
    with tempfile.TemporaryDirectory(prefix="gunbu-bench-speed-") as tmp:
        if RWC_SONG.is_file():
            song, name = RWC_SONG, "RWC-MDB-P-2001 No. 4 (`RWC_P004.mid`, 241 s)"
        else:
            from gunbu.demo import write_demo_song

            song, name = write_demo_song("long", Path(tmp) / "long.mid"), "the built-in demo `long`"
        cmd = GUNBU + ["generate", str(song), "--dancers", str(DANCERS), "--force"]
        runs = []
        for i in range(args.runs):
            runs.append(fresh_run(cmd + ["--no-audio", "--out", str(Path(tmp) / "quiet")]))
            log(f"  fresh run {i + 1}: {runs[-1][0]:.2f} s wall, {runs[-1][1]:.2f} s CPU")
        wall = statistics.median(r[0] for r in runs)
        cpu = statistics.median(r[1] for r in runs)
        peak = max(r[2] for r in runs)
        imports = import_cpu_s()
        steps = step_times(song, Path(tmp) / "steps")
        sheet_cpu = sheet_process_cpu_s(song, Path(tmp) / "sheet")
        sound = again = None
        if not args.no_sound:
            from gunbu.export.audio import kept_render

            kept = kept_render(song)
            if kept is not None:  # the first show of the song renders it; the next copies it
                kept.unlink(missing_ok=True)
            sound = fresh_run(cmd + ["--out", str(Path(tmp) / "sound")])
            mp3 = Path(tmp) / "sound" / "audio.mp3"
            sound_mb = mp3.stat().st_size / 1e6 if mp3.exists() else 0.0
            again = fresh_run(cmd + ["--out", str(Path(tmp) / "sound")])
    load = os.getloadavg()[0]
    lines = [
        "## Speed",
        "",
        f"Command: `.venv/bin/python bench/bench_speed.py` — {name}, {DANCERS} dancers, fresh processes "
        f"(`python -m gunbu.cli generate`), median of {args.runs}; load average {load:.1f} on "
        f"{os.cpu_count()} cores when it finished.",
        "",
        "| measure | value | target |",
        "|---|---|---|",
        f"| `generate --no-audio`, wall | {wall:.2f} s | ≤ {TARGET_WALL_S} s |",
        f"| `generate --no-audio`, CPU (all processes) | {cpu:.2f} s | ≤ {TARGET_CPU_S} s |",
        f"| peak memory (largest process) | {peak:.0f} MB | ≤ {TARGET_MB:.0f} MB |",
    ]
    if sound is not None:
        lines.append(
            f"| `generate` with sound, wall (CPU {sound[1]:.1f} s) | {sound[0]:.2f} s, "
            f"audio.mp3 {sound_mb:.2f} MB | ≤ {TARGET_SOUND_S} s |"
        )
    if again is not None:
        lines.append(
            f"| the same again, the sound copied from the cache folder, wall (CPU {again[1]:.1f} s) "
            f"| {again[0]:.2f} s | ≤ {TARGET_SOUND_S} s |"
        )
    lines += ["", "CPU seconds per step, in one process:", "", "| step | CPU s |", "|---|---|"]
    lines.append(f"| imports (`import gunbu.build`, fresh process) | {imports:.2f} |")
    lines += [f"| {what} | {s:.2f} |" for what, s in steps]
    lines.append(
        f"| formation sheet, its second process (fresh, in parallel with the bake) | {sheet_cpu:.2f} |"
    )
    print("\n".join(lines))


if __name__ == "__main__":
    main()
