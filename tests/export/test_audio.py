"""Audio: FluidSynth renders the MIDI to MP3 within the size budget, or the show goes silent."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

from gunbu.export import audio, render_audio
from gunbu.options import ShowOptions

# Issue 8: at most 6 MB for 4 minutes of music.
BYTES_PER_SECOND_BUDGET = 6_000_000 / 240.0


@pytest.fixture(scope="module")
def demo_midi(tmp_path_factory) -> Path:
    from gunbu.demo import write_demo_song

    return write_demo_song("paper1", tmp_path_factory.mktemp("song") / "paper1.mid")


def test_rendered_audio_fits_the_size_budget_and_lasts_the_song(demo_midi: Path, tmp_path: Path) -> None:
    if audio.find_synthesizer() is None or audio.find_soundfont() is None:
        pytest.skip(
            "needs fluidsynth and a General MIDI SoundFont (apt install fluidsynth fluid-soundfont-gm)"
        )
    import soundfile as sf

    from gunbu.music import analyze

    out = render_audio(demo_midi, tmp_path)
    assert out is not None and out.name == "audio.mp3"
    info = sf.info(str(out))
    song_s = analyze(demo_midi).duration_s
    assert song_s - 0.5 < info.duration < song_s + 4.0  # the synth's release tail may ring on
    assert out.stat().st_size <= BYTES_PER_SECOND_BUDGET * info.duration


def test_without_a_synthesiser_the_show_is_silent_with_a_note(
    demo_midi: Path, tmp_path: Path, monkeypatch, capsys
) -> None:
    monkeypatch.setattr(shutil, "which", lambda _name: None)
    assert render_audio(demo_midi, tmp_path) is None
    assert "FluidSynth" in capsys.readouterr().err
    assert not (tmp_path / "audio.mp3").exists()


def test_without_a_soundfont_the_show_is_silent(demo_midi: Path, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setenv("GUNBU_SOUNDFONT", str(tmp_path / "missing.sf2"))
    notes = []
    progress = type("P", (), {"info": lambda self, text: notes.append(text)})()
    assert render_audio(demo_midi, tmp_path, progress=progress) is None
    assert notes and "SoundFont" in notes[0]


def test_a_broken_midi_file_gives_silence_not_a_crash(tmp_path: Path) -> None:
    if audio.find_synthesizer() is None or audio.find_soundfont() is None:
        pytest.skip("needs fluidsynth and a General MIDI SoundFont")
    bad = tmp_path / "bad.mid"
    bad.write_bytes(b"this is not a MIDI file")
    assert render_audio(bad, tmp_path, progress=type("P", (), {"info": lambda self, t: None})()) is None
    assert not (tmp_path / "audio.mp3").exists()


def _short_midi(path: Path, seconds: float = 6.0) -> Path:
    import mido

    mid = mido.MidiFile(ticks_per_beat=480)
    track = mido.MidiTrack()
    mid.tracks.append(track)
    track.append(mido.MetaMessage("set_tempo", tempo=500_000))
    for _ in range(int(seconds * 2)):
        track += [mido.Message("note_on", note=60, velocity=100, time=0)]
        track += [mido.Message("note_off", note=60, velocity=0, time=480)]
    mid.save(path)
    return path


def _needs_synth() -> None:
    if audio.find_synthesizer() is None or audio.find_soundfont() is None:
        pytest.skip("needs fluidsynth and a General MIDI SoundFont (installed by make test)")


@pytest.mark.parametrize("gain", [8.0, 0.002])
def test_a_clipping_or_very_quiet_render_is_rendered_again_to_the_peak_level(
    gain: float, tmp_path: Path, monkeypatch
) -> None:
    _needs_synth()
    import numpy as np
    import soundfile as sf

    monkeypatch.setattr(audio, "STREAM_GAIN", gain)
    runs = []
    popen = audio.subprocess.Popen

    def counted(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        runs.append(args)
        return popen(*args, **kwargs)

    monkeypatch.setattr(audio.subprocess, "Popen", counted)
    out = render_audio(_short_midi(tmp_path / "s.mid"), tmp_path)
    assert out is not None
    assert len(runs) == 1  # the first render's samples are encoded again, not synthesised again
    y, _ = sf.read(str(out), dtype="float32")
    peak_dbfs = 20 * np.log10(np.abs(y).max())
    assert abs(peak_dbfs - audio.PEAK_DBFS) < 1.0  # MP3 moves the peak a little, not 18 dB


def test_the_silent_tail_is_cut(tmp_path: Path) -> None:
    _needs_synth()
    import soundfile as sf

    out = render_audio(_short_midi(tmp_path / "s.mid", seconds=6.0), tmp_path)
    assert out is not None
    # 6 s of notes, then the release and TAIL_S: FluidSynth alone plays on for seconds of silence.
    assert 6.0 < sf.info(str(out)).duration < 8.0


def test_a_cancelled_render_stops_the_synthesiser_and_leaves_no_file(tmp_path: Path) -> None:
    _needs_synth()
    job = audio.MidiRender(_short_midi(tmp_path / "s.mid", seconds=120.0), tmp_path / "audio.mp3")
    job.cancel()
    assert not job._thread.is_alive()
    assert job._proc is None or job._proc.poll() is not None
    assert job.result() is None and not (tmp_path / "audio.mp3").exists()


def test_only_a_midi_song_with_sound_starts_a_render(tmp_path: Path) -> None:
    from gunbu.options import ShowOptions

    song = _short_midi(tmp_path / "s.mid")
    assert audio.start_render(song, tmp_path, ShowOptions(no_audio=True)) is None
    assert audio.start_render(song, tmp_path, ShowOptions(render_audio=False)) is None
    assert audio.start_render(tmp_path / "song.wav", tmp_path, ShowOptions()) is None


def test_the_show_s_render_runs_in_a_second_process_and_a_cancel_stops_it(
    tmp_path: Path, monkeypatch
) -> None:
    """start_render's render (LAME holds the interpreter lock: not on a thread of the show's process)."""
    _needs_synth()
    monkeypatch.setenv("GUNBU_NO_CACHE", "1")  # rendered, not copied from an earlier run's render
    import soundfile as sf

    song = _short_midi(tmp_path / "s.mid", seconds=6.0)
    job = audio.start_render(song, tmp_path, ShowOptions())
    assert job is not None and job.own_process
    out = job.result()
    assert out == tmp_path / "audio.mp3" and 6.0 < sf.info(str(out)).duration < 8.0
    assert job._proc is not None and job._proc.args[0] == sys.executable

    (tmp_path / "l").mkdir()
    long = audio.start_render(_short_midi(tmp_path / "l.mid", seconds=120.0), tmp_path / "l", ShowOptions())
    assert long is not None
    long.cancel()
    assert not long._thread.is_alive() and long.result() is None
    assert long._proc is None or long._proc.poll() is not None


def test_a_song_rendered_before_is_copied_from_the_cache_and_a_changed_one_is_rendered(
    tmp_path: Path, monkeypatch
) -> None:
    _needs_synth()
    from gunbu.export import audio_cache

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.delenv("GUNBU_NO_CACHE", raising=False)
    song = _short_midi(tmp_path / "s.mid", seconds=4.0)
    for name in ("a", "b", "c"):
        (tmp_path / name).mkdir()
    first = audio.start_render(song, tmp_path / "a", ShowOptions())
    assert first is not None and first.result() is not None and not first.from_cache
    assert len(list((tmp_path / "cache" / "gunbu").glob("sound-*.mp3"))) == 1

    def no_render(self: audio.MidiRender) -> None:
        raise AssertionError("rendered again")

    with monkeypatch.context() as m:
        m.setattr(audio.MidiRender, "_render_song", no_render)
        again = audio.start_render(song, tmp_path / "b", ShowOptions())
        assert again is not None and again.result() == tmp_path / "b" / "audio.mp3" and again.from_cache
    assert (tmp_path / "b" / "audio.mp3").read_bytes() == (tmp_path / "a" / "audio.mp3").read_bytes()

    changed = _short_midi(tmp_path / "s.mid", seconds=5.0)  # same name, other notes: another key
    third = audio.start_render(changed, tmp_path / "c", ShowOptions())
    assert third is not None and third.result() is not None and not third.from_cache

    monkeypatch.setattr(audio_cache, "KEEP", 1)  # only the most recently used render stays
    audio_cache.store(tmp_path / "c" / "audio.mp3", audio_cache.cache_dir() / "sound-x.mp3")
    assert [p.name for p in audio_cache.cache_dir().glob("sound-*.mp3")] == ["sound-x.mp3"]

    monkeypatch.setenv("GUNBU_NO_CACHE", "1")
    assert audio_cache.sound_path(song, "fluidsynth", song, "") is None
