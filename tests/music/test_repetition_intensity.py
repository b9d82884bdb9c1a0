"""Repetition patterns (METHOD §3.2(2)) and intensity per count."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
from midi_songs import KICK, SNARE, Track, chords, drum_groove

from gunbu.music import analyze


def test_a_repeated_four_count_drum_pattern_is_found_with_its_hits(write_midi: Callable[..., Path]) -> None:
    d = Track("Drums", 9)
    pattern = [(0, KICK), (0.75, KICK), (1, SNARE), (2.5, KICK), (3, SNARE)]
    for rep in range(4):
        for off, note in pattern:
            d.add(32 + 4 * rep + off, 0.25, note, 100)
    m = analyze(write_midi("rep.mid", [chords(48), d]))
    reps = [r for r in m.repetitions if r.part == "rhythm"]
    assert len(reps) == 1
    r = reps[0]
    assert r.unit_counts == 4 and r.occurrences == (32, 36, 40, 44)
    assert r.hits == (0.0, 0.75, 1.0, 2.5, 3.0)


def test_a_figure_restated_a_step_higher_is_a_melodic_repetition(write_midi: Callable[..., Path]) -> None:
    lead = Track("Melody", 2)
    scale = [60, 62, 64, 65, 67, 69, 71, 72, 74, 76]
    for rep in range(4):
        s0 = 4 * rep
        for off, ln, deg in ((0, 0.5, 0), (0.5, 0.5, 1), (1, 1, 2), (2, 1.5, 4)):
            lead.add(s0 + off, ln, scale[rep + deg], 80)
    for b in range(16, 48, 3):  # then a line that does not repeat
        lead.add(b, 1 + (b % 2), 70 + (b * 5) % 11, 80)
    m = analyze(write_midi("seq.mid", [lead, chords(48, vel=50)]))
    mel = [r for r in m.repetitions if r.part == "melody"]
    assert mel and mel[0].occurrences == (0, 4, 8, 12) and mel[0].unit_counts == 4


def test_a_through_composed_song_without_drums_has_no_repetition(write_midi: Callable[..., Path]) -> None:
    lead = Track("Melody", 2)
    rng = np.random.default_rng(3)
    t = 0.0
    while t < 64:
        ln = float(rng.choice([0.5, 1, 1.5, 2]))
        lead.add(t, ln, int(rng.integers(62, 80)), 80)
        t += ln
    pad = Track("Pad", 0)
    for b in range(0, 64, 8):
        pad.add(b, 8, 48 + b % 12, 50)
    m = analyze(write_midi("free.mid", [lead, pad]))
    assert m.repetitions == ()


def test_intensity_is_higher_where_the_music_is_louder_and_busier(write_midi: Callable[..., Path]) -> None:
    quiet = chords(32, vel=40)
    loud = chords(32, start=32, vel=110)
    m = analyze(write_midi("int.mid", [quiet, loud, drum_groove(32, start=32)]))
    x = np.array(m.intensity)
    assert len(x) == m.n_counts and x.min() >= 0 and x.max() <= 1
    assert x[36:60].mean() > x[4:28].mean() + 0.3


def test_the_drive_is_the_share_of_counts_a_drum_kit_plays(write_midi: Callable[..., Path]) -> None:
    # Loud piano chords alone: intensity reaches 1 (it is the song's own scale), the drive is 0.
    ballad = analyze(write_midi("ballad.mid", [chords(64, vel=110)]))
    assert max(ballad.intensity) > 0.9 and ballad.drive == 0.0
    # The same chords with a groove entering half-way: drums on about half of the counts.
    half = analyze(write_midi("half.mid", [chords(64, vel=110), drum_groove(32, start=32)]))
    assert half.drive is not None and 0.4 <= half.drive <= 0.6
    # A shaker or a crash alone does not keep a beat: not counted.
    perc = Track("Perc", 9)
    for b in range(0, 64, 4):
        perc.add(b, 0.25, 49, 100)
    assert analyze(write_midi("perc.mid", [chords(64), perc])).drive == 0.0
