"""Issue 14's chorus rules, each on a small song or section plan written here: the melody is the
voice-like line, the chorus is the sung family that returns, and a sung segment right after a chorus,
no lower and about as full, continues it."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
from midi_songs import Track

from gunbu.music.load import load_midi
from gunbu.music.repetition import melody_track
from gunbu.music.structure import label_sections


def test_the_melody_is_the_sung_line_not_a_high_riff_or_a_bass(write_midi: Callable[..., Path]) -> None:
    beats = 64
    riff = Track("Lead synth", channel=1)  # an octave higher, a repeated 16th figure the whole song
    for k in range(beats * 4):
        riff.add(k / 4, 0.1, 84 + (0, 7)[k % 2], 80)
    voice = Track("Voice", channel=2)  # legato phrases, an octave of range, rests between phrases
    tune = [60, 62, 64, 67, 69, 67, 64, 62, 60, 64, 65, 67, 72, 71, 69, 67]
    for phrase in range(0, beats, 8):
        for i, p in enumerate(tune[(phrase // 8) % 2 * 8 :][:6]):
            voice.add(phrase + i, 0.9, p, 90)
    low = Track("Bass", channel=3)  # monophonic and always there, but below a voice's register
    for b in range(beats):
        low.add(b, 0.9, 36 + (0, 5, 7, 3)[b % 4], 90)
    path = write_midi("three_lines.mid", [riff, voice, low])
    score = load_midi(path)
    names = score.track_names
    assert names[melody_track(score)] == "Voice"


def _plan(parts: list[tuple[int, int, float, float, float]]) -> tuple[np.ndarray, ...]:
    """(cluster, length, energy, sung share, register) per segment."""
    a = np.array(parts, dtype=float)
    return a[:, 0].astype(int), a[:, 1].astype(int), a[:, 2], a[:, 3:5]


def test_a_returning_instrumental_riff_is_not_the_chorus() -> None:
    # intro riff R, verse V, chorus C, riff R, verse V, chorus C, riff R, riff R: the riff family has
    # more segments and is as loud, but it is never sung; the chorus is.
    clusters, lengths, energy, lead = _plan(
        [
            (0, 8, 0.8, 0.0, 0.0),
            (1, 8, 0.6, 0.9, -2.0),
            (2, 8, 0.9, 1.0, 2.0),
            (0, 8, 0.8, 0.0, 0.0),
            (1, 8, 0.6, 0.9, -2.0),
            (2, 8, 0.9, 1.0, 2.0),
            (0, 8, 0.85, 0.0, 0.0),
            (0, 8, 0.85, 0.0, 0.0),
        ]
    )
    without = label_sections(clusters, lengths, energy, 4)
    with_lead = label_sections(clusters, lengths, energy, 4, lead)
    assert without[3] == "chorus" and without[2] != "chorus"  # the repeat count alone picks the riff
    assert [i for i, x in enumerate(with_lead) if x == "chorus"] == [2, 5]


def test_the_second_phrase_of_a_chorus_continues_it_but_a_verse_after_it_does_not() -> None:
    # verse, chorus A, chorus B (its own family, sung high and loud), verse, chorus A, interlude
    # (instrumental, loud), verse (sung low), chorus A, chorus B.
    clusters, lengths, energy, lead = _plan(
        [
            (0, 8, 0.5, 0.9, -2.0),
            (1, 8, 0.9, 1.0, 2.0),
            (2, 8, 0.75, 1.0, 1.5),
            (0, 8, 0.5, 0.9, -2.0),
            (1, 8, 0.9, 1.0, 2.0),
            (3, 8, 0.85, 0.0, 0.0),
            (0, 8, 0.55, 0.9, -2.0),
            (1, 8, 0.9, 1.0, 2.0),
            (2, 8, 0.95, 1.0, 1.5),
        ]
    )
    labels = label_sections(clusters, lengths, energy, 4, lead)
    assert [i for i, x in enumerate(labels) if x == "chorus"] == [1, 2, 4, 7, 8]
    # Without the melody the quieter first chorus B does not follow the chorus closely enough.
    assert label_sections(clusters, lengths, energy, 4)[2] != "chorus"
    assert labels[5] != "chorus" and labels[6] != "chorus"


def test_a_family_holding_verse_and_chorus_keeps_only_its_high_part_as_chorus() -> None:
    # intro, then twice verse A, verse B, chorus all in one family (sung, similar backing), an
    # interlude between: three consecutive segments of one family are more than a chorus of two
    # phrases, so the verses (sung 4 semitones lower) are not chorus.
    clusters, lengths, energy, lead = _plan(
        [
            (0, 8, 0.2, 0.0, 0.0),
            (1, 8, 0.8, 0.9, -2.0),
            (1, 8, 0.8, 0.9, -1.5),
            (1, 8, 0.9, 1.0, 2.5),
            (2, 8, 0.6, 0.0, 0.0),
            (1, 8, 0.8, 0.9, -2.0),
            (1, 8, 0.8, 0.9, -1.5),
            (1, 8, 0.9, 1.0, 2.5),
        ]
    )
    labels = label_sections(clusters, lengths, energy, 4, lead)
    assert [i for i, x in enumerate(labels) if x == "chorus"] == [3, 7]
    # A chorus of two phrases in one family (runs of two), its second phrase lower, stays whole.
    two = _plan(
        [(0, 8, 0.2, 0.0, 0.0), (1, 8, 0.5, 0.9, -3.0), (2, 8, 0.9, 1.0, 2.5), (2, 8, 0.9, 1.0, 0.0)] * 2
    )
    labels = label_sections(*two[:3], 4, two[3])
    assert [i for i, x in enumerate(labels) if x == "chorus"] == [2, 3, 6, 7]


def test_verses_and_choruses_are_sung() -> None:
    # An instrumental intro and the chorus's backing without the voice at the end are not chorus,
    # and an instrumental break between the verses is not a verse.
    clusters, lengths, energy, lead = _plan(
        [
            (0, 8, 0.7, 0.0, 0.0),  # the chorus's backing as an intro, unsung
            (1, 8, 0.5, 0.9, -2.0),
            (0, 8, 0.9, 1.0, 2.0),
            (2, 8, 0.6, 0.1, 0.0),  # instrumental break
            (1, 8, 0.5, 0.9, -2.0),
            (0, 8, 0.9, 1.0, 2.0),
            (0, 8, 0.8, 0.0, 0.0),  # the backing again, the voice gone: an outro
        ]
    )
    labels = label_sections(clusters, lengths, energy, 4, lead)
    assert labels == ["intro", "A", "chorus", "interlude", "A", "chorus", "outro"]
