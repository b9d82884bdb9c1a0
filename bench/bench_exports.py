"""Benchmark of the creators' exports (issue 15): MMD motion and camera, VRM Animation, the QLC+
workspace and the scene's cameras, for a 4-minute song with 7 dancers.

    .venv/bin/python bench/bench_exports.py     # prints the '## Exports' section of docs/BENCHMARKS.md

For each export: its size and the time to write it (wall-clock and this process's CPU seconds; the
machine is shared, CPU time is the steadier figure). For the VMD files also the share of frames
keyed and, when pypmxvmd is installed, the largest distance of hips, wrists and ankles on the
standard-proportion test model from the BVH (tests/export/mmd_model.py; target 2 cm). The song is
RWC-MDB-P-2001 No. 4 (244 s) from ../shared/data when present, else the built-in demo ``long``.
Progress goes to stderr, the section to stdout.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))
sys.path.insert(0, str(REPO / "tests" / "export"))

RWC_SONG = REPO.parent / "shared" / "data" / "music" / "rwc_pop_dev" / "midi" / "RWC_P004.mid"
N_DANCERS = 7
TARGET_CM = 2.0


def log(text: str) -> None:
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


def timed(fn, *args):  # noqa: ANN001, ANN201
    w0, c0 = time.perf_counter(), time.process_time()
    out = fn(*args)
    return out, time.perf_counter() - w0, time.process_time() - c0


def round_trip_cm(baked, folder: Path, n_dancers: int) -> str:  # noqa: ANN001
    """Largest distance (cm) of hips, wrists and ankles posed from the first ``n_dancers`` VMD files
    from the baked joints."""
    try:
        import mmd_model
    except ImportError:
        return "not measured (pip install pypmxvmd)"
    from gunbu.motion import SKELETON

    pairs = {"下半身": "hips", "左手首": "leftHand", "右手首": "rightHand", "左足首": "leftFoot"}
    pairs |= {"右足首": "rightFoot", "左足ＩＫ": "leftFoot", "右足ＩＫ": "rightFoot"}
    worst = 0.0
    for k in range(n_dancers):
        got = mmd_model.pose(folder / f"{k + 1:02d}.vmd", baked.n_frames)
        want = SKELETON.fk(baked.root_pos[k], baked.rotations[k])
        for bone, joint in pairs.items():
            worst = max(
                worst, float(np.linalg.norm(got[bone] - want[:, SKELETON.index(joint)], axis=1).max())
            )
    some = "" if n_dancers == baked.n_dancers else f" ({n_dancers} of the {baked.n_dancers} dancers)"
    return f"{worst * 100:.2f} cm{some} (target ≤ {TARGET_CM:g} cm)"


def planned_show(tmp: Path):  # noqa: ANN201
    """The benchmark song planned for 7 dancers, baked at 30 fps, with its lights."""
    from gunbu.choreo import plan as make_plan
    from gunbu.lighting import design_lights
    from gunbu.motion import Library
    from gunbu.music import analyze
    from gunbu.show import bake
    from gunbu.stage import Stage

    if RWC_SONG.is_file():
        song, which = RWC_SONG, "RWC-MDB-P-2001 No. 4 (`RWC_P004.mid`)"
    else:
        from gunbu.demo import write_demo_song

        song, which = (
            write_demo_song("long", tmp / "long.mid"),
            "built-in demo `long` (../shared/data absent)",
        )
    log(f"planning {song.name} for {N_DANCERS} dancers …")
    library = Library.load_builtin()
    music = analyze(song)
    plan = make_plan(music, N_DANCERS, library, Stage(), 0)
    baked = bake(plan, library, fps=30)
    return which, music, plan, baked, design_lights(plan, baked.energy_per_count, 0)


def main() -> int:
    from gunbu.export import write_dancer_bvh, write_glb
    from gunbu.export.glb import build_gltf
    from gunbu.export.vmd import MMD_BONES, write_camera_vmd, write_dancer_vmd
    from gunbu.export.vrma import write_vrma
    from gunbu.lighting import export_cues
    from gunbu.lighting.qxw import export_qxw

    with tempfile.TemporaryDirectory(prefix="gunbu-bench-exports-") as tmp_name:
        tmp = Path(tmp_name)
        which, music, plan, baked, lights = planned_show(tmp)
        (tmp / "dancers").mkdir()
        rows = []

        def vmds() -> None:
            for k in range(N_DANCERS):
                write_dancer_vmd(baked, k, tmp / "dancers" / f"{k + 1:02d}.vmd")

        def vrmas() -> None:
            for k in range(N_DANCERS):
                write_vrma(baked, k, tmp / "dancers" / f"{k + 1:02d}.vrma")

        def bvhs() -> None:
            for k in range(N_DANCERS):
                write_dancer_bvh(baked, k, tmp / "dancers" / f"{k + 1:02d}.bvh")

        log("writing the exports …")
        for name, fn in (
            ("dancers/*.vmd (7 dancers)", vmds),
            ("dancers/*.vrma (7 dancers)", vrmas),
            ("camera.vmd", lambda: write_camera_vmd(baked, tmp / "camera.vmd")),
            ("lights.csv", lambda: export_cues(lights, tmp)),
            ("lights.qxw", lambda: export_qxw(lights, tmp, music.duration_s)),
            ("scene.glb (with its cameras)", lambda: write_glb(baked, plan, lights, tmp / "scene.glb")),
            ("dancers/*.bvh (for comparison)", bvhs),
        ):
            _, wall, cpu = timed(fn)
            rows.append((name, wall, cpu))
            log(f"  {name}: {wall:.2f} s")
        vmd_sizes = [p.stat().st_size / 1e6 for p in sorted((tmp / "dancers").glob("*.vmd"))]
        vrma_sizes = [p.stat().st_size / 1e6 for p in sorted((tmp / "dancers").glob("*.vrma"))]
        bvh_mb = sum(p.stat().st_size for p in (tmp / "dancers").glob("*.bvh")) / 1e6
        # a dancer's VMD: 54 header bytes, 111 per key, four empty 4-byte counts
        keys = sum((p.stat().st_size - 70) // 111 for p in (tmp / "dancers").glob("*.vmd"))
        keyed = keys / (len(MMD_BONES) * baked.n_frames * N_DANCERS)
        gltf, _ = build_gltf(baked, plan, lights)
        n_cams = len(gltf.cameras)
        log("posing the VMD files on the test model …")
        # posing takes ~5 s a dancer: within make bench's budget two dancers are posed, alone all
        budgeted = float(os.environ.get("GUNBU_BENCH_BUDGET_S", 0) or 0) > 0
        error = round_trip_cm(baked, tmp / "dancers", min(2, N_DANCERS) if budgeted else N_DANCERS)
        size = {
            "dancers/*.vmd (7 dancers)": f"{sum(vmd_sizes):.1f} MB ({min(vmd_sizes):.2f}–{max(vmd_sizes):.2f} MB each)",
            "dancers/*.vrma (7 dancers)": f"{sum(vrma_sizes):.1f} MB ({min(vrma_sizes):.2f}–{max(vrma_sizes):.2f} MB each)",
            "camera.vmd": f"{(tmp / 'camera.vmd').stat().st_size / 1e3:.1f} kB",
            "lights.csv": f"{(tmp / 'lights.csv').stat().st_size / 1e3:.0f} kB",
            "lights.qxw": f"{(tmp / 'lights.qxw').stat().st_size / 1e3:.0f} kB",
            "scene.glb (with its cameras)": f"{(tmp / 'scene.glb').stat().st_size / 1e6:.1f} MB, {n_cams} cameras",
            "dancers/*.bvh (for comparison)": f"{bvh_mb:.1f} MB",
        }
        print("## Exports\n")
        print(
            f"Song: {which}, {music.duration_s:.0f} s, {N_DANCERS} dancers, {baked.n_frames} frames at 30 fps."
        )
        print("`.venv/bin/python bench/bench_exports.py`; times on a shared machine (CPU s is steadier).\n")
        print("| export | size | wall s | CPU s |")
        print("|---|---|---|---|")
        for name, wall, cpu in rows:
            print(f"| {name} | {size[name]} | {wall:.2f} | {cpu:.2f} |")
        print(
            f"\nVMD keys: {keys} for {len(MMD_BONES)} bones, {keyed:.0%} of the frames keyed "
            f"(one key per bone per frame would be {len(MMD_BONES) * baked.n_frames * 111 / 1e6:.1f} MB a dancer)."
        )
        print(
            f"VMD round trip, hips/wrists/ankles on the standard-proportion model vs the baked show: {error}."
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
