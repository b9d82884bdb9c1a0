"""The whole pipeline of DESIGN.md: song → music → plan → baked show → lights → output folder.

Outputs are written into a temporary folder beside the destination and moved into place only when
every step succeeded, so a failed run leaves nothing half-written.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from gunbu.demo import write_demo_song
from gunbu.destination import check_destination, show_folder
from gunbu.formats import is_audio
from gunbu.limits import recording_seconds
from gunbu.options import ShowOptions, check_options, check_song_path
from gunbu.progress import Progress

__all__ = ["ShowOptions", "check_options", "check_song_path", "generate", "generate_demo"]


def generate(song: Path, out_dir: Path | None, opts: ShowOptions, progress: Progress | None = None) -> Path:
    """Generate the show of ``song`` into ``out_dir`` (default ``out/<song name>/``); return the folder."""
    progress = progress or Progress(quiet=True)
    song = check_song_path(song)
    out_dir = Path(out_dir) if out_dir is not None else Path("out") / song.stem
    dest = check_destination(out_dir, opts.force, opts.replace, _inputs(song, opts))
    check_options(opts)
    if is_audio(song):  # a recording over the length limit is refused before the stages load
        recording_seconds(song, str(song))
    with show_folder(dest) as tmp:
        # A MIDI song's sound renders on another thread from here on (issue 16).
        from gunbu.export.audio import start_render
        from gunbu.export.sheet_file import start_sheets

        audio = start_render(song, tmp, opts)
        # The formation sheet's process loads matplotlib on the other core meanwhile (issue 16).
        sheets = start_sheets()
        try:
            # The stages take a while to import: bad input and options have been refused before it.
            from gunbu.build import build_show

            summary = build_show(song, tmp, opts, progress, audio, sheets)
        except BaseException:
            if audio is not None:
                audio.cancel()
            if sheets is not None:
                sheets.stop()
            raise
    for line in summary:
        progress.info(line)
    progress.result(f"show: {(out_dir / 'show.html').resolve()}")
    return out_dir


def _inputs(song: Path, opts: ShowOptions) -> tuple[Path, ...]:
    """The files a run reads, which --replace must not delete."""
    named = (song, opts.audio, opts.midi, opts.library_dir)
    return tuple(p for p in named if p is not None)


def generate_demo(
    name: str, out_dir: Path | None, opts: ShowOptions, progress: Progress | None = None
) -> Path:
    out_dir = Path(out_dir) if out_dir is not None else Path("out") / "demo"
    with tempfile.TemporaryDirectory(prefix="gunbu-demo-") as tmp:
        song = write_demo_song(name, Path(tmp) / f"gunbu_demo_{name}.mid")
        return generate(song, out_dir, opts, progress)
