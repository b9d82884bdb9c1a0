"""``gunbu studio``: a local web editor for a show (Gunbu's addition).

The studio serves the show's own viewer page with an edit mode on 127.0.0.1 only, behind a random
per-run token; the page sends a ``gunbu.edits/1`` document, the server plans the show again around
its pins (the analysed song stays in memory, so a re-plan takes a fraction of a second) and sends
the new plan back; *save* writes the edits file and the show folder. Only the command's parser lives
here, so ``gunbu --help`` stays quick; the server is :mod:`gunbu.studio.app`.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from gunbu.progress import Progress


def add_studio_parser(sub: Any, common: list[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "studio",
        help="edit a show in the browser and plan it again around your pins",
        description="Start the studio on 127.0.0.1 for a song (generated first into --out) or a show "
        "folder; open the printed URL (it carries this run's token). Edits are saved as a "
        "gunbu.edits/1 file (default SHOWDIR/edits.json).",
        epilog="example: gunbu studio song.mid --dancers 7   |   gunbu studio out/song --edits my_edits.json",
        parents=common,
    )
    p.add_argument("target", type=Path, metavar="SONG|SHOWDIR")
    p.add_argument("--edits", type=Path, metavar="FILE", help="the edits file to start from and save to")
    p.add_argument("--port", type=int, default=0, metavar="P", help="port on 127.0.0.1 (default: a free one)")
    p.add_argument(
        "--dancers", type=int, default=5, metavar="N", help="with a SONG: number of dancers (default 5)"
    )
    p.add_argument("--seed", type=int, default=0, help="with a SONG: random seed (default 0)")
    p.add_argument(
        "--out", type=Path, metavar="DIR", help="with a SONG: the show folder (default out/<song name>/)"
    )
    p.add_argument("--no-browser", action="store_true", help="only print the URL")


def run_studio(args: argparse.Namespace, progress: Progress) -> None:
    from gunbu.studio.serve import serve  # uvicorn and Starlette only when the studio runs

    serve(args, progress)
