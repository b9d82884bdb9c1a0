"""The whole pipeline of DESIGN.md: song → music → plan → baked show → lights → output folder.

Outputs are written into a temporary folder beside the destination and moved into place only when
every step succeeded, so a failed run leaves nothing half-written.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from gunbu.demo import write_demo_song
from gunbu.errors import InputError
from gunbu.options import ShowOptions, check_options, check_song_path
from gunbu.progress import Progress

__all__ = ["ShowOptions", "check_options", "check_song_path", "generate", "generate_demo"]


def _prepare_destination(out_dir: Path, force: bool) -> None:
    if out_dir.exists():
        if not out_dir.is_dir():
            raise InputError(f"{out_dir}: exists and is not a folder; choose another --out")
        if any(out_dir.iterdir()) and not (out_dir / "show.json").exists() and not force:
            raise InputError(
                f"{out_dir}: exists and is not a Gunbu show; choose another --out or add --force"
            )


def _move_into_place(tmp: Path, out_dir: Path) -> None:
    if out_dir.exists():
        old = out_dir.with_name(out_dir.name + ".old-" + str(os.getpid()))
        out_dir.rename(old)
        tmp.rename(out_dir)
        shutil.rmtree(old, ignore_errors=True)
    else:
        tmp.rename(out_dir)


def generate(song: Path, out_dir: Path | None, opts: ShowOptions, progress: Progress | None = None) -> Path:
    """Generate the show of ``song`` into ``out_dir`` (default ``out/<song name>/``); return the folder."""
    progress = progress or Progress(quiet=True)
    song = check_song_path(song)
    out_dir = Path(out_dir) if out_dir is not None else Path("out") / song.stem
    _prepare_destination(out_dir, opts.force)
    check_options(opts)
    try:
        out_dir.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.tmp-", dir=out_dir.parent))
    except OSError as exc:
        raise InputError(
            f"{out_dir}: cannot write the show there ({exc.strerror or exc}); choose another --out"
        ) from None
    umask = os.umask(0)
    os.umask(umask)
    tmp.chmod(0o777 & ~umask)  # mkdtemp makes 0700; the show folder is an ordinary folder
    # A MIDI song's sound renders on another thread from here on (issue 16).
    from gunbu.export.audio import start_render

    audio = start_render(song, tmp, opts)
    try:
        # The stages take a while to import: bad input and options have been refused before it.
        from gunbu.build import build_show

        summary = build_show(song, tmp, opts, progress, audio)
        _move_into_place(tmp, out_dir)
    except BaseException:
        if audio is not None:
            audio.cancel()
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    for line in summary:
        progress.info(line)
    progress.result(f"show: {(out_dir / 'show.html').resolve()}")
    return out_dir


def generate_demo(
    name: str, out_dir: Path | None, opts: ShowOptions, progress: Progress | None = None
) -> Path:
    out_dir = Path(out_dir) if out_dir is not None else Path("out") / "demo"
    with tempfile.TemporaryDirectory(prefix="gunbu-demo-") as tmp:
        song = write_demo_song(name, Path(tmp) / f"gunbu_demo_{name}.mid")
        return generate(song, out_dir, opts, progress)
