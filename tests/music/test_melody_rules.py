"""Two rules of issue 14, each on a small song written here: a steady pulse is not a motif, and a
change of melodic character (an intro's repeated figure, then a lyrical line) is a section boundary."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from midi_songs import Track, chords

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
    """8 bars of intro: a short figure restated a step higher every bar; then 16 bars of A-melody: a
    lyrical line of long and short notes. The same piano under both, no drums, similar note density
    and register, so only the melody's character tells the sections apart."""
    lead = Track("Melody", 2)
    scale = [60, 62, 64, 65, 67, 69, 71, 72, 74, 76, 77, 79]
    for bar in range(8):
        for off, ln, deg in ((0, 0.5, 0), (0.5, 0.5, 1), (1, 1, 2), (2, 1, 4), (3, 1, 2)):
            lead.add(4 * bar + off, ln, scale[bar % 4 + deg], 80)
    # A-melody: a singing line (phrases of 2 bars, held notes, steps and a leap), no bar like another.
    line = [
        (0, 1.5, 67), (1.5, 0.5, 69), (2, 2, 72), (4, 1, 71), (5, 1, 69), (6, 2, 67),
        (8, 2.5, 64), (10.5, 0.5, 65), (11, 1, 67), (12, 3, 69), (15, 1, 67),
    ]  # fmt: skip
    for phrase in range(2):
        for off, ln, pitch in line:
            lead.add(32 + 16 * phrase + off, ln, pitch + (2 if phrase else 0) - (off > 8) * 3, 80)
    piano = chords(96, roots=ROOTS, vel=55)
    return [lead, piano]


def test_an_intro_motif_then_a_lyrical_a_melody_is_a_boundary(write_midi: Callable[..., Path]) -> None:
    m = analyze(write_midi("intro_a.mid", intro_then_verse()))
    starts = [s.start_count for s in m.sections]
    assert any(abs(s - 32) <= 4 for s in starts), [(s.label, s.start_count) for s in m.sections]
