"""Bad recordings (issue 14): a damaged file, a 0-second file, silence and a constant offset each give
one ``gunbu: error:`` line and exit status 2, from the command line as from the library."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import soundfile as sf

from gunbu.errors import InputError
from gunbu.music import analyze
from gunbu.music.audio import SR


def damaged_flac(tmp_path: Path) -> Path:
    """A FLAC whose header is intact and whose middle third is overwritten with zeros."""
    good = tmp_path / "good.flac"
    sf.write(good, (np.random.default_rng(0).normal(size=SR * 5) * 0.1).astype(np.float32), SR)
    data = good.read_bytes()
    bad = tmp_path / "damaged.flac"
    bad.write_bytes(data[: len(data) // 3] + bytes(len(data) // 6) + data[len(data) // 2 :])
    return bad


def zero_seconds(tmp_path: Path) -> Path:
    p = tmp_path / "empty.wav"
    sf.write(p, np.zeros(0, np.float32), SR)
    return p


def silence(tmp_path: Path) -> Path:
    p = tmp_path / "silence.wav"
    sf.write(p, np.zeros(SR * 5, np.float32), SR)
    return p


def dc_offset(tmp_path: Path) -> Path:
    """A constant full-scale offset (what a float file of NaNs becomes in 16-bit PCM): no sound."""
    p = tmp_path / "offset.wav"
    sf.write(p, np.full(SR * 3, -0.9, np.float32), SR, subtype="PCM_16")
    return p


CASES = {
    "damaged": (damaged_flac, "damaged"),
    "zero seconds": (zero_seconds, "no samples"),
    "silence": (silence, "silent"),
    "constant offset": (dc_offset, "silent"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_recording_is_an_input_error(tmp_path: Path, case: str) -> None:
    make, words = CASES[case]
    with pytest.raises(InputError, match=words):
        analyze(make(tmp_path))


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_recording_is_one_error_line_and_exit_2(tmp_path: Path, case: str) -> None:
    make, words = CASES[case]
    path = make(tmp_path)
    proc = subprocess.run(
        [sys.executable, "-m", "gunbu", "analyze", str(path)], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gunbu: error: ") and words in lines[0], proc.stderr
    assert proc.stdout == ""
