"""The ``gunbu`` command line.

Every expected failure is a :class:`~gunbu.errors.GunbuError`; ``main`` turns it into one line
``gunbu: error: …`` on stderr and exit status 2 — never a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from gunbu.cli_render import add_character_options, add_render_command, render_command, render_options
from gunbu.errors import GunbuError, InputError
from gunbu.progress import Progress
from gunbu.studio import add_studio_parser, run_studio

EXAMPLES = """\
examples:
  gunbu demo                                  the built-in 3-minute demo show into out/demo/
  gunbu analyze song.mid                      sections, accents and repetitions of a song
  gunbu analyze song.mid --json > music.json  the gunbu.music/1 document
  gunbu generate song.mid --dancers 7         a show for 7 dancers into out/song/
  gunbu generate song.mid --dancers 5 --seed 3 --explain --out show5/
  gunbu generate song.mid --dancers 12 --audio song.mp3 --audio-offset 0.12
  gunbu formations --dancers 6 --sheet f6.png the formation pattern library for 6 dancers
  gunbu moves --sheet moves.png               a contact sheet of every built-in move
  gunbu moves --sheet aist.pdf --library aist the motion-captured moves, a page per genre
  gunbu import-bvh take1.bvh take2.bvh --out mylib/   cut motion capture into moves
  gunbu retarget in.bvh out.bvh               a BVH retargeted to Gunbu's skeleton
  gunbu retarget gBR_sFM_cAll_d04_mBR0_ch01.npz out.bvh   an AIST++ sequence on Gunbu's skeleton
  gunbu evaluate out/song                     quality measures of a generated show
  gunbu batch songs/*.mid --out shows/        every song's show, on Ray (pip install 'gunbu[batch]')
  gunbu render out/song --size 1920x1080      the show as an MP4 video with its music
"""


class _Parser(argparse.ArgumentParser):
    """argparse whose usage errors follow the one-line ``gunbu: error:`` contract."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise InputError(
            f"{message} (see 'gunbu {self.prog.split(' ', 1)[-1]} --help')"
            if " " in self.prog
            else f"{message} (see 'gunbu --help')"
        )


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _dancers(text: str) -> int:
    value = _positive_int(text)
    if value > 64:
        raise argparse.ArgumentTypeError(f"at most 64 dancers are supported, got {value}")
    return value


def _folder(text: str) -> Path:
    if not text.strip():
        raise argparse.ArgumentTypeError("is empty; give a folder")
    if "\0" in text:
        raise argparse.ArgumentTypeError("holds a NUL character; give a folder")
    return Path(text)


def _seed(text: str) -> int:
    from gunbu.options import MAX_SEED

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"must be from 0 to {MAX_SEED}, got {value}")
    return value


def _fps(text: str) -> int:
    value = _positive_int(text)
    if value not in (24, 25, 30, 50, 60):
        raise argparse.ArgumentTypeError(f"fps must be one of 24, 25, 30, 50, 60; got {value}")
    return value


def _add_show_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--dancers", type=_dancers, default=5, metavar="N", help="number of dancers, 1-64 (default 5)"
    )
    p.add_argument("--seed", type=_seed, default=0, help="random seed; same seed, same show (default 0)")
    p.add_argument("--out", type=_folder, metavar="DIR", help="output folder (default out/<song name>/)")
    p.add_argument("--fps", type=_fps, default=30, help="animation frames per second (default 30)")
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
        help="genres of the aist moves: auto (default, from tempo and energy) or any of break, pop, "
        "lock, hiphop, la-hiphop, house, waack, krump, street-jazz, ballet-jazz",
    )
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


class _Version(argparse.Action):
    """``--version``: the package and the versions of the data it reads (gunbu.about)."""

    def __init__(self, option_strings: list[str], dest: str = argparse.SUPPRESS, **kw: object) -> None:
        super().__init__(
            option_strings, dest, nargs=0, default=argparse.SUPPRESS, help=str(kw.get("help", ""))
        )

    def __call__(self, parser: argparse.ArgumentParser, *args: object) -> None:
        from gunbu.about import version_text

        sys.stdout.write(version_text() + "\n")
        parser.exit()


def _global_options(in_command: bool) -> argparse.ArgumentParser:
    """The options every command takes, before its name or after it (``gunbu generate x.mid -q``).

    A command's copy sets the value only when given (SUPPRESS), so it never undoes the one before it.
    """
    p = argparse.ArgumentParser(add_help=False)
    g = p.add_argument_group("global options")
    default: object = argparse.SUPPRESS if in_command else False
    g.add_argument(
        "-q", "--quiet", action="store_true", default=default, help="print only errors and the result paths"
    )
    g.add_argument(
        "-v",
        "--verbose",
        action="store_true",
        default=default,
        help="also print each step's time and details",
    )
    return p


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="gunbu",
        description="Gunbu (群舞) turns a song into a group dance show: moves, formations, "
        "collision-free travel and stage lighting, as a 3D scene, a viewer and rehearsal sheets.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        parents=[_global_options(in_command=False)],
    )
    parser.add_argument("--version", action=_Version, help="print the version and the data versions")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    common = [_global_options(in_command=True)]
    _add_music_commands(sub, common)
    _add_show_commands(sub, common)
    add_render_command(sub, common)
    _add_library_commands(sub, common)
    from gunbu.batch import add_parser

    add_parser(sub, common, _dancers, _fps)
    add_studio_parser(sub, common)
    return parser


def _add_music_commands(sub: Any, common: list[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "analyze",
        help="print the music analysis of a song",
        description="Analyse a song (MIDI, or wav/mp3/ogg/flac): count grid, sections, accents, repetitions.",
        epilog="example: gunbu analyze song.mid --json",
        parents=common,
    )
    p.add_argument("song", type=Path)
    p.add_argument("--json", action="store_true", help="print the gunbu.music/1 document")
    p.add_argument("--midi", type=Path, metavar="FILE", help="with an audio SONG: features from this MIDI")


def _add_show_commands(sub: Any, common: list[argparse.ArgumentParser]) -> None:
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


def _add_library_commands(sub: Any, common: list[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "formations",
        help="draw the formation pattern library for N dancers",
        epilog="example: gunbu formations --dancers 6 --sheet f6.png",
        parents=common,
    )
    p.add_argument("--dancers", type=_dancers, required=True, metavar="N")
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
    p.add_argument("--out", type=_folder, required=True, metavar="DIR")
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


def parse_stage(text: str | None) -> tuple[float, float] | None:
    """``WxD`` in metres; None (the default stage of gunbu.stage.Stage) when not given."""
    if text is None:
        return None
    try:
        w, d = (float(x) for x in text.lower().split("x"))
    except ValueError:
        raise InputError(f"--stage must look like 10x8 (width x depth in metres), got {text!r}") from None
    # Real stages run from a few metres to a stadium's ~60 m; beyond that nothing is visible on screen.
    if not (1.0 <= w <= 100.0 and 1.0 <= d <= 100.0):
        raise InputError(f"--stage {text}: width and depth must each be between 1 and 100 metres")
    return w, d


def _run(args: argparse.Namespace) -> int:
    if args.quiet and args.verbose:
        raise InputError("--quiet and --verbose ask for opposite things; give one of them")
    command = COMMANDS.get(args.command)
    if command is None:
        build_parser().print_help()
        return 2
    command(args, Progress(quiet=args.quiet, verbose=args.verbose))
    return 0


# Each command imports only its own stages: the music analysis alone takes over a second to import
# and the show pipeline two more, which 'gunbu --help', 'analyze' or 'formations' should not pay.


def _analyze(args: argparse.Namespace, progress: Progress) -> None:
    """``gunbu analyze SONG [--json] [--midi FILE]``."""
    from gunbu.canonical import dumps_canonical
    from gunbu.music import analyze, analyze_with_midi
    from gunbu.music.summary import summarize

    music = analyze(args.song) if not args.midi else analyze_with_midi(args.song, args.midi)
    sys.stdout.write((dumps_canonical(music.to_dict()) if args.json else summarize(music)) + "\n")


def _generate(args: argparse.Namespace, progress: Progress) -> None:
    """``gunbu generate SONG …`` and ``gunbu demo …``."""
    from gunbu.export.characters import parse_characters
    from gunbu.options import parse_exports
    from gunbu.pipeline import ShowOptions, generate, generate_demo

    characters = parse_characters(args.character, args.characters)
    render = render_options(args, characters) if args.video else None
    opts = ShowOptions(
        dancers=args.dancers,
        seed=args.seed,
        fps=args.fps,
        lights=args.lights == "on",
        library=_builtin_library(args.library) or "aist",
        library_dir=None if _builtin_library(args.library, None) else Path(args.library),
        style=args.style,
        audio=args.audio,
        audio_offset_s=args.audio_offset,
        no_audio=args.no_audio,
        midi=args.midi,
        stage=parse_stage(args.stage),
        explain=args.explain,
        force=args.force,
        replace=args.replace,
        characters=characters,
        names=tuple(n.strip() for n in args.names.split(",")) if args.names else (),
        edits=args.edits,
        exports=parse_exports(args.export),
        lang=args.lang,
    )
    if args.command == "demo":
        out = generate_demo(args.song, args.out, opts, progress)
    else:
        out = generate(args.song, args.out, opts, progress)
    if render is not None:
        from gunbu.export.video import render_video

        render_video(out, out / "show.mp4", render, progress)


def _builtin_library(value: str | None, folder: str | None = "aist") -> str | None:
    """``--library``'s built-in name: aist or keyframed; a folder (or nothing) dances ``folder``."""
    if value is None:
        return folder or "aist"
    return value if value in ("aist", "keyframed") and not Path(value).is_dir() else folder


def _formations(args: argparse.Namespace, progress: Progress) -> None:
    from gunbu.stage import Stage, draw_pattern_sheet

    size = parse_stage(args.stage)
    draw_pattern_sheet(args.dancers, Stage() if size is None else Stage(*size), args.sheet)
    progress.result(f"formation sheet: {args.sheet}")


def _moves(args: argparse.Namespace, progress: Progress) -> None:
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


def _import_bvh(args: argparse.Namespace, progress: Progress) -> None:
    from gunbu.motion.importer import import_bvh_files

    if args.tempo is not None and not 30 <= args.tempo <= 300:
        raise InputError(f"--tempo must be between 30 and 300 BPM, got {args.tempo:g}")
    import_bvh_files(args.files, args.out, progress, tempo_bpm=args.tempo)


def _retarget(args: argparse.Namespace, progress: Progress) -> None:
    from gunbu.motion.importer import retarget_file

    retarget_file(args.input, args.output, progress)


def _evaluate(args: argparse.Namespace, progress: Progress) -> None:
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


def _batch(args: argparse.Namespace, progress: Progress) -> None:
    from gunbu.batch import command

    command(args, progress, parse_stage(args.stage))


COMMANDS: dict[str, Callable[[argparse.Namespace, Progress], None]] = {
    "analyze": _analyze,
    "generate": _generate,
    "demo": _generate,
    "formations": _formations,
    "moves": _moves,
    "import-bvh": _import_bvh,
    "retarget": _retarget,
    "evaluate": _evaluate,
    "batch": _batch,
    "render": render_command,
    "studio": run_studio,
}


def main(argv: Sequence[str] | None = None) -> int:
    # Library warnings (numpy's RuntimeWarning, matplotlib's missing glyphs…) are not for the user:
    # an expected problem is one gunbu: error: line, and GUNBU_DEBUG=1 shows them again.
    with warnings.catch_warnings():
        if not os.environ.get("GUNBU_DEBUG"):
            warnings.simplefilter("ignore")
        return _main(argv)


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return 2
        return _run(args)
    except GunbuError as exc:
        sys.stderr.write(f"gunbu: error: {exc}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("gunbu: error: interrupted; nothing was written\n")
        return 130
    except BrokenPipeError:
        return 0
    except Exception as exc:  # a bug, not bad input: still one line, the traceback on request
        if os.environ.get("GUNBU_DEBUG"):
            raise
        sys.stderr.write(
            f"gunbu: internal error: {type(exc).__name__}: {' '.join(str(exc).split())[:300]} "
            "(please report it; set GUNBU_DEBUG=1 to see the traceback)\n"
        )
        return 1


if __name__ == "__main__":
    raise SystemExit(main())
