"""Repetition patterns (METHOD §3.2(2)): 4- or 8-count units whose rhythm or melody repeats.

A unit's *rhythm* is the set of its drum onsets (position on a 16th grid, drum class); its *melody*
is the melody line's onsets with each note's direction from the note before (its contour), so a
figure that rises step by step (the paper's second song's intro) repeats even though its pitches
climb. A pulse is not a motif (issue 14): when the onsets are evenly spaced, the rhythm says nothing,
so a melody unit must repeat its intervals from the first note, and one drum struck on an even pulse
is no pattern at all.
"""

from __future__ import annotations

import numpy as np

from gunbu.music.features import drum_class
from gunbu.music.load import Score
from gunbu.music.model import Repetition
from gunbu.music.params import PARAMS

Pattern = frozenset[tuple[float, int]]
MELODY_WORDS = ("melody", "vocal", "voice", "vox", "lead", "sing", "melo")


def _line_score(on: np.ndarray, off: np.ndarray, pitch: np.ndarray, span_s: float) -> float:
    """How much one track's notes look like a sung line (issue 14). A voice sings one note at a time
    (chords and overlapping notes count against), in its register (about G3 to C6: MIDI 55-84),
    within about an octave (10th to 90th percentile; a line that stays within a few semitones is a
    riff), legato at syllable rate (notes held for most of the time to the next one, not a
    sequencer's 16ths), and sounds through a good part of the song."""
    order = np.argsort(on, kind="stable")
    on, off = on[order], off[order]
    starts = np.unique(np.round(on, 2))
    chord = len(on) / max(len(starts), 1) - 1.0
    overlap = float(np.mean(on[1:] < off[:-1] - 0.05)) if len(on) > 1 else 0.0
    lo, med, hi = np.percentile(pitch, [10, 50, 90])
    spread = float(hi - lo)
    gaps = np.diff(starts)
    ioi = float(np.median(gaps)) if len(gaps) else 0.0
    legato = min(float(np.median(off - on)) / max(ioi, 1e-3), 1.0)
    sounding = min(float(np.sum(np.minimum(np.append(gaps, 0.5), 1.0))) / max(span_s, 1e-3), 1.0)
    return (
        sounding
        + legato
        - 2.0 * (chord + overlap)
        - 0.1 * max(0.0, spread - 12.0)
        - 0.3 * max(0.0, 6.0 - spread)
        - 0.3 * max(0.0, 55.0 - float(med))
        - 0.1 * max(0.0, float(med) - 84.0)
        - 2.0 * max(0.0, 0.12 - ioi) / 0.12
    )


def melody_track(score: Score) -> int | None:
    """The pitched track most likely to carry the tune: the one most like a sung line."""
    pitched = ~score.is_drum
    best, best_score = None, -np.inf
    total = max(score.n_notes, 1)
    span_s = float(score.end_s - score.onset_s.min()) if score.n_notes else 0.0
    for t in np.unique(score.track[pitched]):
        m = pitched & (score.track == t)
        k = int(m.sum())
        if k < 8 or k < 0.02 * total:
            continue
        s = _line_score(score.onset_s[m], score.offset_s[m], score.pitch[m].astype(float), span_s)
        if s > best_score:
            best, best_score = int(t), s
    return best


def _patterns(
    on_count: np.ndarray, values: np.ndarray, starts: np.ndarray, unit: int, q: float
) -> list[Pattern]:
    out: list[Pattern] = []
    order = np.argsort(on_count, kind="stable")
    oc, vv = on_count[order], values[order]
    for s in starts:
        lo = np.searchsorted(oc, s - q / 2, side="left")
        hi = np.searchsorted(oc, s + unit - q / 2, side="left")
        pos = np.round((oc[lo:hi] - s) / q) * q
        v = vv[lo:hi]
        if len(v) and np.all(v == v[0]) and is_pulse(np.unique(pos)):
            out.append(frozenset())  # one drum on an even pulse: a beat, not a pattern
            continue
        out.append(frozenset(zip(pos.tolist(), v.tolist(), strict=True)))
    return out


def _melody_patterns(
    on_count: np.ndarray, pitch: np.ndarray, starts: np.ndarray, unit: int, q: float
) -> list[Pattern]:
    out: list[Pattern] = []
    order = np.lexsort((-pitch, on_count))
    oc, pp = on_count[order], pitch[order]
    for s in starts:
        lo = np.searchsorted(oc, s - q / 2, side="left")
        hi = np.searchsorted(oc, s + unit - q / 2, side="left")
        if hi <= lo:
            out.append(frozenset())
            continue
        pos = np.round((oc[lo:hi] - s) / q) * q
        # Top note at each onset position and its melodic direction (contour) from the previous one:
        # a figure restated a step higher (a melodic sequence) keeps its rhythm and contour.
        _, first = np.unique(pos, return_index=True)
        pos, top = pos[first], pp[lo:hi][first]
        if is_pulse(pos):
            # A steady pulse carries no rhythm of its own and its up-down contour is easily shared by
            # unrelated lines: it repeats only if its pitch pattern (intervals from the first) recurs.
            shape = (top - top[0]).astype(int)
        else:
            shape = np.sign(np.diff(top, prepend=top[0])).astype(int)
        out.append(frozenset(zip(pos.tolist(), shape.tolist(), strict=True)))
    return out


