"""Audio input (issue 10): recordings give the same gunbu.music/1 analysis as MIDI files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import soundfile as sf

from gunbu.errors import InputError
from gunbu.music import analyze
from gunbu.music.audio import SR, dance_bpm, load_recording

BPM = 100.0


def click_track(seconds: float = 24.0, bpm: float = BPM, crash_every: int = 16) -> np.ndarray:
    """Kick-like thumps on every beat, louder on bar starts, and a noisy 'crash' every 16 beats."""
    rng = np.random.default_rng(1)
    y = np.zeros(int(seconds * SR), np.float32)
    t = np.arange(int(0.12 * SR)) / SR
    thump = np.sin(2 * np.pi * 60 * t) * np.exp(-t * 30)
    crash = rng.normal(0, 1, int(0.4 * SR)) * np.exp(-np.arange(int(0.4 * SR)) / SR * 8)
    crash = np.diff(crash, prepend=0.0)  # high-passed noise: cymbal-like spectrum
    beat = 60.0 / bpm
    for k in range(int(seconds / beat)):
        i = int((0.5 + k * beat) * SR)
        if i + len(thump) >= len(y):
            break
        y[i : i + len(thump)] += (0.9 if k % 4 == 0 else 0.5) * thump
        if k % crash_every == 0 and k > 0 and i + len(crash) < len(y):
            y[i : i + len(crash)] += 0.5 * crash
    return y


@pytest.fixture(scope="module")
def click_wav(tmp_path_factory: pytest.TempPathFactory) -> Path:
    p = tmp_path_factory.mktemp("audio") / "click.wav"
    sf.write(p, click_track(), SR)
    return p


def test_count_grid_follows_the_beat_of_a_recording(click_wav: Path) -> None:
    music = analyze(click_wav)
    counts = np.asarray(music.counts_s)
    assert abs(music.tempo_bpm - BPM) < 3
    beats = 0.5 + np.arange(30) * 60.0 / BPM
    inner = counts[(counts > 2) & (counts < 20)]
    err = np.min(np.abs(inner[:, None] - beats[None, :]), axis=1)
    assert np.median(err) < 0.05


def test_cymbal_bursts_become_accents(click_wav: Path) -> None:
    music = analyze(click_wav)
    crash_s = [0.5 + k * 60.0 / BPM for k in (16, 32)]
    cymbal_times = [a.t_s for a in music.accents if "cymbal" in a.kinds]
    for t in crash_s:
        assert any(abs(t - c) < 0.2 for c in cymbal_times), (t, cymbal_times)


def test_audio_analysis_round_trips_through_the_music_document(click_wav: Path) -> None:
    from gunbu.music.model import MusicAnalysis

    music = analyze(click_wav)
    again = MusicAnalysis.from_dict(music.to_dict())
    assert again.counts_s == music.counts_s and again.sections == music.sections
    assert music.sections[0].start_count == 0 and music.sections[-1].end_count == music.n_counts


@pytest.mark.parametrize("fmt", ["flac", "ogg", "mp3"])
def test_compressed_formats_decode_to_the_same_length(tmp_path: Path, fmt: str) -> None:
    y = click_track(6.0)
    p = tmp_path / f"x.{fmt}"
    sf.write(p, y, SR)
    rec = load_recording(p)
    assert abs(rec.duration_s - 6.0) < 0.1


def test_stereo_is_mixed_down(tmp_path: Path) -> None:
    y = click_track(4.0)
    p = tmp_path / "stereo.wav"
    sf.write(p, np.stack([y, -0.5 * y], axis=1), SR)
    rec = load_recording(p)
    assert rec.y.ndim == 1 and abs(rec.duration_s - 4.0) < 0.05


def test_not_audio_is_a_clear_error(tmp_path: Path) -> None:
    p = tmp_path / "song.mp3"
    p.write_text("not an mp3 at all")
    with pytest.raises(InputError, match="not a readable audio file"):
        analyze(p)


def test_silence_is_a_clear_error(tmp_path: Path) -> None:
    p = tmp_path / "quiet.wav"
    sf.write(p, np.zeros(SR * 3, np.float32), SR)
    with pytest.raises(InputError, match="silent"):
        analyze(p)


def test_one_second_recording_gets_a_small_analysis(tmp_path: Path) -> None:
    p = tmp_path / "short.wav"
    sf.write(p, click_track(1.0), SR)
    music = analyze(p)
    assert 1 <= music.n_counts <= 4
    assert music.sections[-1].end_count == music.n_counts


def test_dance_tempo_folds_into_70_to_140() -> None:
    assert dance_bpm(180.0) == 90.0
    assert dance_bpm(60.0) == 120.0
    assert dance_bpm(100.0) == 100.0


def test_recording_with_its_midi_uses_midi_features_on_the_recordings_clock(tmp_path: Path) -> None:
    import shutil

    from gunbu.demo import write_demo_song
    from gunbu.export.audio import render_audio
    from gunbu.music import analyze_with_midi

    if shutil.which("fluidsynth") is None:
        pytest.skip("needs fluidsynth to render the recording (installed by make test)")
    midi = write_demo_song("paper2", tmp_path / "paper2.mid")
    audio = render_audio(midi, tmp_path)
    assert audio is not None
    # The 'recording' starts 1.5 s later than the MIDI: silence in front of the rendered audio.
    y, sr = sf.read(audio, dtype="float32", always_2d=True)
    late = tmp_path / "late.wav"
    sf.write(late, np.vstack([np.zeros((int(1.5 * sr), y.shape[1]), np.float32), y]), sr)
    from_midi = analyze(midi)
    both = analyze_with_midi(late, midi)
    assert [s.label for s in both.sections] == [s.label for s in from_midi.sections]
    assert [a.kinds for a in both.accents] == [a.kinds for a in from_midi.accents]
    shift = np.asarray(both.counts_s) - np.asarray(from_midi.counts_s)
    assert np.median(np.abs(shift - 1.5)) < 0.1  # the counts moved onto the recording's beats
    assert both.source == "late.wav"


def test_an_aiff_song_is_a_recording_the_viewer_plays(tmp_path: Path) -> None:
    # One list of file kinds (gunbu.formats): an AIFF song is analysed as a recording and its own sound
    # goes to the viewer (re-encoded, browsers do not play AIFF), never to the MIDI synthesiser.
    import json

    from gunbu.pipeline import ShowOptions, generate

    song = tmp_path / "song.aiff"
    sf.write(song, click_track(12.0), SR, format="AIFF")
    out = generate(song, tmp_path / "show", ShowOptions(dancers=2, lights=False))
    doc = json.loads((out / "show.json").read_text(encoding="utf-8"))
    assert doc["music"]["source"] == song.name and abs(doc["music"]["tempo_bpm"] - BPM) < 3
    assert doc["audio"] is not None and doc["audio"]["file"] == "audio.mp3"
    heard = sf.info(out / "audio.mp3")
    assert abs(heard.duration - 12.0) < 0.6, "the recording itself, not a rendering of something else"


def test_counts_stay_on_the_beat_through_a_tempo_change(tmp_path: Path) -> None:
    # 100 BPM for 20 s, then 112 BPM: the DP follows the local tempo instead of drifting off.
    a, b = click_track(20.0, 100.0), click_track(20.0, 112.0)
    p = tmp_path / "step.wav"
    sf.write(p, np.concatenate([a, b]), SR)
    counts = np.asarray(analyze(p).counts_s)
    clicks = np.concatenate([0.5 + np.arange(32) * 0.6, 20.0 + 0.5 + np.arange(36) * 60 / 112])
    clicks = clicks[(clicks > 2.0) & (clicks < 38.0)]
    miss = np.array([np.min(np.abs(counts - c)) for c in clicks])
    assert np.mean(miss < 0.05) > 0.9, np.round(miss, 2)


def test_the_recording_path_does_not_load_librosas_beat_module(click_wav: Path) -> None:
    # Its numba kernels cost ~2.5 s CPU to load: the counts come from gunbu.music.grid's DP.
    import subprocess
    import sys

    code = "import sys; from gunbu.music import analyze; analyze(sys.argv[1]); print('librosa.beat' in sys.modules)"
    out = subprocess.run(
        [sys.executable, "-c", code, str(click_wav)], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip().splitlines()[-1] == "False"


def _tones_and_hats(seconds: float, hats: bool) -> np.ndarray:
    """A piano-like chord struck on every beat (decaying harmonics up to 2 kHz), with or without a
    hi-hat (high-passed noise) on every beat."""
    rng = np.random.default_rng(2)
    y = np.zeros(int(seconds * SR), np.float32)
    t = np.arange(int(0.5 * SR)) / SR
    tone = sum(np.sin(2 * np.pi * f * t) / (1 + k) for k, f in enumerate((262, 330, 392, 524, 784, 1568)))
    tone = tone * np.exp(-t * 5)
    hat = np.diff(rng.normal(0, 1, int(0.05 * SR)), n=2, prepend=[0.0, 0.0]) * np.exp(
        -np.arange(int(0.05 * SR)) / SR * 60
    )
    beat = 60.0 / BPM
    for k in range(int(seconds / beat) - 1):
        i = int((0.5 + k * beat) * SR)
        y[i : i + len(tone)] += 0.3 * tone
        if hats:
            y[i : i + len(hat)] += 0.15 * hat
    return y


def test_the_drive_of_a_recording_hears_the_drum_kit(tmp_path: Path) -> None:
    drives = {}
    for hats in (False, True):
        p = tmp_path / f"hats{hats}.wav"
        sf.write(p, _tones_and_hats(20.0, hats), SR)
        drives[hats] = analyze(p).drive
    assert drives[False] is not None and drives[False] < 0.3  # chords alone: no drum kit
    assert drives[True] is not None and drives[True] > 0.8  # a hi-hat on every count
