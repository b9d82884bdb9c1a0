"""Paper sheets benchmark (issue 20): CPU time of the count sheets (dancers/NN_counts.pdf and counts.pdf)
and of the formation sheet for a ~4-minute song with 7 dancers.

Run: .venv/bin/python bench/bench_sheets.py
Prints one Markdown section (``## Sheets``) to stdout; progress goes to stderr. Exits 0.
The song is the RWC dev song nearest 4 minutes (the demo ``long`` song without ../shared).
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))
sys.path.insert(0, str(REPO / "bench"))

from bench_choreo import RWC, four_minute_song  # noqa: E402
from gunbu.choreo import plan as make_plan  # noqa: E402
from gunbu.export.counts import write_count_sheets  # noqa: E402
from gunbu.export.sheet import write_formation_sheet  # noqa: E402
from gunbu.motion import Library  # noqa: E402
from gunbu.music import analyze  # noqa: E402
from gunbu.stage import Stage  # noqa: E402


def main() -> int:
    if RWC.is_dir():
        name, music = four_minute_song()
    else:
        from gunbu.demo import write_demo_song

        name = "demo long"
        with tempfile.TemporaryDirectory() as tmp:
            music = analyze(write_demo_song("long", Path(tmp) / "long.mid"))
    plan = make_plan(music, 7, Library.vocabulary("aist"), Stage(), 0)  # type: ignore[arg-type]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        # matplotlib and the fonts loaded by a formation sheet, not timed (a warm-up with the count
        # sheets themselves cost as much as the measurement, ~20 s of make bench's budget)
        write_formation_sheet(plan, folder / "warm.pdf", folder / "warm.png")
        for label, run in (
            ("count sheets (7 files + counts.pdf)", lambda: write_count_sheets(plan, folder)),
            (
                "formation sheet (pdf + png)",
                lambda: write_formation_sheet(plan, folder / "f.pdf", folder / "f.png"),
            ),
        ):
            c0 = time.process_time()
            run()
            rows.append(f"| {label} | {time.process_time() - c0:.2f} s |")
    print("## Sheets\n")
    print(
        f"Command: `.venv/bin/python bench/bench_sheets.py` (song {name}, {music.duration_s:.0f} s, 7 dancers, "
        f"{len(music.eights)} eights; machine: 2 cores shared; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}).\n"
    )
    print("| output | CPU time |\n|---|---|")
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
