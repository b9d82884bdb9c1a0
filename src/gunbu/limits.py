"""The limits of what Gunbu reads (issue 17), in one place for every path a song comes in by:
a MIDI file, a recording as SONG, and a recording given with ``--audio``.

A song longer than :data:`MAX_SONG_S` is refused before any heavy work, from the MIDI file's tempo
map and last event or from the recording's header. This module is light (soundfile is imported only
when a recording is checked), so the checks of a run cost a fraction of a second.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from gunbu.errors import InputError

MAX_SONG_MINUTES = 20.0  # every song; a longer one is cut out first (README "Limits")
MAX_SONG_S = MAX_SONG_MINUTES * 60.0
MIN_RECORDING_S = 0.5  # too short to hold a beat
SILENCE_DBFS = -60.0  # a recording whose peak is below this holds nothing to dance to
_SCAN_BLOCK_FRAMES = 1 << 18


def too_long(what: str, seconds: float) -> InputError:
    """The one refusal of a song over the limit, whatever the path it came in by."""
    length = f"{seconds / 3600:.1f} hours" if seconds >= 3600 else f"{seconds / 60:.0f} minutes"
    return InputError(
        f"{what}: the song lasts {length}; Gunbu makes shows of songs up to "
        f"{MAX_SONG_MINUTES:.0f} minutes, cut the song out first"
    )


@contextmanager
def native_stderr_silenced() -> Iterator[None]:
    """Silence what C libraries print on file descriptor 2 (libmpg123's "[src/libmpg123/…] error"
    for an .mp3 that is not one): Gunbu reports the problem in its own one line."""
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError):  # no real stderr (an embedding host): nothing to silence
        yield
        return
    try:
        with open(os.devnull, "wb") as devnull:
            os.dup2(devnull.fileno(), 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def recording_seconds(path: Path, what: str) -> float:
    """The length a recording's header gives, refused when it holds no samples or is over the limit.

    libsndfile reads the header (wav, flac, ogg, aiff, mp3); for what it cannot read (m4a, aac)
    librosa asks audioread/ffmpeg. Raises InputError for an unreadable file.
    """
    import soundfile as sf  # 0.25 s to import: only when a recording is given

    try:
        with native_stderr_silenced():
            info = sf.info(str(path))
        frames, rate = int(info.frames), float(info.samplerate)
    except Exception:
        seconds = _duration_by_librosa(path, what)
    else:
        if frames <= 0 or rate <= 0:
            raise InputError(f"{what}: the audio file holds no samples")
        seconds = frames / rate
    if not math.isfinite(seconds) or seconds <= 0:
        raise InputError(f"{what}: the audio file holds no samples")
    if seconds > MAX_SONG_S:
        raise too_long(what, seconds)
    return seconds


def _duration_by_librosa(path: Path, what: str) -> float:
    import warnings

    try:
        import librosa  # seconds to import: only for a file libsndfile cannot read

        with warnings.catch_warnings(), native_stderr_silenced():
            warnings.simplefilter("ignore")
            return float(librosa.get_duration(path=str(path)))
    except Exception:
        raise InputError(
            f"{what}: not a readable audio file; give a wav, mp3, ogg, flac or aiff recording"
        ) from None


def check_samples(what: str, seconds: float, peak: float, finite: bool) -> None:
    """The checks of the decoded sound, the same for SONG and --audio."""
    if not finite:
        raise InputError(f"{what}: the audio holds invalid samples (NaN or infinity)")
    if seconds < MIN_RECORDING_S:
        raise InputError(f"{what}: the recording is only {seconds:.2f} s long; give at least a few seconds")
    if peak <= 10 ** (SILENCE_DBFS / 20):
        raise InputError(
            f"{what}: the recording is silent (peak below {SILENCE_DBFS:.0f} dBFS); nothing to dance to"
        )


def check_recording(path: Path, what: str) -> float:
    """A recording given with --audio, checked as the SONG path checks one: the header's length
    first, then its samples in blocks (length, silence, NaN) without holding them. Returns seconds."""
    seconds = recording_seconds(path, what)
    import numpy as np  # only when a recording is checked: 'gunbu --help' loads no numpy
    import soundfile as sf

    try:
        frames, peak, finite = 0, 0.0, True
        with native_stderr_silenced(), sf.SoundFile(str(path)) as f:
            rate = float(f.samplerate)
            for block in f.blocks(blocksize=_SCAN_BLOCK_FRAMES, dtype="float32", always_2d=True):
                frames += len(block)
                if frames > MAX_SONG_S * rate:
                    raise too_long(what, frames / rate)
                finite = finite and bool(np.isfinite(block).all())
                if len(block):
                    peak = max(peak, float(np.nanmax(np.abs(block))))
    except InputError:
        raise
    except Exception:  # libsndfile cannot decode it: audioread/ffmpeg can (m4a), the header was read
        return seconds
    check_samples(what, frames / rate, peak, finite)
    return frames / rate
