"""The command line of the music analysis: ``gunbu analyze``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from gunbu.progress import Progress


def add_music_commands(sub: Any, common: list[argparse.ArgumentParser]) -> None:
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


# Each command imports only its own stages: the music analysis alone takes over a second to import
# and the show pipeline two more, which 'gunbu --help', 'analyze' or 'formations' should not pay.


def analyze_command(args: argparse.Namespace, progress: Progress) -> None:
    """``gunbu analyze SONG [--json] [--midi FILE]``."""
    from gunbu.canonical import dumps_canonical
    from gunbu.music import analyze, analyze_with_midi
    from gunbu.music.summary import summarize

    music = analyze(args.song) if not args.midi else analyze_with_midi(args.song, args.midi)
    sys.stdout.write((dumps_canonical(music.to_dict()) if args.json else summarize(music)) + "\n")