def is_pulse(pos: np.ndarray) -> bool:
    """Onsets evenly spaced (every count, every half count, ...): an isochronous rhythm."""
    d = np.diff(np.asarray(pos, dtype=float))
    return len(d) >= 2 and float(np.ptp(d)) < 1e-6


def _same(a: Pattern, b: Pattern, threshold: float) -> bool:
    if not a or not b:
        return False
    return len(a & b) / len(a | b) >= threshold


def _runs(
    pats: list[Pattern], starts: np.ndarray, unit: int, min_onsets: int, min_repeats: int, threshold: float
) -> list[tuple[list[int], Pattern]]:
    """Maximal runs of adjacent units that repeat the run's first pattern."""
    runs = []
    i = 0
    while i < len(pats):
        if len(pats[i]) < min_onsets:
            i += 1
            continue
        j = i + 1
        while j < len(pats) and starts[j] == starts[j - 1] + unit and _same(pats[i], pats[j], threshold):
            j += 1
        if j - i >= min_repeats:
            runs.append(([int(s) for s in starts[i:j]], pats[i]))
        i = max(j, i + 1)
    return runs


def unit_starts(eight_starts: np.ndarray, n: int, unit: int) -> np.ndarray:
    """Unit starts aligned to the eights (an eight holds two 4-count units)."""
    ends = np.append(eight_starts[1:], n)
    out: list[int] = []
    for a, b in zip(eight_starts, ends, strict=True):
        out.extend(range(int(a), int(b) - unit + 1, unit))
    return np.array(out, dtype=int)


def find_repetitions(
    score: Score, on_count: np.ndarray, eight_starts: np.ndarray, n: int
) -> list[Repetition]:
    p = PARAMS.repetition
    q = float(p.quantum_counts)
    parts: dict[str, tuple[np.ndarray, np.ndarray, bool]] = {}
    d = score.is_drum
    if d.any():
        parts["rhythm"] = (on_count[d], drum_class(score.pitch[d]), False)
    mt = melody_track(score)
    if mt is not None:
        m = (score.track == mt) & ~d
        parts["melody"] = (on_count[m], score.pitch[m], True)
    reps: list[Repetition] = []
    for part in sorted(parts):
        oc, vals, is_melody = parts[part]
        covered: set[int] = set()
        for unit in (4, 8):
            starts = unit_starts(eight_starts, n, unit)
            if len(starts) < 2:
                continue
            pats = (
                _melody_patterns(oc, vals, starts, unit, q)
                if is_melody
                else _patterns(oc, vals, starts, unit, q)
            )
            for occ, pat in _runs(
                pats, starts, unit, int(p.min_onsets), int(p.min_repeats), float(p.similarity)
            ):
                span = set(range(occ[0], occ[-1] + unit))
                if unit == 8 and len(span & covered) > 0.5 * len(span):
                    continue  # already explained by a 4-count unit repeating
                covered |= span
                hits = tuple(sorted({abs(float(pos)) for pos, _ in pat}))
                reps.append(Repetition(unit, part, tuple(occ), hits))
    return sorted(reps, key=lambda r: (r.occurrences[0], r.part, r.unit_counts))


def figure_edges(
    on: np.ndarray, pitch: np.ndarray, starts: np.ndarray, unit: int, min_counts: int
) -> np.ndarray:
    """Per unit: 1 where a run of a repeated melodic figure (the same rhythm and contour, or the same
    intervals for a pulse, in consecutive units) long enough to be a section starts, or where the unit
    after its last repeat begins: the end of a repeated figure is the end of a section (issue 14)."""
    p = PARAMS.repetition
    out = np.zeros(len(starts))
    if len(starts) < 2 or unit < 1:
        return out
    pats = _melody_patterns(on, pitch, starts, unit, float(p.quantum_counts))
    index = {int(s): i for i, s in enumerate(starts)}
    for occ, _ in _runs(pats, starts, unit, int(p.min_onsets), int(p.min_repeats), float(p.similarity)):
        if occ[-1] + unit - occ[0] < min_counts:
            continue
        out[index[occ[0]]] = 1.0
        after = index[occ[-1]] + 1
        if after < len(out):
            out[after] = 1.0
    return out
