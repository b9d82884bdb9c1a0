"""Benchmark of the show and export stages (issue 8): a 4-minute song with 7 dancers.

    .venv/bin/python bench/bench_show.py            # prints the '## Show' section of docs/BENCHMARKS.md
    .venv/bin/python bench/bench_show.py --no-audio # skip the (slow) FluidSynth + MP3 step
    .venv/bin/python bench/bench_show.py --write    # also replace the '## Show' section of docs/BENCHMARKS.md

Targets: ``generate`` without audio under 3 s; the whole output folder under 40 MB; scene.glb with
0 errors from the Khronos glTF validator; the rendered audio at most 6 MB for 4 minutes. The song is
RWC-MDB-P-2001 No. 4 (244 s) from ../shared/data when present, else the built-in 3-minute demo.

Each step is timed in wall-clock seconds and in this process's CPU seconds: the machine is shared by
several jobs, so the CPU time is the steadier figure. Progress goes to stderr, the section to stdout.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime as dt
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))

RWC_SONG = REPO.parent / "shared" / "data" / "music" / "rwc_pop_dev" / "midi" / "RWC_P004.mid"
N_DANCERS = 7
TARGET_S = 3.0
TARGET_MB = 40.0
AUDIO_TARGET_MB_PER_4_MIN = 6.0
VALIDATOR = REPO / "tools" / "gltf-validate"
# Used only when the viewer has not been built: the same placeholders, no player.
STAND_IN_TEMPLATE = (
    '<script id="gunbu-show" type="application/json">__GUNBU_SHOW_JSON__</script>'
    '<script id="gunbu-glb" type="text/plain">__GUNBU_GLB_BASE64__</script>'
    '<script id="gunbu-audio" type="text/plain" data-mime="__GUNBU_AUDIO_MIME__">'
    "__GUNBU_AUDIO_BASE64__</script>"
)


# The collector's time budget for this script (make bench), 0 when run alone; FluidSynth + MP3 needs about a minute.
BUDGET_S = float(os.environ.get("GUNBU_BENCH_BUDGET_S", "0") or 0)
AUDIO_NEED_S = 90.0
REPEATS = 3
_T0 = time.perf_counter()


def time_left() -> float:
    return float("inf") if BUDGET_S <= 0 else BUDGET_S - (time.perf_counter() - _T0)


def log(text: str) -> None:
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


class Timer:
    def __init__(self) -> None:
        self.rows: list[tuple[str, float, float]] = []

    def __call__(self, name: str, code: str, fn, *args, **kw):  # noqa: ANN001, ANN204
        w0, c0 = time.perf_counter(), time.process_time()
        out = fn(*args, **kw)
        self.rows.append((name, code, time.perf_counter() - w0, time.process_time() - c0))
        log(f"  {name}: {self.rows[-1][2]:.2f} s")
        return out


def song_path(tmp: Path) -> tuple[Path, str]:
    if RWC_SONG.is_file():
        return RWC_SONG, "RWC-MDB-P-2001 No. 4 (`RWC_P004.mid`)"
    from gunbu.demo import write_demo_song

    return write_demo_song("long", tmp / "long.mid"), "built-in demo `long` (../shared/data absent)"


def folder_mb(folder: Path) -> tuple[float, dict[str, float]]:
    sizes: dict[str, float] = {}
    for p in sorted(folder.rglob("*")):
        if p.is_file():
            key = "dancers/*.bvh" if p.parent.name == "dancers" else p.name
            sizes[key] = sizes.get(key, 0.0) + p.stat().st_size / 1e6
    return sum(sizes.values()), sizes


def validate(glb: Path) -> str:
    if not (VALIDATOR / "node_modules" / "gltf-validator").is_dir() or shutil.which("node") is None:
        return "not run (cd tools/gltf-validate && npm ci)"
    res = subprocess.run(
        ["node", str(VALIDATOR / "validate.mjs"), str(glb)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    issues = json.loads(res.stdout)["issues"]
    return f"{issues['numErrors']} errors, {issues['numWarnings']} warnings"


def run_steps(song: Path, folder: Path, timer: Timer) -> dict:
    """The steps of gunbu.build.build_show, each timed (audio rendering off)."""
    from gunbu.choreo import plan as make_plan
    from gunbu.export import write_dancer_bvh, write_formation_sheet, write_glb, write_viewer
    from gunbu.export.viewer import viewer_template
    from gunbu.motion import Library
    from gunbu.music import analyze
    from gunbu.show import bake, build_document, write_show_json
    from gunbu.stage import Stage

    music = timer("analyse the MIDI", "gunbu.music", analyze, song)
    library = timer("load the move library", "gunbu.motion", Library.vocabulary)
    plan = timer(
        "plan (moves, formations, transitions)",
        "gunbu.choreo",
        make_plan,
        music,
        N_DANCERS,
        library,
        Stage(),
        0,
    )
    baked = timer(
        "bake (every dancer, every frame)", "gunbu.show.bake (+ gunbu.motion.travel)", bake, plan, library, 30
    )
    lights, note = [], ""
    try:
        from gunbu.lighting import design_lights, export_cues

        lights = timer("design the lights", "gunbu.lighting", design_lights, plan, baked.energy_per_count, 0)
    except ImportError as e:
        note = f"gunbu.lighting not importable ({e}); scene without spots"
        export_cues = None
    timer("write scene.glb", "gunbu.export.glb", write_glb, baked, plan, lights, folder / "scene.glb")
    (folder / "dancers").mkdir()

    def bvhs() -> None:
        for k in range(plan.n_dancers):
            write_dancer_bvh(baked, k, folder / "dancers" / f"{k + 1:02d}.bvh")

    timer("write dancers/*.bvh", "gunbu.motion.bvh.write_bvh", bvhs)
    timer(
        "write formations.pdf + .png",
        "gunbu.export.sheet",
        write_formation_sheet,
        plan,
        folder / "formations.pdf",
        folder / "formations.png",
    )
    files = {"scene": "scene.glb", "dancers": "dancers/", "formations": "formations.pdf"}
    if lights and export_cues is not None:
        files["lights"] = timer("write the cue list", "gunbu.lighting", export_cues, lights, folder).name
    doc = timer("build show.json", "gunbu.show.document", build_document, plan, baked, lights, files)
    timer("write show.json", "gunbu.show.document", write_show_json, doc, folder / "show.json")
    try:
        template, built = viewer_template(), True
    except Exception:  # noqa: BLE001 - the viewer may not be built on this machine
        template, built = STAND_IN_TEMPLATE, False
    timer(
        "write show.html",
        "gunbu.export.viewer",
        write_viewer,
        folder / "show.json",
        folder / "scene.glb",
        None,
        folder / "show.html",
        template=template,
    )
    return {"music": music, "plan": plan, "baked": baked, "note": note, "viewer_built": built}


def time_generate(song: Path, tmp: Path) -> tuple[float, float, float]:
    """``gunbu generate SONG --dancers 7`` with the synthesiser off, end to end (a fresh process's view
    would add the imports; this one has them loaded): wall s, CPU s, folder MB."""
    from gunbu.pipeline import ShowOptions, generate

    out = tmp / "generated"
    w0, c0 = time.perf_counter(), time.process_time()
    with contextlib.redirect_stdout(sys.stderr):  # generate prints the show's path; stdout is the section
        generate(song, out, ShowOptions(dancers=N_DANCERS, render_audio=False))
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    return wall, cpu, folder_mb(out)[0]


def time_cli(song: Path, tmp: Path) -> tuple[float, float] | None:
    """``python -m gunbu generate SONG --dancers 7 --no-audio`` in a fresh process: wall s and CPU s
    (user + system of the child, so the imports of numpy, scipy, matplotlib... are included)."""
    import resource

    env = dict(os.environ)
    env["PYTHONPATH"] = str(REPO / "src") + os.pathsep + env.get("PYTHONPATH", "")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    w0 = time.perf_counter()
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "gunbu",
            "generate",
            str(song),
            "--dancers",
            str(N_DANCERS),
            "--no-audio",
            "--out",
            str(tmp / "cli"),
            "--force",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        check=False,
    )
    wall = time.perf_counter() - w0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if res.returncode != 0:
        log(f"gunbu generate failed: {res.stderr.strip()[-300:]}")
        return None
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def write_section(path: Path, section: str) -> None:
    """Replace (or append) the '## Show' section of docs/BENCHMARKS.md, leaving the other sections alone."""
    text = path.read_text(encoding="utf-8") if path.is_file() else "# Benchmarks\n"
    lines = text.splitlines()
    start = next((i for i, line in enumerate(lines) if line.strip() == "## Show"), None)
    if start is None:
        new = text.rstrip("\n") + "\n\n" + section.rstrip("\n") + "\n"
    else:
        end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("## ")), len(lines))
        tail = [""] + lines[end:] if end < len(lines) else []
        new = "\n".join(lines[:start] + section.rstrip("\n").splitlines() + tail).rstrip("\n") + "\n"
    path.write_text(new, encoding="utf-8")


def audio_row(song: Path, tmp: Path, duration_s: float) -> str:
    from gunbu.export import render_audio

    w0 = time.perf_counter()
    out = render_audio(song, tmp, progress=type("P", (), {"info": lambda self, t: log(t)})())
    wall = time.perf_counter() - w0
    if out is None:
        return "| audio (FluidSynth + MP3) | not rendered (no synthesiser or SoundFont) | | |"
    mb = out.stat().st_size / 1e6
    per4 = mb * 240.0 / duration_s
    ok = "met" if per4 <= AUDIO_TARGET_MB_PER_4_MIN else "**missed**"
    return f"| audio.mp3 (FluidSynth + MP3, not part of the 3 s) | {wall:.1f} s | {mb:.2f} MB = {per4:.2f} MB per 4 min | ≤ 6 MB per 4 min: {ok} |"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-audio", action="store_true", help="skip rendering the audio")
    ap.add_argument("--write", action="store_true", help="also write the section into docs/BENCHMARKS.md")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="gunbu-bench-show-") as tmp_s:
        tmp = Path(tmp_s)
        song, song_name = song_path(tmp)
        folder = tmp / "show"
        folder.mkdir()
        timer = Timer()
        log(f"bench_show: {song_name}, {N_DANCERS} dancers")
        res = run_steps(song, folder, timer)
        first_wall, first_cpu = sum(r[2] for r in timer.rows), sum(r[3] for r in timer.rows)
        # The shared machine makes single timings swing by 15 %: repeat the steps and keep each step's
        # best (the first run, with its one-time costs such as font loading, is reported beside it).
        runs = 1
        while runs < REPEATS and time_left() > 4.0 * first_wall + 30.0:
            from gunbu.motion.library import _aist, _builtin, _vocabulary

            for cache in (_builtin, _aist, _vocabulary):
                cache.cache_clear()  # read the move library from its files again, as a new process would
            again = Timer()
            extra = tmp / f"again{runs}"
            extra.mkdir()
            run_steps(song, extra, again)
            shutil.rmtree(extra, ignore_errors=True)
            timer.rows = [
                (n, c, min(w, w2), min(u, u2))
                for (n, c, w, u), (_n, _c, w2, u2) in zip(timer.rows, again.rows, strict=True)
            ]
            runs += 1
        wall = sum(r[2] for r in timer.rows)
        cpu = sum(r[3] for r in timer.rows)
        bvh_wall, bvh_cpu = next((r[2], r[3]) for r in timer.rows if r[0] == "write dancers/*.bvh")
        total_mb, sizes = folder_mb(folder)
        check = validate(folder / "scene.glb")
        gen = cli = None
        skipped: list[str] = []
        # Under make bench's time budget the optional runs are left out rather than the whole section lost.
        if time_left() > 2.0 * wall + 10.0:
            try:
                gen = time_generate(song, tmp)
            except Exception as e:  # noqa: BLE001 - report, do not fail the benchmark
                log(f"generate failed: {e.__class__.__name__}: {e}")
        else:
            skipped.append("the in-process `generate` run")
        if time_left() > 3.0 * wall + 15.0:
            cli = time_cli(song, tmp)
        else:
            skipped.append("the fresh-process `gunbu generate` run")
        music, baked = res["music"], res["baked"]
        audio = ""
        if not args.no_audio and time_left() > AUDIO_NEED_S:
            audio = audio_row(song, tmp, music.duration_s)
        elif not args.no_audio:
            skipped.append("the audio rendering (see the Audio section)")

    lines = [
        "## Show",
        "",
        "Show and export (issue 8): baking, scene.glb, BVH, formation sheets, show.html, audio.",
        "",
        f"`.venv/bin/python bench/bench_show.py` — {dt.datetime.now(dt.UTC):%Y-%m-%d %H:%M} UTC, "
        f"{os.cpu_count()}-core machine shared with other jobs (wall time varies with the load; CPU time "
        "is this process's own).",
        "",
        f"Song: {song_name}, {music.duration_s:.0f} s, {music.tempo_bpm:.1f} BPM; {N_DANCERS} dancers, "
        f"{baked.n_frames} frames at {baked.fps} fps; {len(res['plan'].formations)} formations, "
        f"{len(res['plan'].transitions)} transitions.",
        "",
        (
            f"Each step's best of {runs} runs in this process (the first run: {first_wall:.2f} s wall, "
            f"{first_cpu:.2f} s CPU)."
            if runs > 1
            else "One run of the steps (no time for repeats)."
        ),
        "",
        "| step | code | wall (s) | CPU (s) |",
        "|---|---|---:|---:|",
    ]
    lines += [f"| {name} | `{code}` | {w:.2f} | {c:.2f} |" for name, code, w, c in timer.rows]
    # Judged on CPU time: on the shared machine the wall time mostly measures the other jobs.
    ok_t = "met" if cpu < TARGET_S else "**missed**"
    ok_mb = "met" if total_mb < TARGET_MB else "**missed**"
    lines += [
        f"| **generate without audio** | | **{wall:.2f}** | **{cpu:.2f}** |",
        "",
        "| number | measured | target |",
        "|---|---|---|",
        f"| generate without audio, the steps above (wall / CPU) | {wall:.2f} s / {cpu:.2f} s | < {TARGET_S:.0f} s CPU: {ok_t} |",
        f"| output folder | {total_mb:.1f} MB | < {TARGET_MB:.0f} MB: {ok_mb} |",
        (
            f"| `pipeline.generate` in this process, imports loaded (wall / CPU; folder) | {gen[0]:.2f} s / {gen[1]:.2f} s; "
            f"{gen[2]:.1f} MB | < {TARGET_S:.0f} s CPU: {'met' if gen[1] < TARGET_S else '**missed**'} |"
            if gen
            else "| `pipeline.generate` in this process | not measured (failed, see stderr, or left out) | |"
        ),
        (
            f"| `python -m gunbu generate --no-audio` in a fresh process (wall / CPU, imports included) | "
            f"{cli[0]:.2f} s / {cli[1]:.2f} s | < {TARGET_S:.0f} s CPU: {'met' if cli[1] < TARGET_S else '**missed**'} |"
            if cli
            else "| `python -m gunbu generate` in a fresh process | not measured (failed, see stderr, or left out) | |"
        ),
        f"| scene.glb, Khronos glTF validator | {check} | 0 errors |",
        f"| the same without dancers/*.bvh (their writer is the largest share of both) | "
        f"{wall - bvh_wall:.2f} s / {cpu - bvh_cpu:.2f} s CPU; {total_mb - sizes.get('dancers/*.bvh', 0.0):.1f} MB | |",
    ]
    if audio:
        lines.append(audio)
    lines += ["", "| file | MB |", "|---|---:|"]
    lines += [f"| {name} | {mb:.2f} |" for name, mb in sorted(sizes.items(), key=lambda kv: -kv[1])]
    notes = []
    if res["note"]:
        notes.append(res["note"])
    if not res["viewer_built"]:
        notes.append(
            "the viewer is not built: show.html used a stand-in template (the real one adds the player, "
            "about 1 MB)"
        )
    if skipped:
        notes.append("left out to stay within the time budget of `make bench`: " + ", ".join(skipped))
    if notes:
        lines += [""] + [f"Note: {n}." for n in notes]
    text = "\n".join(lines)
    print(text)
    if args.write:
        write_section(REPO / "docs" / "BENCHMARKS.md", text)
        log("bench_show: wrote the '## Show' section of docs/BENCHMARKS.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
