"""One length limit for every way a song comes in (issue 17): MIDI, a recording as SONG, --audio.

Each case is refused fast, before any heavy work, with one line on stderr and exit status 2.
"""

from __future__ import annotations

import re
import struct
import subprocess
import sys
import time
from pathlib import Path

import mido
import numpy as np
import pytest
import soundfile as sf
from midi_songs import KICK, Track, build_midi, chords, drum_groove

from gunbu.cli import main
from gunbu.errors import InputError
from gunbu.limits import MAX_SONG_S, check_recording, recording_seconds
from gunbu.music.load import load_midi


def refused(capfd: pytest.CaptureFixture[str], *argv: str, within_s: float = 10.0) -> str:
    """Run the command line; it must exit 2 with exactly one ``gunbu: error:`` line, quickly (in CPU
    seconds: the machine running the tests may be busy)."""
    t0 = time.process_time()
    code = main(list(argv))
    took = time.process_time() - t0
    err = capfd.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("gunbu: error: "), err
    assert took < within_s, f"refused after {took:.1f} s"
    return err


def test_a_three_hour_midi_with_a_note_every_beat_is_refused_at_once(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    d = Track("Drums", 9)
    for b in range(3 * 3600 * 2):
        d.add(b, 0.25, KICK)
    p = tmp_path / "three_hours.mid"
    build_midi([d]).save(p)
    err = refused(capfd, "generate", str(p), "--out", str(tmp_path / "out"), "-q")
    assert "3.0 hours" in err and "20 minutes" in err
    assert not (tmp_path / "out").exists()


def test_two_notes_three_hours_apart_are_refused(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    t = Track("Lead", 0).add(0, 1, 60).add(3 * 3600 * 2, 1, 62)
    p = tmp_path / "apart.mid"
    build_midi([t]).save(p)
    refused(capfd, "analyze", str(p))


def test_the_slowest_tempo_a_file_can_hold_is_refused_when_it_makes_the_song_long(tmp_path: Path) -> None:
    p = tmp_path / "slow.mid"
    build_midi([chords(200)], tempi=[], raw_tempi_us=[(0, 0xFFFFFF)]).save(p)  # 16.8 s a beat
    t0 = time.monotonic()
    with pytest.raises(InputError, match="56 minutes"):
        load_midi(p)
    assert time.monotonic() - t0 < 5


def test_a_late_end_of_track_counts_as_the_song_s_end(tmp_path: Path) -> None:
    mid = build_midi([chords(8), drum_groove(8)])
    mid.tracks[-1].insert(len(mid.tracks[-1]) - 1, mido.MetaMessage("marker", text="x", time=480 * 2 * 1300))
    p = tmp_path / "late.mid"
    mid.save(p)
    with pytest.raises(InputError, match="20 minutes"):
        load_midi(p)


def test_notes_all_at_time_zero_give_one_line_at_most(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    t = Track("Lead", 0)
    for pitch in range(40, 80):
        t.add(0, 0.0, pitch)
    p = tmp_path / "zero.mid"
    build_midi([t]).save(p)
    # A real process: pytest would catch the warnings before they reach stderr.
    run = subprocess.run(
        [sys.executable, "-m", "gunbu.cli", "-q", "analyze", str(p)], capture_output=True, text=True
    )
    assert run.stderr.count("\n") == (1 if run.returncode else 0), run.stderr
    assert "Warning" not in run.stderr


def wav(path: Path, seconds: float, rate: int = 1000, amplitude: float = 0.5) -> Path:
    noise = np.random.default_rng(0).uniform(-amplitude, amplitude, int(seconds * rate))
    sf.write(path, noise.astype(np.float32), rate, subtype="PCM_16")
    return path


def lying_wav(path: Path) -> Path:
    """One second of sound under a header that claims 2 GB of it."""
    body = (np.random.default_rng(1).uniform(-0.5, 0.5, 8000) * 32767).astype("<i2").tobytes()
    fmt = struct.pack("<HHIIHH", 1, 1, 8000, 16000, 2, 16)
    data = b"fmt " + struct.pack("<I", 16) + fmt + b"data" + struct.pack("<I", 2**31) + body
    path.write_bytes(b"RIFF" + struct.pack("<I", 2**31 + 36) + b"WAVE" + data)
    return path


@pytest.fixture(scope="module")
def song(tmp_path_factory: pytest.TempPathFactory) -> Path:
    p = tmp_path_factory.mktemp("song") / "song.mid"
    build_midi([chords(32), drum_groove(32)]).save(p)
    return p


@pytest.mark.parametrize(
    ("make", "why"),
    [
        (lambda p: wav(p, 25 * 60), "25 minutes"),
        (lambda p: wav(p, 0.0), "no samples"),
        (lambda p: wav(p, 10.0, amplitude=0.0), "silent"),
        (lambda p: wav(p, 0.2), "only 0.20 s"),
    ],
    ids=["25 minutes of noise", "0 samples", "silence", "0.2 s"],
)
def test_audio_is_checked_the_same_as_song_and_as_audio(
    make, why: str, song: Path, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:  # noqa: ANN001
    rec = make(tmp_path / "rec.wav")
    as_song = refused(capfd, "analyze", str(rec))
    as_audio = refused(capfd, "generate", str(song), "--audio", str(rec), "--out", str(tmp_path / "o"), "-q")
    assert re.search(why, as_song) and re.search(why, as_audio), (as_song, as_audio)
    assert as_audio.replace(f"--audio {rec}", str(rec)) == as_song
    assert not (tmp_path / "o").exists()


def test_a_text_file_named_mp3_gives_one_line(
    song: Path, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    fake = tmp_path / "song.mp3"
    fake.write_text("this is not an mp3\n" * 200)
    refused(capfd, "analyze", str(fake))
    refused(capfd, "generate", str(song), "--audio", str(fake), "--out", str(tmp_path / "o"))


def test_a_recording_inside_the_limit_passes_the_check(tmp_path: Path) -> None:
    assert check_recording(wav(tmp_path / "ok.wav", 3.0), "x") == pytest.approx(3.0)
    assert MAX_SONG_S == 1200


def test_a_header_that_claims_2_gb_is_measured_by_its_samples(tmp_path: Path) -> None:
    rec = lying_wav(tmp_path / "lying.wav")
    assert recording_seconds(rec, "x") <= MAX_SONG_S  # libsndfile clamps to the data there is
    assert check_recording(rec, "x") == pytest.approx(1.0)
