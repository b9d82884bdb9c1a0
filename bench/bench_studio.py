"""Studio benchmark (issue 20): re-plan latency, the studio page's load time, and random valid pins on
the RWC dev songs keeping every guarantee.

Run: .venv/bin/python bench/bench_studio.py [--songs N] [--no-browser]
Prints one Markdown section (``## Studio``) to stdout; progress goes to stderr. Exits 0.

Re-plan: a ~4-minute RWC song (the demo ``long`` song without ../shared) is generated once for 7 and
12 dancers into out/bench-studio-N; a studio session on it answers ``POST /api/replan`` through the
HTTP app (starlette's TestClient: JSON in, the planned show document out) for edits that drag one
dancer, pin a shape, a move and a featured dancer. Page load: ``gunbu studio`` is started on the
7-dancer show and Debian Chromium (playwright-core) opens its URL; the time is until the edit mode is
ready.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))
sys.path.insert(0, str(REPO / "tests" / "choreo"))
sys.path.insert(0, str(REPO / "bench"))

from bench_choreo import RWC, best_of, four_minute_song, log  # noqa: E402
from gunbu.choreo import plan  # noqa: E402
from gunbu.choreo.checks import check_plan  # noqa: E402
from gunbu.edits import parse_edits  # noqa: E402
from gunbu.motion import Library  # noqa: E402
from gunbu.music import analyze  # noqa: E402
from gunbu.stage import Stage  # noqa: E402

TARGET_S = 1.0
LOAD_JS = r"""
import { launch } from './tests/browser.mjs';
const b = await launch();
const page = await b.context.newPage();
const t0 = Date.now();
await page.goto(process.argv[1]);
await page.waitForFunction(() => window.__gunbuStudio?.ready, null, { timeout: 120000 });
console.log(JSON.stringify({ ms: Date.now() - t0 }));
await b.close();
"""


def song() -> tuple[str, Path]:
    if RWC.is_dir():
        name, _music = four_minute_song()
        return name, RWC / "midi" / f"{name}.mid"
    from gunbu.demo import write_demo_song

    path = REPO / "out" / "bench-studio-long.mid"
    path.parent.mkdir(exist_ok=True)
    return "demo long", write_demo_song("long", path)


def show_folder(path: Path, n: int) -> Path:
    from gunbu.pipeline import ShowOptions, generate

    folder = REPO / "out" / f"bench-studio-{n}"
    stamp = folder / "bench-song.txt"
    if not (folder / "show.json").exists() or not stamp.exists() or stamp.read_text() != str(path):
        log(f"bench_studio: generating {path.name} for {n} dancers into {folder} …")
        generate(path, folder, ShowOptions(dancers=n, no_audio=True, render_audio=False, force=True))
        stamp.write_text(str(path))
    return folder


def edits_for(show: dict) -> dict:
    """A choreographer's first edits: one dancer dragged, a shape, a move and a featured dancer."""
    f1, f2 = show["formations"][1], show["formations"][-2]
    x, z = f2["positions"][0]
    eights = [e["start_count"] for e in show["music"]["eights"]]
    mid = eights[len(eights) // 2]
    move = next(
        m["move"] for m in show["moves"] if m["role"] == "fill" and m["end_count"] - m["start_count"] == 2
    )
    return {
        "format": "gunbu.edits/1",
        "dancers": [{"dancer": 1, "name": "Aki"}],
        "formations": [
            {"start_count": f1["start_count"], "shape": "line"},
            {
                "start_count": f2["start_count"],
                "shape": f2["name"],
                "positions": [{"dancer": 1, "x": round(x * 4) / 4, "z": round(z * 4) / 4 + 0.25}],
            },
        ],
        "moves": [{"dancer": 2, "start_count": f1["start_count"] + 10, "move": move}],
        "featured": [{"start_count": mid, "end_count": mid + 16, "dancers": [3]}],
    }


def replan_rows(path: Path, name: str) -> list[str]:
    from starlette.testclient import TestClient

    from gunbu.studio.app import create_app
    from gunbu.studio.session import open_session

    rows = []
    for n in (7, 12):
        folder = show_folder(path, n)
        session = open_session(folder, folder / "bench-edits.json")
        client = TestClient(
            create_app(session, "t"), base_url="http://127.0.0.1", headers={"x-gunbu-token": "t"}
        )
        doc = edits_for(session.show)
        r = client.post("/api/replan", json=doc)
        if r.status_code != 200:
            rows.append(f"| {name} | {n} | re-plan failed: {r.json().get('error')} | | |")
            continue
        wall, cpu = best_of(lambda c=client, d=doc: c.post("/api/replan", json=d), repeats=5)
        ok = "met" if cpu < TARGET_S else "MISSED"
        rows.append(
            f"| {name} ({session.music.duration_s:.0f} s) | {n} | {wall:.3f} s | {cpu:.3f} s | < {TARGET_S:g} s: CPU {ok}, wall {'met' if wall < TARGET_S else 'MISSED'} |"
        )
    return rows


def page_load(folder: Path) -> str:
    if not Path(os.environ.get("GUNBU_CHROMIUM", "/usr/bin/chromium")).exists():
        return "Page load: skipped (no Chromium)."
    proc = subprocess.Popen(
        [
            str(REPO / ".venv" / "bin" / "gunbu"),
            "studio",
            str(folder),
            "--no-browser",
            "--edits",
            str(folder / "bench-edits.json"),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        url = line.split("studio: ", 1)[1].strip()
        out = subprocess.run(
            ["node", "--input-type=module", "-e", LOAD_JS, url],
            cwd=REPO / "viewer",
            capture_output=True,
            text=True,
            timeout=300,
        )
        ms = json.loads(out.stdout.strip().splitlines()[-1])["ms"]
        size = (folder / "show.html").stat().st_size / 1e6
        return f"Page load (7 dancers, show.html {size:.1f} MB, until the edit mode is ready, software GL): {ms / 1000:.2f} s."
    except Exception as exc:  # a benchmark reports, it does not fail
        return f"Page load: not measured ({type(exc).__name__}: {exc})."
    finally:
        proc.terminate()
        proc.wait(timeout=30)


def random_pins(n_songs: int) -> list[str]:
    import numpy as np
    from choreo_helpers import random_edits

    from summary import Budget

    budget = Budget()  # make bench's share, counted from the start of the process

    library = Library.load_builtin()
    moves = [m for m in library.names() if library.counts_of(m) == 2 and not library.tags_of(m).travels]
    done = kept = errors = 0
    worst = float("inf")
    files = sorted((RWC / "midi").glob("*.mid"))[:n_songs]
    for f in budget.take(files):
        music = analyze(f)
        p0 = plan(music, 7, library, Stage(), 0)
        doc = random_edits(p0, np.random.default_rng(done), moves)
        done += 1
        try:
            p = plan(music, 7, library, Stage(), 0, edits=parse_edits(doc))
        except Exception as exc:  # noqa: BLE001
            errors += 1
            log(f"bench_studio: {f.stem}: {exc}")
            continue
        c = check_plan(p)
        worst = min(worst, c["min_clearance_m"])
        kept += (
            c["tiling_problems"] == []
            and c["crossings"] == 0
            and c["min_clearance_m"] >= 0.6 - 1e-6
            and not c["squeezed_travels"]
        )
    return [
        f"Random valid pins (a shape, a dragged dancer, a move, a featured and a unison span, sections) on {done} "
        f"RWC dev songs, 7 dancers: every guarantee kept on {kept} of {done} (refused as conflicting: {errors}); "
        f"least clearance {worst:.2f} m.",
        "",
        budget.note(done, len(files), "songs", "bench/bench_studio.py"),
    ]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--songs", type=int, default=50)
    ap.add_argument("--no-browser", action="store_true")
    args = ap.parse_args()
    name, path = song()
    out = [
        "## Studio",
        "",
        "Command: `.venv/bin/python bench/bench_studio.py` (machine: 2 cores shared with other jobs; "
        f"date {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}).",
        "",
        "### Re-plan latency (POST /api/replan through the HTTP app: JSON in, the planned show out)",
        "",
        "| song | dancers | wall time (best of 5) | CPU time of that run | target |",
        "|---|---:|---:|---:|---|",
        *replan_rows(path, name),
        "",
        f"Load average while measuring: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores.",
        "",
    ]
    if not args.no_browser:
        out += [page_load(REPO / "out" / "bench-studio-7"), ""]
    if RWC.is_dir():
        out += random_pins(args.songs)
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
