"""The command line of a show: ``gunbu generate``, ``gunbu demo`` and ``gunbu evaluate``, and the show
options that ``generate`` and ``demo`` share."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from gunbu import cli_args
from gunbu.cli_render import add_character_options, render_options
from gunbu.export.characters import parse_characters
from gunbu.genres import GENRES
from gunbu.options import ShowOptions, parse_exports, parse_library
from gunbu.progress import Progress


def add_show_commands(sub: Any, common: list[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "generate",
        help="generate a group dance show from a song",
        description="Generate a show: show.json, scene.glb, show.html, dancers/*.bvh, "
        "formations.pdf and the audio.",
        epilog="example: gunbu generate song.mid --dancers 7",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        parents=common,
    )
    p.add_argument("song", type=Path)
    _add_show_options(p)

    p = sub.add_parser(
        "demo",
        help="generate the built-in demo show",
        description="Generate the show of the built-in 3-minute demo song.",
        epilog="example: gunbu demo --dancers 7 --out out/demo",
        parents=common,
    )
    p.add_argument(
        "--song",
        choices=("long", "paper1", "paper2"),
        default="long",
        help="which built-in song (default long)",
    )
    _add_show_options(p)
    p.set_defaults(dancers=7)

    p = sub.add_parser(
        "evaluate",
        help="measure a generated show (beat alignment, contact, collisions…)",
        epilog="example: gunbu evaluate out/song --json",
        parents=common,
    )
    p.add_argument("outdir", type=Path)
    p.add_argument("--json", action="store_true")
    p.add_argument("--beats", type=Path, metavar="FILE", help="human beat times to align against")
    p.add_argument(
        "--baseline",
        choices=("unison", "random"),
        help="generate and measure a baseline show for the same song instead",
    )


def add_show_shape_options(p: argparse.ArgumentParser, style_choices: str) -> None:
    """The options that shape a show besides its dancers and seed (``generate``, ``demo``, ``batch``):
    ``--lights``, ``--library NAME|DIR``, ``--style``, ``--export`` and ``--lang``."""
    p.add_argument("--lights", choices=("on", "off"), default="on", help="stage lighting (default on)")
    p.add_argument(
        "--library",
        metavar="NAME|DIR",
        help="the moves danced: aist (motion capture, default) or keyframed; or a folder of moves "
        "imported with 'gunbu import-bvh', added to them",
    )
    p.add_argument(
        "--style",
        default="auto",
        metavar="GENRE[,GENRE]",
        help=f"genres of the aist moves: {style_choices}",
    )
    p.add_argument(
        "--export",
        metavar="KIND,…",
        help="also write counts (the count sheets dancers/NN_counts.pdf + counts.pdf), mmd "
        "(dancers/NN.vmd + camera.vmd for MikuMikuDance) and/or vrma (dancers/NN.vrma, VRM Animation); "
        "all for every one",
    )
    p.add_argument(
        "--lang",
        choices=("en", "ja"),
        default="en",
        help="the language of the sheets and of the viewer's page (default en; the viewer also "
        "follows the browser's language)",
    )


def shape_options(args: argparse.Namespace) -> dict[str, Any]:
    """:class:`ShowOptions` fields of :func:`add_show_shape_options` and the common ones, from ``args``."""
    library, library_dir = parse_library(args.library)
    return {
        "dancers": args.dancers,
        "seed": args.seed,
        "fps": args.fps,
        "lights": args.lights == "on",
        "library": library,
        "library_dir": library_dir.resolve() if library_dir else None,
        "style": args.style,
        "exports": parse_exports(args.export),
        "lang": args.lang,
        "no_audio": args.no_audio,
        "stage": cli_args.parse_stage(args.stage),
    }


def _add_show_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--dancers", type=cli_args.dancers, default=5, metavar="N", help="number of dancers, 1-64 (default 5)"
    )
    p.add_argument(
        "--seed", type=cli_args.seed, default=0, help="random seed; same seed, same show (default 0)"
    )
    p.add_argument(
        "--out", type=cli_args.folder, metavar="DIR", help="output folder (default out/<song name>/)"
    )
    p.add_argument("--fps", type=cli_args.fps, default=30, help="animation frames per second (default 30)")
    add_show_shape_options(p, f"auto (default, from tempo and energy) or any of {', '.join(GENRES)}")
    p.add_argument("--audio", type=Path, metavar="FILE", help="use this recording as the show's music")
    p.add_argument(
        "--audio-offset",
        type=float,
        default=0.0,
        metavar="S",
        help="seconds to shift the recording against the song (default 0)",
    )
    p.add_argument("--no-audio", action="store_true", help="build the show without sound")
    p.add_argument(
        "--midi",
        type=Path,
        metavar="FILE",
        help="with an audio SONG: take the music features from this MIDI of the same song",
    )
    p.add_argument("--stage", metavar="WxD", help="stage size in metres (default 10x8)")
    p.add_argument("--explain", action="store_true", help="print why each decision was made, as a timeline")
    p.add_argument("--edits", type=Path, metavar="FILE", help="plan around the pins of a gunbu.edits/1 file")
    p.add_argument(
        "--force",
        action="store_true",
        help="write into a folder that holds other files too (only the show's own files are replaced)",
    )
    p.add_argument(
        "--replace", action="store_true", help="replace the whole output folder, deleting what it holds"
    )
    p.add_argument("--video", action="store_true", help="also render show.mp4 (see 'gunbu render')")
    p.add_argument("--names", metavar="A,B,…", help="dancers' names for the viewer's tags, in dancer order")
    add_character_options(p)


# Each command imports only its own stages: the music analysis alone takes over a second to import
# and the show pipeline two more, which 'gunbu --help', 'analyze' or 'formations' should not pay.


def generate_command(args: argparse.Namespace, progress: Progress) -> None:
    """``gunbu generate SONG …`` and ``gunbu demo …``."""
    from gunbu.pipeline import generate, generate_demo

    characters = parse_characters(args.character, args.characters)
    render = render_options(args, characters) if args.video else None
    opts = ShowOptions(
        **shape_options(args),
        audio=args.audio,
        audio_offset_s=args.audio_offset,
        midi=args.midi,
        explain=args.explain,
        force=args.force,
        replace=args.replace,
        characters=characters,
        names=tuple(n.strip() for n in args.names.split(",")) if args.names else (),
        edits=args.edits,
    )
    if args.command == "demo":
        out = generate_demo(args.song, args.out, opts, progress)
    else:
        out = generate(args.song, args.out, opts, progress)
    if render is not None:
        from gunbu.export.video import render_video

        render_video(out, out / "show.mp4", render, progress)


def evaluate_command(args: argparse.Namespace, progress: Progress) -> None:
    """``gunbu evaluate OUTDIR [--json] [--beats FILE] [--baseline KIND]``."""
    from gunbu.metrics import evaluate, evaluate_baseline, format_table, to_json

    results = evaluate(args.outdir, args.beats)
    baselines = {}
    if args.baseline:
        baselines[args.baseline] = evaluate_baseline(args.outdir, args.baseline, args.beats, progress)
    if args.json:
        doc = (
            {"gunbu": results, **{f"baseline_{k}": v for k, v in baselines.items()}} if baselines else results
        )
        sys.stdout.write(to_json(doc) + "\n")
    else:
        sys.stdout.write(format_table(results, baselines) + "\n")
