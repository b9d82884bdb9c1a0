"""Two rules of issue 14, each on a small song written here: a steady pulse is not a motif, and a
change of melodic character (an intro's repeated figure, then a lyrical line) is a section boundary."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from midi_songs import Track, bass, chords, drum_groove

from gunbu.music import analyze

ROOTS = (60, 57, 53, 55)


def pulse_melody(bars: int, recurring: bool) -> Track:
    """One note on every count. ``recurring``: the same four pitches each bar (an arpeggio figure);
    otherwise a zig-zag line whose direction alternates on every count but whose intervals change
    from bar to bar (so only the contour and the isochronous rhythm repeat)."""
    lead = Track("Melody", 2)
    ups, downs = (2, 4, 3, 5, 7, 2, 4), (1, 3, 2, 1, 4, 3, 2)
    p = 67
    for c in range(4 * bars):
        if recurring:
            pitch = (72, 76, 79, 76)[c % 4]
        else:
            p = p + ups[(c // 2) % len(ups)] if c % 2 else p - downs[(c // 3) % len(downs)]
            p = 62 + (p - 62) % 20  # stay in a singing register
            pitch = p
        lead.add(c, 0.9, pitch, 85)
    return lead


def test_a_steady_pulse_of_different_pitches_is_not_a_repetition(write_midi: Callable[..., Path]) -> None:
    m = analyze(write_midi("pulse.mid", [pulse_melody(16, recurring=False), chords(64, roots=ROOTS, vel=50)]))
    assert [r for r in m.repetitions if r.part == "melody"] == []


def test_a_pulse_whose_pitch_pattern_recurs_is_a_repetition(write_midi: Callable[..., Path]) -> None:
    """The control: the same isochronous rhythm with a recurring pitch figure does repeat."""
    m = analyze(write_midi("arp.mid", [pulse_melody(16, recurring=True), chords(64, roots=ROOTS, vel=50)]))
    mel = [r for r in m.repetitions if r.part == "melody"]
    assert mel and mel[0].occurrences[0] == 0 and len(mel[0].occurrences) >= 4


def intro_then_verse() -> list[Track]:
    """4 bars of intro: a short-short-long-long figure restated a step higher every bar; 4 bars of
    A-melody: a lyrical line of held and passing notes; 4 bars of B with drums. The same piano and
    bass under intro and A (no drums in either), so only the melody's character tells them apart; the
    phrase-length prior alone would make one 8-bar section of them."""
    lead = Track("Melody", 2)
    scale = [60, 62, 64, 65, 67, 69, 71, 72, 74]
    for rep in range(4):
        for off, ln, deg in ((0, 0.5, 0), (0.5, 0.5, 1), (1, 1, 2), (2, 1.5, 4)):
            lead.add(4 * rep + off, ln, scale[rep + deg], 80)
    line = [
        (0, 1.5, 69), (1.5, 0.5, 67), (2, 2, 64), (4, 1, 65), (5, 1, 67), (6, 2, 69),
        (8, 2.5, 72), (10.5, 0.5, 71), (11, 1, 69), (12, 3, 67), (15, 1, 64),
    ]  # fmt: skip
    for off, ln, pitch in line:
        lead.add(16 + off, ln, pitch, 80)
        lead.add(32 + off, ln, pitch + 5, 90)
    return [
        lead,
        chords(32, roots=(60, 62, 64, 65), vel=60),
        bass(32),
        chords(16, start=32, vel=70),
        drum_groove(16, start=32),
    ]


def test_an_intro_motif_then_a_lyrical_a_melody_is_a_boundary(write_midi: Callable[..., Path]) -> None:
    m = analyze(write_midi("intro_a.mid", intro_then_verse()))
    starts = [s.start_count for s in m.sections]
    assert 16 in starts and 32 in starts, [(s.label, s.start_count) for s in m.sections]
