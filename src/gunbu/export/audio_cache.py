"""The rendered sound of a MIDI song, kept in the user's cache folder (issue 16).

A studio makes many shows of one song (other dancers, seeds, styles, edits): the sound is the same
every time, and rendering it is most of a `gunbu generate` with sound (FluidSynth, about 10 s of CPU
for 4 minutes). The MP3 a render writes is kept as ``$XDG_CACHE_HOME/gunbu/sound-<key>.mp3`` under
a SHA-256 of everything that shapes its bytes: the MIDI file's bytes, the synthesiser's and the
SoundFont's files (path, size, modification time), FluidSynth's runtime version, the encoder's
module file, the render settings and the source of :mod:`gunbu.export.audio`. FluidSynth and LAME are deterministic, so a kept file
is the file a render gives. The :data:`KEEP` most recently used files are kept (about 5 MB for a
4-minute song). ``GUNBU_NO_CACHE=1`` turns it off, as for the moves' cache.
"""

from __future__ import annotations

import hashlib
import os
import shutil
from importlib.util import find_spec
from pathlib import Path

FORMAT = "gunbu.sound/1"
KEEP = 16
PREFIX = "sound-"


def cache_dir() -> Path:
    """``$XDG_CACHE_HOME/gunbu``: :func:`gunbu.motion.library.cache_dir`'s folder (not imported from
    there: that module loads scipy, and the render starts before the stages load)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "gunbu"


def _file_id(path: Path) -> str:
    st = path.stat()
    return f"{path.resolve()}\0{st.st_size}\0{st.st_mtime_ns}"


def sound_path(midi: Path, synth: str, soundfont: Path, settings: str) -> Path | None:
    """Where the render of ``midi`` with these tools and ``settings`` is kept; None when the cache
    is off or a file cannot be read."""
    if os.environ.get("GUNBU_NO_CACHE"):
        return None
    try:
        h = hashlib.sha256(f"{FORMAT}\0{settings}\0".encode())
        lame = find_spec("lameenc")
        tools = [Path(synth), soundfont] + ([Path(lame.origin)] if lame and lame.origin else [])
        for tool in tools:
            h.update(_file_id(tool).encode() + b"\0")
        spec = find_spec("gunbu.export.audio")
        if spec is None or spec.origin is None:
            return None
        h.update(Path(spec.origin).read_bytes())
        h.update(Path(midi).read_bytes())
    except OSError:
        return None
    return cache_dir() / f"{PREFIX}{h.hexdigest()[:24]}.mp3"


def fetch(kept: Path, out: Path) -> bool:
    """Copy the kept render to ``out``; False when there is none (or it cannot be copied)."""
    try:
        shutil.copyfile(kept, out)
        os.utime(kept)  # recently used: kept longest
        return True
    except OSError:
        out.unlink(missing_ok=True)
        return False


def store(rendered: Path, kept: Path) -> None:
    """Keep a copy of ``rendered`` (written whole, then moved into place) and drop the least recently
    used renders beyond :data:`KEEP`; a cache that cannot be written is skipped."""
    tmp = kept.with_name(f".{kept.name}.tmp{os.getpid()}")
    try:
        kept.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(rendered, tmp)
        os.replace(tmp, kept)
        old = sorted(kept.parent.glob(f"{PREFIX}*.mp3"), key=lambda p: p.stat().st_mtime, reverse=True)
        for p in old[KEEP:]:
            p.unlink(missing_ok=True)
    except OSError:
        pass
    finally:
        tmp.unlink(missing_ok=True)
