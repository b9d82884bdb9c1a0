"""Benchmark of the creators' outputs (issue 15): ``gunbu render`` speed at 720p and 1080p, and the
sizes and times of the exports for a 7-dancer show of the built-in 3-minute demo song.

    .venv/bin/python bench/bench_render.py                 # prints the '## Render' section
    .venv/bin/python bench/bench_render.py --seconds 20    # render a longer part of the show
    .venv/bin/python bench/bench_render.py --capture jpeg  # the JPEG + x264 way, for comparison

The show (``gunbu demo --dancers 7``) is generated once into out/bench-render. The render of a part
of it (from the first chorus, where every dancer dances and the beams move) is timed with the CPU
time of every process it starts (Chromium's, SwiftShader's threads in them, ffmpeg), sampled from /proc;
the frame rate is wall-clock and depends on how busy the machine is, the CPU time per frame much less.
Target (issue 15): a 4-minute 720p30 show renders in at most twice the song's length, 15 frames a second.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SHOW_DIR = REPO / "out" / "bench-render"
GUNBU = REPO / ".venv" / "bin" / "gunbu"
TARGET_FPS = 15.0


def log(text: str) -> None:
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


def ensure_show() -> dict:
    """The generation's step times (from --verbose), kept beside the show from its first run."""
    steps = SHOW_DIR.parent / "bench-render-steps.json"
    if (SHOW_DIR / "dancers" / "07.vrma").exists() and steps.exists():
        return json.loads(steps.read_text())
    log("bench_render: generating the 7-dancer demo show into out/bench-render …")
    t0 = time.perf_counter()
    cmd = [str(GUNBU), "--verbose", "demo", "--dancers", "7", "--export", "vrma"]
    cmd += ["--out", str(SHOW_DIR), "--force"]  # VRMA only on request since the exports became options
    res = subprocess.run(cmd, check=True, cwd=REPO, capture_output=True, text=True)
    found = dict(re.findall(r"\] \d+/\d+ (.+?) \(([\d.]+) s\)", res.stderr))
    doc = {"total_s": time.perf_counter() - t0, "steps": {k: float(v) for k, v in found.items()}}
    steps.write_text(json.dumps(doc))
    return doc


def chorus_start_s() -> float:
    show = json.loads((SHOW_DIR / "show.json").read_text())
    sections = show["music"]["sections"]
    return next((s["start_s"] for s in sections if s["label"] == "chorus"), sections[-1]["start_s"])


class DescendantCpu:
    """CPU seconds of this process's descendants (Chromium's processes, ffmpeg, Playwright's driver),
    sampled from /proc twice a second while they run (a process that ends between two samples loses
    at most half a second; /usr/bin/time would miss the browser processes nobody waits for)."""

    def __init__(self) -> None:
        self.seen: dict[int, float] = {}
        self.kind: dict[int, str] = {}
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.tick = os.sysconf("SC_CLK_TCK")

    def _sample(self) -> None:
        parents: dict[int, int] = {}
        cpu: dict[int, float] = {}
        for entry in os.listdir("/proc"):
            if not entry.isdigit():
                continue
            try:
                fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            parents[int(entry)] = int(fields[1])
            cpu[int(entry)] = (int(fields[11]) + int(fields[12])) / self.tick
        me = os.getpid()
        for pid, c in cpu.items():
            p = pid
            while p > 1 and p != me:
                p = parents.get(p, 0)
            if p == me and pid != me:
                self.seen[pid] = max(self.seen.get(pid, 0.0), c)
                if self.kind.get(pid, "other") == "other":  # a zygote's child may not be renamed yet
                    self.kind[pid] = process_kind(pid)

    def _run(self) -> None:
        while not self.stop.wait(0.5):
            self._sample()

    def __enter__(self) -> DescendantCpu:
        self.thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop.set()
        self.thread.join()

    @property
    def seconds(self) -> float:
        return sum(self.seen.values())

    def by_kind(self) -> dict[str, float]:
        out: dict[str, float] = {}
        for pid, c in self.seen.items():
            out[self.kind.get(pid, "other")] = out.get(self.kind.get(pid, "other"), 0.0) + c
        return out


def process_kind(pid: int) -> str:
    """Chromium's process type (gpu-process: SwiftShader's drawing; renderer: the page and its
    encoder), ffmpeg, or other (the browser process, Playwright's driver)."""
    try:
        # Chromium rewrites its command line as one string: look for the switch anywhere in it.
        line = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return "other"
    found = re.search(r"--type=([\w-]+)", line)
    if found and found.group(1) in ("gpu-process", "renderer"):
        return found.group(1)
    args = line.split()
    return "ffmpeg" if args and Path(args[0]).name == "ffmpeg" else "other"


