"""The ``gunbu`` command line.

Every expected failure is a :class:`~gunbu.errors.GunbuError`; ``main`` turns it into one line
``gunbu: error: …`` on stderr and exit status 2 — never a traceback.

The commands' parsers and handlers live by concept: :mod:`gunbu.cli_music` (analyze),
:mod:`gunbu.cli_show` (generate, demo, evaluate), :mod:`gunbu.cli_library` (formations, moves,
import-bvh, retarget), :mod:`gunbu.cli_render` (render), :mod:`gunbu.cli_batch` (batch) and :mod:`gunbu.studio`;
their value types in :mod:`gunbu.cli_args`.
"""

from __future__ import annotations

import argparse
import atexit
import os
import sys
import threading
import warnings
from collections.abc import Callable, Sequence

from gunbu.cli_batch import add_batch_command, batch_command
from gunbu.cli_library import (
    add_library_commands,
    formations_command,
    import_bvh_command,
    moves_command,
    retarget_command,
)
from gunbu.cli_music import add_music_commands, analyze_command
from gunbu.cli_render import add_render_command, render_command
from gunbu.cli_show import add_show_commands, evaluate_command, generate_command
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


class _Version(argparse.Action):
    """``--version``: the package and the versions of the data it reads (gunbu.about)."""

    def __init__(self, option_strings: list[str], dest: str = argparse.SUPPRESS, **kw: object) -> None:
        super().__init__(
            option_strings, dest, nargs=0, default=argparse.SUPPRESS, help=str(kw.get("help", ""))
        )

    def __call__(self, parser: argparse.ArgumentParser, *args: object) -> None:
        from gunbu.about import version_text  # importlib.resources: not for the other commands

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
    add_music_commands(sub, common)
    add_show_commands(sub, common)
    add_render_command(sub, common)
    add_library_commands(sub, common)
    add_batch_command(sub, common)
    add_studio_parser(sub, common)
    return parser


def _run(args: argparse.Namespace) -> int:
    if args.quiet and args.verbose:
        raise InputError("--quiet and --verbose ask for opposite things; give one of them")
    command = COMMANDS.get(args.command)
    if command is None:
        build_parser().print_help()
        return 2
    command(args, Progress(quiet=args.quiet, verbose=args.verbose))
    return 0


COMMANDS: dict[str, Callable[[argparse.Namespace, Progress], None]] = {
    "analyze": analyze_command,
    "generate": generate_command,
    "demo": generate_command,
    "formations": formations_command,
    "moves": moves_command,
    "import-bvh": import_bvh_command,
    "retarget": retarget_command,
    "evaluate": evaluate_command,
    "batch": batch_command,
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


def run() -> None:
    """The ``gunbu`` program: :func:`main`, then the exit without the interpreter's teardown.

    Freeing a show's objects one by one at exit took a quarter of a second of CPU after the last
    file was written (RWC P004, 7 dancers, issue 16). The exit handlers still run (Ray's shutdown,
    ``weakref.finalize``'s clean-ups) and the output streams are flushed; with another thread still
    running, or with GUNBU_DEBUG set, the exit is the ordinary one.
    """
    code = main()
    if threading.active_count() > 1 or os.environ.get("GUNBU_DEBUG"):
        raise SystemExit(code)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe: nothing more can be said on it
            pass
    os._exit(code)


if __name__ == "__main__":
    run()
