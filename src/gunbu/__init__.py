"""Gunbu (群舞): turn a song into a group dance show.

The one object most users hold is the music analysis::

    >>> import gunbu
    >>> music = gunbu.analyze("song.mid")      # doctest: +SKIP
    >>> music.tempo_bpm, [s.label for s in music.sections]  # doctest: +SKIP
"""

from __future__ import annotations

from typing import Any

from gunbu.errors import DataError, GunbuError, InputError


def __getattr__(name: str) -> Any:
    """``__version__`` read from the installation on first use (PEP 562): importlib.metadata takes a
    tenth of a second to load, and a process that draws a sheet or reads a plan needs no version."""
    if name != "__version__":
        raise AttributeError(f"module 'gunbu' has no attribute {name!r}")
    from importlib.metadata import PackageNotFoundError, version

    try:
        value = version("gunbu")
    except PackageNotFoundError:  # running from a source tree without installation
        value = "0.0.0"
    globals()["__version__"] = value
    return value


def analyze(path):  # noqa: ANN001, ANN201 - thin re-export, typed in gunbu.music
    """Analyse a song; see :func:`gunbu.music.analyze`."""
    # gunbu.music takes over a second to import; 'gunbu --help' and --version import this package.
    from gunbu.music import analyze as _analyze

    return _analyze(path)


__all__ = ["DataError", "GunbuError", "InputError", "__version__", "analyze"]
