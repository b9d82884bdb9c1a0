"""The command line of the libraries: ``gunbu formations`` and ``gunbu moves`` (their sheets),
``gunbu import-bvh`` and ``gunbu retarget`` (motion capture into moves)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from gunbu import cli_args
from gunbu.errors import InputError
from gunbu.progress import Progress


def add_library_commands(sub: Any, common: list[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "formations",
        help="draw the formation pattern library for N dancers",
        epilog="example: gunbu formations --dancers 6 --sheet f6.png",
        parents=common,
    )
    p.add_argument("--dancers", type=cli_args.dancers, required=True, metavar="N")
    p.add_argument("--sheet", type=Path, required=True, metavar="FILE", help="PNG or PDF to write")
    p.add_argument("--stage", metavar="WxD", help="stage size in metres (default 10x8)")

    p = sub.add_parser(
        "moves",
        help="draw a contact sheet of the move library",
        epilog="example: gunbu moves --sheet moves.png",
        parents=common,
    )
    p.add_argument("--sheet", type=Path, required=True, metavar="FILE")
    p.add_argument(
        "--library",
        metavar="NAME|DIR",
        help="keyframed (default), aist (the motion-captured moves, a PDF page per genre) or a user folder",
    )
    p.add_argument("--genre", metavar="GENRE", help="with --library aist: only this genre's page")

    p = sub.add_parser(
        "import-bvh",
        help="cut motion capture (BVH) into moves for --library",
        epilog="example: gunbu import-bvh take1.bvh --out mylib/",
        parents=common,
    )
    p.add_argument("files", type=Path, nargs="+", metavar="FILE")
    p.add_argument("--out", type=cli_args.folder, required=True, metavar="DIR")
    p.add_argument(
        "--tempo",
        type=float,
        metavar="BPM",
        help="the take's tempo when you know it (default: detected from the motion beats)",
    )

    p = sub.add_parser(
        "retarget",
        help="retarget a BVH (or an AIST++ .npz) to Gunbu's skeleton and write it as BVH",
        epilog="example: gunbu retarget in.bvh out.bvh",
        parents=common,
    )
    p.add_argument("input", type=Path)
    p.add_argument("output", type=Path)


# Each command imports only its own stages: the music analysis alone takes over a second to import
# and the show pipeline two more, which 'gunbu --help', 'analyze' or 'formations' should not pay.


def formations_command(args: argparse.Namespace, progress: Progress) -> None:
    from gunbu.stage import Stage, draw_pattern_sheet

    size = cli_args.parse_stage(args.stage)
    draw_pattern_sheet(args.dancers, Stage() if size is None else Stage(*size), args.sheet)
    progress.result(f"formation sheet: {args.sheet}")


def moves_command(args: argparse.Namespace, progress: Progress) -> None:
    from gunbu.motion.library import BUILTIN_LIBRARIES
    from gunbu.motion.sheet import draw_move_sheet

    lib = args.library or "keyframed"
    if lib in BUILTIN_LIBRARIES and not Path(lib).is_dir():
        draw_move_sheet(args.sheet, library=lib, genre=args.genre)
    else:
        if args.genre:
            raise InputError("--genre needs --library aist")
        draw_move_sheet(args.sheet, library_dir=Path(lib))
    progress.result(f"move sheet: {args.sheet}")


def import_bvh_command(args: argparse.Namespace, progress: Progress) -> None:
    from gunbu.motion.importer import import_bvh_files

    if args.tempo is not None and not 30 <= args.tempo <= 300:
        raise InputError(f"--tempo must be between 30 and 300 BPM, got {args.tempo:g}")
    import_bvh_files(args.files, args.out, progress, tempo_bpm=args.tempo)


def retarget_command(args: argparse.Namespace, progress: Progress) -> None:
    from gunbu.motion.importer import retarget_file

    retarget_file(args.input, args.output, progress)
