"""The options of one show and the checks of the files they name (light: no stage is imported)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from gunbu.errors import InputError
from gunbu.export.characters import read_character
from gunbu.formats import AUDIO_NAMES, is_audio
from gunbu.genres import parse_style
from gunbu.limits import MAX_SONG_S, check_recording


@dataclass(frozen=True)
class ShowOptions:
    dancers: int = 5
    seed: int = 0
    fps: int = 30
    lights: bool = True
    library: str = "aist"  # the built-in library danced: aist (motion capture) or keyframed
    library_dir: Path | None = None  # a folder of the user's own moves, added to it
    style: str = "auto"  # the genres of the captured library: auto or GENRE[,GENRE…]
    audio: Path | None = None
    audio_offset_s: float = 0.0
    no_audio: bool = False
    midi: Path | None = None
    stage: tuple[float, float] | None = None  # (width, depth) in metres; None: gunbu.stage.Stage's
    explain: bool = False
    force: bool = False  # write into a folder holding other files, keeping them
    replace: bool = False  # replace the whole output folder, whatever it holds
    render_audio: bool = True  # benchmarks switch the synthesiser off
    characters: tuple[Path, ...] = ()  # VRM models the viewer dresses the dancers in (export.characters)
    names: tuple[str, ...] = ()  # dancers' names for the viewer's tags (show.json dancers[].name)
    edits: Path | None = None  # a gunbu.edits/1 file: the user's pins (gunbu.edits)
    exports: tuple[str, ...] = ()  # extra per-dancer files asked for with --export (EXPORTS)


# The per-dancer files for other tools that a show writes only on request (--export): each takes
# seconds per dancer (key reduction, a second glTF), more than the rest of the show together.
EXPORTS = {"mmd": "dancers/NN.vmd, camera.vmd", "vrma": "dancers/NN.vrma"}


def parse_library(value: str | None) -> tuple[str, Path | None]:
    """``--library NAME|DIR``: (the built-in library danced, the user's folder added to it or None).

    ``aist`` and ``keyframed`` name the built-in libraries (unless a folder of that name is there);
    anything else is a folder of moves imported with ``gunbu import-bvh``, danced with ``aist``."""
    if value is None:
        return "aist", None
    if value in ("aist", "keyframed") and not Path(value).is_dir():
        return value, None
    return "aist", Path(value)


def parse_exports(text: str | None) -> tuple[str, ...]:
    """``--export mmd,vrma`` (or ``all``) as the sorted tuple of kinds; one-line error otherwise."""
    if not text:
        return ()
    kinds = {k.strip().lower() for k in text.split(",") if k.strip()}
    if "all" in kinds:
        kinds = (kinds - {"all"}) | set(EXPORTS)
    bad = sorted(kinds - set(EXPORTS))
    if bad or not kinds:
        raise InputError(f"--export {text}: give {', '.join(EXPORTS)} or all, separated by commas")
    return tuple(sorted(kinds))


MAX_SEED = 2**32 - 1  # the planner's random streams take the seed modulo 2**32 (choreo/seeding.py)


def check_song_path(song: Path) -> Path:
    song = Path(song)
    if not song.exists():
        raise InputError(f"{song}: no such file; give the path of a MIDI or audio file")
    if song.is_dir():
        raise InputError(f"{song}: is a folder, not a song; give the path of a MIDI or audio file")
    return song


def check_options(opts: ShowOptions) -> None:
    """Check the files that options name before any work, so a typo fails in a second, not after."""
    if not 0 <= opts.seed <= MAX_SEED:
        raise InputError(f"--seed must be a whole number from 0 to {MAX_SEED}, got {opts.seed}")
    if not (math.isfinite(opts.audio_offset_s) and abs(opts.audio_offset_s) <= MAX_SONG_S):
        raise InputError(
            f"--audio-offset must be a number of seconds within ±{MAX_SONG_S:.0f}, got {opts.audio_offset_s:g}"
        )
    if opts.audio is not None and not opts.no_audio:
        audio = check_song_path(opts.audio)
        if not is_audio(audio):
            raise InputError(f"--audio {audio}: not an audio file name (give {AUDIO_NAMES})")
        # The same checks as a recording given as SONG (gunbu.limits): length, samples, silence.
        check_recording(audio, f"--audio {audio}")
    if opts.midi is not None:
        check_song_path(opts.midi)
    if opts.characters:
        for path in opts.characters:  # a wrong model fails now, not after the show is built
            read_character(path)
    if len(opts.names) > opts.dancers or any(not n or len(n) > 24 for n in opts.names):
        raise InputError(
            f"--names: give at most {opts.dancers} names of 1 to 24 characters, separated by commas"
        )
    parse_style(opts.style)  # an unknown genre is one line, before any work
    if opts.library not in ("aist", "keyframed"):
        raise InputError(f"--library {opts.library}: not a built-in library (aist, keyframed) nor a folder")
    if opts.edits is not None:
        from gunbu.edits import read_edits  # light: json and the schema only

        read_edits(opts.edits)
    if opts.library_dir is not None:
        from gunbu.motion import Library  # 0.5 s to import: only when a --library is given

        Library.from_dir(opts.library_dir)  # raises a one-line InputError when it is no library
