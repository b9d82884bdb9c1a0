"""The options of one show and the checks of the files they name (light: no stage is imported)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from gunbu.errors import InputError
from gunbu.formats import AUDIO_NAMES, is_audio


@dataclass(frozen=True)
class ShowOptions:
    dancers: int = 5
    seed: int = 0
    fps: int = 30
    lights: bool = True
    library_dir: Path | None = None
    audio: Path | None = None
    audio_offset_s: float = 0.0
    no_audio: bool = False
    midi: Path | None = None
    stage: tuple[float, float] | None = None  # (width, depth) in metres; None: gunbu.stage.Stage's
    explain: bool = False
    force: bool = False
    render_audio: bool = True  # benchmarks switch the synthesiser off
    characters: tuple[Path, ...] = ()  # VRM models the viewer dresses the dancers in (export.characters)
    names: tuple[str, ...] = ()  # dancers' names for the viewer's tags (show.json dancers[].name)


def check_song_path(song: Path) -> Path:
    song = Path(song)
    if not song.exists():
        raise InputError(f"{song}: no such file; give the path of a MIDI or audio file")
    if song.is_dir():
        raise InputError(f"{song}: is a folder, not a song; give the path of a MIDI or audio file")
    return song


def check_options(opts: ShowOptions) -> None:
    """Check the files that options name before any work, so a typo fails in a second, not after."""
    if opts.audio is not None and not opts.no_audio:
        audio = check_song_path(opts.audio)
        if not is_audio(audio):
            raise InputError(f"--audio {audio}: not an audio file name (give {AUDIO_NAMES})")
        try:
            import soundfile  # 0.25 s to import: only when a recording is given with --audio

            soundfile.info(str(audio))
        except Exception:
            raise InputError(
                f"--audio {audio}: not a readable recording; give a wav, mp3, ogg, flac or aiff file"
            ) from None
    if opts.midi is not None:
        check_song_path(opts.midi)
    if opts.characters:
        from gunbu.export.characters import read_character

        for path in opts.characters:  # a wrong model fails now, not after the show is built
            read_character(path)
    if len(opts.names) > opts.dancers or any(not n or len(n) > 24 for n in opts.names):
        raise InputError(
            f"--names: give at most {opts.dancers} names of 1 to 24 characters, separated by commas"
        )
    if opts.library_dir is not None:
        from gunbu.motion import Library  # 0.5 s to import: only when a --library is given

        Library.from_dir(opts.library_dir)  # raises a one-line InputError when it is no library
