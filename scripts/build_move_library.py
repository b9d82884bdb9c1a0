#!/usr/bin/env python3
"""Build the AIST++ move library shipped in ``src/gunbu/data/moves/aist/`` (issue 19).

    nice -n 10 .venv/bin/python scripts/build_move_library.py            # the whole library
    nice -n 10 .venv/bin/python scripts/build_move_library.py --limit 40 --out /tmp/lib   # a quick look
    nice -n 10 .venv/bin/python scripts/build_move_library.py --jobs 2    # the same, in two processes

Reads ``../shared/data/mocap/aistpp`` (CC BY 4.0: AIST++ and the AIST Dance Video Database; see
``ATTRIBUTION.md`` beside the output), converts, cleans, cuts, tags and merges the moves
(:mod:`gunbu.motion.aist_library`) and writes the store (:mod:`gunbu.motion.movestore`) plus
``report.json``: what was dropped and why, the tempo check, the quantisation error, the sizes. The
build is deterministic: the same data and code give the same files, byte for byte.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

REPO = Path(__file__).resolve().parents[1]
DEFAULT_DATA = REPO.parent / "shared" / "data" / "mocap" / "aistpp"
DEFAULT_OUT = REPO / "src" / "gunbu" / "data" / "moves" / "aist"


def quantisation_error(takes, store) -> dict[str, float]:  # noqa: ANN001
    """Angle error (degrees) of the stored rotations and position error (mm) of the joints."""
    from gunbu.motion.skeleton import SKELETON

    ang, pos_err = [], []
    for name, root, rot, _c, _t, _i in takes:
        t = store.takes[name]
        q = store.rotations[t.row : t.row + t.n_frames]
        r = store.root_m[t.row : t.row + t.n_frames]
        a = Rotation.from_quat(rot.reshape(-1, 4))
        b = Rotation.from_quat(q.reshape(-1, 4))
        ang.append(np.degrees((a.inv() * b).magnitude()))
        p0 = SKELETON.fk(root, rot)
        p1 = SKELETON.fk(r, q)
        pos_err.append(np.linalg.norm(p0 - p1, axis=-1).ravel() * 1000.0)
    ang_all, pos_all = np.concatenate(ang), np.concatenate(pos_err)
    return {
        "rotation_max_deg": round(float(ang_all.max()), 5),
        "rotation_mean_deg": round(float(ang_all.mean()), 5),
        "joint_position_max_mm": round(float(pos_all.max()), 3),
        "joint_position_mean_mm": round(float(pos_all.mean()), 3),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA, help="the AIST++ folder (index.json, clips/)")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT, help="the store folder to write")
    ap.add_argument("--limit", type=int, help="use only this many sequences (a quick look; never shipped)")
    ap.add_argument(
        "--jobs", type=int, default=1, help="prepare sequences in this many processes (same output)"
    )
    args = ap.parse_args(argv)
    if not (args.data / "index.json").is_file():
        sys.stderr.write(f"build_move_library: no AIST++ data at {args.data} (needs ../shared)\n")
        return 2
    from gunbu.motion.aist_library import FPS, build
    from gunbu.motion.movestore import read_store, write_store

    t0 = time.time()
    res = build(args.data, progress=lambda s: sys.stderr.write(s + "\n"), limit=args.limit, jobs=args.jobs)
    meta = {
        "source": "AIST++ (Li, Yang, Ross, Kanazawa, ICCV 2021), AIST Dance Video Database (Tsuchida et al., ISMIR 2019)",
        "licence": "CC BY 4.0",
        "attribution": "ATTRIBUTION.md",
        "held_out_dancers": res.report["held_out_dancers"],
    }
    sizes = write_store(args.out, res.takes, res.moves, FPS, meta)
    store = read_store(args.out)
    report = dict(res.report)
    report["quantisation"] = quantisation_error(res.takes, store)
    report["sizes_bytes"] = sizes
    report["frames_stored"] = int(sum(len(t[1]) for t in res.takes))
    (args.out / "report.json").write_text(
        json.dumps(report, indent=1, sort_keys=True) + "\n", encoding="utf-8"
    )
    sys.stderr.write(
        f"{time.time() - t0:.0f} s: {report['moves_kept']} moves from {report['sequences_used']} sequences, "
        f"{sum(sizes.values()) / 2**20:.1f} MiB, quantisation {report['quantisation']}\n"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
