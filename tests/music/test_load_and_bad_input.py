"""Loading through mido and the one-line errors for bad input (never a traceback or a hang)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from midi_songs import CRASH, KICK, Track, bass, build_midi, chords, drum_groove

from gunbu.errors import InputError
from gunbu.music import analyze
from gunbu.music.load import load_midi


def test_format_0_and_format_1_give_the_same_notes(tmp_path: Path) -> None:
    tracks = [drum_groove(16), chords(16), bass(16)]
    build_midi(tracks, midi_type=0).save(tmp_path / "f0.mid")
    build_midi(tracks, midi_type=1).save(tmp_path / "f1.mid")
    a, b = load_midi(tmp_path / "f0.mid"), load_midi(tmp_path / "f1.mid")
    assert a.n_notes == b.n_notes
    assert np.allclose(np.sort(a.onset_s), np.sort(b.onset_s))
    assert np.array_equal(np.sort(a.pitch), np.sort(b.pitch))


def test_tempo_changes_move_notes_on_the_seconds_timeline(tmp_path: Path) -> None:
    t = Track("Lead", 0)
    for beat in range(8):
        t.add(beat, 0.5, 60)
    build_midi([t], tempi=[(0, 120.0), (4, 60.0)]).save(tmp_path / "t.mid")
    s = load_midi(tmp_path / "t.mid")
    # 4 beats at 0.5 s, then beats at 1 s each.
    assert np.allclose(s.onset_s, [0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0])


def test_channel_10_and_tracks_named_drums_are_drums(tmp_path: Path) -> None:
    named = Track("Drum Kit", 3)  # not channel 10, but named as drums
    named.add(0, 0.25, KICK)
    keys = Track("Piano", 0).add(0, 1, 60)
    build_midi([drum_groove(2), named, keys]).save(tmp_path / "d.mid")
    s = load_midi(tmp_path / "d.mid")
    assert s.is_drum[s.channel == 9].all()
    assert s.is_drum[s.channel == 3].all()
    assert not s.is_drum[s.channel == 0].any()


def test_overlapping_notes_of_one_pitch_close_in_order(tmp_path: Path) -> None:
    t = Track("Lead", 0)
    t.add(0, 4, 60).add(1, 1, 60)  # a second strike while the first still sounds
    build_midi([t]).save(tmp_path / "o.mid")
    s = load_midi(tmp_path / "o.mid")
    assert s.n_notes == 2
    assert (s.offset_s >= s.onset_s).all()


def expect_input_error(path: Path) -> str:
    with pytest.raises(InputError) as err:
        analyze(path)
    msg = str(err.value)
    assert "\n" not in msg and path.name in msg
    return msg


def test_a_text_file_is_not_midi(tmp_path: Path) -> None:
    p = tmp_path / "notes.mid"
    p.write_text("this is not a MIDI file\n")
    msg = expect_input_error(p)
    assert "not a MIDI file" in msg
    assert "MThd not found" not in msg and "Probably" not in msg  # plain words, not the parser's


def test_error_messages_for_bad_midi_use_no_python_wording(tmp_path: Path) -> None:
    full = tmp_path / "full.mid"
    build_midi([drum_groove(32), chords(32)]).save(full)
    for name, data in (
        ("cut.mid", full.read_bytes()[:300]),
        ("head.mid", b"MThd\x00\x00"),
        ("text.mid", b"RIFF....WAVEfmt "),
    ):
        p = tmp_path / name
        p.write_bytes(data)
        msg = expect_input_error(p)
        assert not any(
            w in msg for w in ("Error", "Traceback", "Probably", "MThd not found", "last_status")
        ), msg


def test_a_truncated_file_is_an_input_error(tmp_path: Path) -> None:
    full = tmp_path / "full.mid"
    build_midi([drum_groove(32), chords(32)]).save(full)
    p = tmp_path / "cut.mid"
    p.write_bytes(full.read_bytes()[:300])
    assert "cut short" in expect_input_error(p)


def test_a_corrupt_chunk_header_is_an_input_error(tmp_path: Path) -> None:
    full = tmp_path / "full.mid"
    build_midi([chords(8)]).save(full)
    data = bytearray(full.read_bytes())
    data[14:18] = b"XXXX"  # the first track chunk's "MTrk" tag
    p = tmp_path / "bad.mid"
    p.write_bytes(bytes(data))
    # mido may skip unknown chunks; then the file has no notes -- either way a one-line InputError
    # or a sensible analysis, never a traceback.
    try:
        analyze(p)
    except InputError as exc:
        assert "\n" not in str(exc)


def test_a_file_without_notes_says_so(tmp_path: Path) -> None:
    p = tmp_path / "empty.mid"
    build_midi([Track("Empty", 0)]).save(p)
    assert "no notes" in expect_input_error(p)


def test_a_missing_file_says_so(tmp_path: Path) -> None:
    assert "no such file" in expect_input_error(tmp_path / "missing.mid")


def test_only_drums_still_gives_a_grid_sections_and_accents(tmp_path: Path) -> None:
    d = drum_groove(64)
    d.add(32, 1, CRASH, 120)
    p = tmp_path / "drums.mid"
    build_midi([d]).save(p)
    m = analyze(p)
    assert m.n_counts >= 60
    assert np.allclose(np.diff(m.counts_s), 0.5, atol=0.02)
    assert m.sections[0].start_count == 0 and m.sections[-1].end_count == m.n_counts
    assert any("cymbal" in a.kinds for a in m.accents)


def test_a_zero_tempo_is_ignored_with_a_warning(tmp_path: Path) -> None:
    p = tmp_path / "zero.mid"
    build_midi([drum_groove(32), chords(32)], tempi=[], raw_tempi_us=[(0, 0)]).save(p)
    m = analyze(p)
    assert 110 <= m.tempo_bpm <= 130  # the MIDI default of 120 BPM
    assert any("tempo of 0" in w for w in m.extra["warnings"])


def test_a_1000_bpm_file_counts_at_a_dance_tempo(tmp_path: Path) -> None:
    p = tmp_path / "fast.mid"
    build_midi([drum_groove(512), chords(512)], tempi=[(0, 1000.0)]).save(p)
    m = analyze(p)
    assert 70 <= m.tempo_bpm <= 140


def test_a_one_second_file_gives_one_short_section(tmp_path: Path) -> None:
    p = tmp_path / "short.mid"
    build_midi([chords(2), drum_groove(2)]).save(p)
    m = analyze(p)
    assert m.n_counts >= 1
    assert len(m.sections) == 1 and m.sections[0].end_count == m.n_counts
    assert m.accents and "ending" in m.accents[-1].kinds


def test_a_nineteen_minute_file_is_analysed(tmp_path: Path) -> None:
    beats = 19 * 60 * 2
    d = Track("Drums", 9)
    for b in range(0, beats, 1):
        d.add(b, 0.25, KICK if b % 2 == 0 else 38, 100)
    p = tmp_path / "long.mid"
    build_midi([d]).save(p)
    m = analyze(p)
    assert 1130 <= m.duration_s <= 1150
    assert m.sections[-1].end_count == m.n_counts


def test_audio_files_are_routed_away_from_the_midi_loader(tmp_path: Path) -> None:
    p = tmp_path / "song.txt.mid"
    p.write_bytes(b"RIFF....WAVE")
    expect_input_error(p)


def test_running_status_and_empty_tracks_are_read(tmp_path: Path) -> None:
    # A hand-written format-1 file: an empty track, then notes using running status (the 0x90
    # status byte given once) and note-on velocity 0 as note-off.
    notes = bytes(
        [
            0x00,
            0x90,
            60,
            100,
            0x60,
            60,
            0,
            0x00,
            62,
            100,
            0x60,
            62,
            0,
            0x00,
            64,
            100,
            0x60,
            64,
            0,
            0x00,
            0xFF,
            0x2F,
            0x00,
        ]
    )
    empty = bytes([0x00, 0xFF, 0x2F, 0x00])

    def chunk(tag: bytes, body: bytes) -> bytes:
        return tag + len(body).to_bytes(4, "big") + body

    data = chunk(b"MThd", bytes([0, 1, 0, 2, 0, 96])) + chunk(b"MTrk", empty) + chunk(b"MTrk", notes)
    p = tmp_path / "running.mid"
    p.write_bytes(data)
    s = load_midi(p)
    assert list(s.pitch) == [60, 62, 64]
    assert np.allclose(s.onset_s, [0.0, 0.5, 1.0]) and np.allclose(s.offset_s - s.onset_s, 0.5)