def timed_render(size: tuple[int, int], start_s: float, seconds: float, capture: str) -> dict:
    """Render a part of the show; wall time, and CPU time of this process and its descendants."""
    sys.path.insert(0, str(REPO / "src"))
    from gunbu.export.video import RenderOptions, render_video

    opts = RenderOptions(size=size, start_s=start_s, length_s=seconds, capture=capture)
    # This thread's CPU only: the /proc sampler's own thread is the benchmark, not the render.
    t0, own0 = time.perf_counter(), time.thread_time()
    with DescendantCpu() as children, contextlib.redirect_stdout(sys.stderr):
        render_video(SHOW_DIR, SHOW_DIR / "bench.mp4", opts)
    wall = time.perf_counter() - t0
    own = time.thread_time() - own0
    cpu = children.seconds + own
    frames = int(seconds * 30)
    kinds = children.by_kind()
    kinds["other"] = kinds.get("other", 0.0) + own
    return {"wall_s": wall, "cpu_s": cpu, "frames": frames, "fps": frames / wall, "kinds": kinds}


def export_sizes() -> list[tuple[str, str]]:
    def mb(paths: list[Path]) -> str:
        return f"{sum(p.stat().st_size for p in paths) / 1e6:.1f} MB"

    d = SHOW_DIR / "dancers"
    return [
        ("scene.glb", mb([SHOW_DIR / "scene.glb"])),
        ("show.html", mb([SHOW_DIR / "show.html"])),
        ("dancers/*.bvh (7)", mb(sorted(d.glob("*.bvh")))),
        ("dancers/*.vrma (7)", mb(sorted(d.glob("*.vrma")))),
    ]


def main() -> int:
    sys.path.insert(0, str(REPO / "src"))
    from gunbu.errors import GunbuError

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=8.0, help="seconds of video rendered per size")
    ap.add_argument(
        "--capture", choices=("h264", "jpeg"), default="h264",
        help="h264: encoded in the page (the default of gunbu render); jpeg: JPEG frames for x264",
    )  # fmt: skip
    args = ap.parse_args()
    print("## Render\n")
    try:
        generated = ensure_show()
        start = chorus_start_s()
        load0 = os.getloadavg()[0]
        # Each size twice, 1 s and --seconds: the difference is the steady rate, without the start
        # of the browser and the loading of the show (a few seconds of CPU either way).
        runs = {
            size: (
                timed_render(size, start, 1.0, args.capture),
                timed_render(size, start, args.seconds, args.capture),
            )
            for size in ((1280, 720), (1920, 1080))
        }
        load1 = os.getloadavg()[0]
    except (subprocess.CalledProcessError, subprocess.TimeoutExpired, FileNotFoundError, GunbuError) as e:
        print(f"_Not measured: {e}_")
        return 0
    duration = json.loads((SHOW_DIR / "show.json").read_text())["duration_s"]
    print(
        f"Command: `.venv/bin/python bench/bench_render.py --seconds {args.seconds:g} --capture "
        f"{args.capture}`. Show: built-in demo song `long` ({duration:.0f} s), 7 dancers, 10 spots; "
        f"{args.seconds:g} s of video from the first chorus at 30 fps, H.264 "
        f"({'encoded in the page' if args.capture == 'h264' else 'JPEG frames, x264'}) + AAC; {os.cpu_count()} cores, 1-minute load average {load0:.1f} at the "
        f"start and {load1:.1f} at the end (other jobs share the machine).\n"
    )
    print(
        "| size | frames/s, wall (steady) | CPU ms per frame (steady) | of which GPU process / page / "
        "ffmpeg / other | frames/s on one free core | start-up, wall / CPU | 4-min 720p30 projected "
        "(wall) | target |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---|")
    for (w, h), (short, long) in runs.items():
        frames = long["frames"] - short["frames"]
        wall = (long["wall_s"] - short["wall_s"]) / frames
        cpu = (long["cpu_s"] - short["cpu_s"]) / frames
        parts = " / ".join(
            f"{1000 * (long['kinds'].get(k, 0.0) - short['kinds'].get(k, 0.0)) / frames:.0f}"
            for k in ("gpu-process", "renderer", "ffmpeg", "other")
        )
        start_wall, start_cpu = short["wall_s"] - 30 * wall, short["cpu_s"] - 30 * cpu
        projected = start_wall + 240 * 30 * wall
        target = f"≤ 480 s: {'met' if projected <= 480 else 'not met'}" if h == 720 else ""
        print(
            f"| {w}×{h} | {1 / wall:.1f} | {1000 * cpu:.0f} | {parts} | {1 / cpu:.1f} | "
            f"{start_wall:.0f} s / {start_cpu:.0f} s | {projected:.0f} s | {target} |"
        )
    export_s = next((v for k, v in generated["steps"].items() if "wrote scene.glb" in k), float("nan"))
    print(
        f"\nExports of this show: the whole generation took {generated['total_s']:.0f} s, of which "
        f"{export_s:.1f} s wrote scene.glb and the 7 dancers' BVH and VRMA files (`--verbose` step times).\n"
    )
    print("| file | size |")
    print("|---|---:|")
    for name, size in export_sizes():
        print(f"| {name} | {size} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
