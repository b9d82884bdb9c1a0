"""The command line of ``gunbu batch`` (the catalogue itself: :mod:`gunbu.batch`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from gunbu import cli_args
from gunbu.cli_show import add_show_shape_options, shape_options
from gunbu.errors import InputError
from gunbu.options import ShowOptions, check_options
from gunbu.progress import Progress


def add_batch_command(sub: Any, common: list[argparse.ArgumentParser]) -> None:
    """The ``gunbu batch`` command's arguments."""
    p = sub.add_parser(
        "batch",
        help="generate the shows of many songs on Ray (pip install 'gunbu[batch]')",
        description="Generate one show per song into DIR/<song name>/, one Ray task per song, with a "
        "manifest.json of every song's result; a rerun skips the songs already made.",
        epilog="example: gunbu batch songs/*.mid --out shows/ --dancers 5 --no-audio",
        parents=common,
    )
    p.add_argument("songs", type=Path, nargs="*", metavar="SONG")
    p.add_argument("--list", type=Path, metavar="FILE", help="a file of song paths, one a line")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="the catalogue's folder")
    p.add_argument(
        "--dancers", type=cli_args.dancers, default=5, metavar="N", help="dancers in every show (default 5)"
    )
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--fps", type=cli_args.fps, default=30, help="animation frames per second (default 30)")
    add_show_shape_options(p, "auto (default, from each song's tempo and energy) or a list")
    p.add_argument("--no-audio", action="store_true", help="build the shows without sound")
    p.add_argument("--stage", metavar="WxD", help="stage size in metres (default 10x8)")
    p.add_argument("--address", metavar="RAY_ADDRESS", help="an existing Ray cluster (default: a local Ray)")
    p.add_argument("--workers", type=int, metavar="K", help="songs at once (default: every core)")


def batch_command(args: argparse.Namespace, progress: Progress) -> None:
    """``gunbu batch``: check the arguments, run, print the summary; Ctrl-C stops with the manifest kept."""
    from gunbu import batch  # not loaded by the other commands (issue 16: start-up)

    paths = list(args.songs) + (batch.read_song_list(args.list) if args.list else [])
    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers must be at least 1, got {args.workers}")
    opts = ShowOptions(**shape_options(args))
    check_options(opts)  # a bad genre, library or export is one line now rather than one per song
    try:
        made = batch.run_batch(batch.plan_songs(paths), args.out, opts, progress, args.address, args.workers)
    except KeyboardInterrupt:
        sys.stderr.write(
            f"gunbu: interrupted; the finished songs are listed in {args.out / batch.MANIFEST}\n"
        )
        raise SystemExit(130) from None
    progress.result(batch.summary(made))
