"""The recording's bar phase and section families (issue 14), on small feature arrays written here."""

from __future__ import annotations

import numpy as np

from gunbu.music.audio import downbeat_phase
from gunbu.music.audio_structure import recording_sections

CHORDS = {  # pitch classes of four triads
    "C": (0, 4, 7),
    "F": (5, 9, 0),
    "G": (7, 11, 2),
    "Am": (9, 0, 4),
}


def chroma_of(progression: list[str], counts_per_chord: int, lead_in: int = 0) -> np.ndarray:
    """(12, n) chroma: ``lead_in`` counts of the last chord, then each chord held for its counts."""
    seq = [progression[-1]] * lead_in + [c for c in progression for _ in range(counts_per_chord)]
    out = np.full((12, len(seq)), 0.05)
    for k, name in enumerate(seq):
        out[list(CHORDS[name]), k] = 1.0
    return out


def test_the_bar_starts_where_the_chords_change_even_with_a_kick_on_every_count() -> None:
    # Chords change every 4 counts starting at count 1; kick and onsets are the same on every count,
    # so only the harmony tells where the bar starts.
    chroma = chroma_of(["C", "Am", "F", "G"] * 8, 4, lead_in=1)
    n = chroma.shape[1]
    flat = np.ones(n)
    assert downbeat_phase(flat, chroma, flat) == 1


def test_a_kick_louder_on_three_than_on_one_does_not_move_the_bar_off_the_chord_changes() -> None:
    # Kick on counts 1 and 3 of each bar, the one on 3 the stronger (the old kick-first rule put the
    # bar there); the chords change on 1.
    chroma = chroma_of(["C", "G", "Am", "F"] * 8, 4, lead_in=2)
    n = chroma.shape[1]
    pos = (np.arange(n) - 2) % 4
    kick = np.select([pos == 2, pos == 0], [1.0, 0.2], 0.0)
    assert downbeat_phase(kick, chroma, np.ones(n)) == 2


def test_the_loud_returning_progression_is_the_chorus_and_a_quiet_one_the_verse() -> None:
    # verse (C Am F G, quiet) x 8 bars, chorus (F G C C, loud) x 8 bars, verse, chorus, chorus.
    rng = np.random.default_rng(0)
    plan = [("verse", 0.3), ("chorus", 1.0), ("verse", 0.3), ("chorus", 1.0), ("chorus", 1.0)]
    prog = {"verse": ["C", "Am", "F", "G"], "chorus": ["F", "G", "C", "Am"]}
    chroma = np.hstack([chroma_of(prog[name] * 2, 4) for name, _ in plan])
    n = chroma.shape[1]
    level = np.concatenate([np.full(32, e) for _, e in plan])
    mfcc = rng.normal(0, 0.05, (13, n)) + level[None, :]
    dynamics = np.column_stack([level, level, level])
    bounds, labels = recording_sections(chroma, mfcc, dynamics, level, np.arange(0, n, 4))
    assert bounds == [0, 32, 64, 96, 128, 160] or bounds == [0, 32, 64, 96, 160]
    chorus = {a for a, lbl in zip(bounds[:-1], labels, strict=True) if lbl == "chorus"}
    assert chorus >= {32, 96}
    assert 0 not in chorus and 64 not in chorus


def test_whitening_takes_out_a_sound_that_outweighs_the_rest_in_every_frame() -> None:
    # A bin as loud as 100 in every frame (a synthesiser's bass or a bright patch) and two bins that
    # take turns at 1: after whitening the steady bin is level and the alternation is what remains.
    from gunbu.music.audio import whiten

    frames = 40
    stft = np.full((8, frames), 1e-3)
    stft[2] = 100.0
    stft[5, ::2] = 1.0
    stft[6, 1::2] = 1.0
    w = whiten(stft)
    assert np.allclose(w[2], w[2, 0])  # the steady bin no longer changes and no longer dominates
    assert w[5, 0] > 100 * w[5, 1] and w[6, 1] > 100 * w[6, 0]  # the alternation is kept
    assert w[5, 0] >= w[2, 0] * 0.99  # a changing bin weighs as much as the steady one
