"""Count-synchronous features of a score: what sounds during each count.

These matrices feed structure (self-similarity), intensity and repetition. Everything is computed
with difference arrays over note spans, so the cost is linear in notes + counts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gunbu.music.load import Score
from gunbu.music.params import PARAMS

DRUM_CLASSES = ("kick", "snare", "hat", "cymbal", "tom", "other")


@dataclass(frozen=True)
class CountFeatures:
    onset_count: np.ndarray  # per note: fractional count of its onset
    chroma: np.ndarray  # (n, 12) pitch classes sounding, velocity weighted
    tracks: np.ndarray  # (n, n_tracks) 1 where the track sounds during the count
    drums: np.ndarray  # (n, len(DRUM_CLASSES)) drum onsets per class
    loudness: np.ndarray  # (n,) sum of velocities of sounding notes
    onsets: np.ndarray  # (n,) note onsets in the count
    pitch_mean: np.ndarray  # (n,) mean pitch of sounding pitched notes (0 when silent)
    pitch_top: np.ndarray  # (n,) highest pitch sounding in the count (0 when none)
    pitch_bottom: np.ndarray  # (n,) lowest pitch sounding in the count (0 when none)
    bass_chroma: np.ndarray  # (n, 12) lowest-register pitch classes
    track_onsets: np.ndarray  # (n, n_tracks) note onsets per track (the texture: sustained vs busy)


def fractional_counts(counts_s: np.ndarray, t_s: np.ndarray) -> np.ndarray:
    """Fractional count positions of times, extrapolating past the grid ends."""
    n = len(counts_s)
    if n < 2:
        return np.zeros_like(np.asarray(t_s, dtype=float))
    t = np.asarray(t_s, dtype=float)
    i = np.clip(np.searchsorted(counts_s, t, side="right") - 1, 0, n - 2)
    value: np.ndarray = i + (t - counts_s[i]) / (counts_s[i + 1] - counts_s[i])
    return value


def drum_class(pitch: np.ndarray) -> np.ndarray:
    g = PARAMS.grid
    cls = np.full(len(pitch), 5, dtype=int)
    cls[np.isin(pitch, [41, 43, 45, 47, 48, 50])] = 4
    cls[np.isin(pitch, PARAMS.accents.cymbal_notes) & (pitch != 46)] = 3
    cls[np.isin(pitch, g.hat_notes)] = 2
    cls[np.isin(pitch, g.snare_notes)] = 1
    cls[np.isin(pitch, g.kick_notes)] = 0
    return cls


def _spans(score: Score, counts_s: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    on_c = fractional_counts(counts_s, score.onset_s)
    off_c = fractional_counts(counts_s, score.offset_s)
    a = np.clip(np.floor(on_c + 0.25).astype(int), 0, n - 1)  # an onset just before a count belongs to it
    b = np.clip(np.ceil(off_c - 0.25).astype(int), 0, n)
    b = np.maximum(b, a + 1)
    return on_c, a, b


def _accumulate(
    a: np.ndarray, b: np.ndarray, cols: np.ndarray, weights: np.ndarray, n: int, k: int
) -> np.ndarray:
    diff = np.zeros((n + 1, k))
    np.add.at(diff, (a, cols), weights)
    np.add.at(diff, (b, cols), -weights)
    return np.cumsum(diff, axis=0)[:n]


def _sounding_extremes(
    a: np.ndarray, b: np.ndarray, pitch: np.ndarray, n: int
) -> tuple[np.ndarray, np.ndarray]:
    """Highest and lowest pitch sounding in each count (0 where nothing sounds)."""
    top = np.zeros(n)
    bottom = np.full(n, 999.0)
    if len(a):
        # Long notes are capped at 16 counts so a stuck note cannot blow up the expansion.
        lens = np.minimum(b - a, 16)
        idx = np.repeat(a, lens) + (np.arange(lens.sum()) - np.repeat(np.cumsum(lens) - lens, lens))
        pr = np.repeat(pitch.astype(float), lens)
        idx = np.clip(idx, 0, n - 1)
        np.maximum.at(top, idx, pr)
        np.minimum.at(bottom, idx, pr)
    bottom[bottom == 999.0] = 0.0
    return top, bottom


def count_features(score: Score, counts_s: np.ndarray) -> CountFeatures:
    n = max(len(counts_s), 1)
    on_c, a, b = _spans(score, counts_s, n)
    pitched = ~score.is_drum
    vel = score.velocity / 127.0
    pa, pb = a[pitched], b[pitched]
    pp = score.pitch[pitched]
    chroma = _accumulate(pa, pb, pp % 12, vel[pitched], n, 12)
    low = pp < PARAMS.grid.bass_below
    bass = _accumulate(pa[low], pb[low], pp[low] % 12, vel[pitched][low], n, 12)
    n_tracks = int(score.track.max()) + 1 if score.n_notes else 1
    tracks = _accumulate(a, b, score.track, np.ones(score.n_notes), n, n_tracks) > 0
    loud = _accumulate(a, b, np.zeros(score.n_notes, dtype=int), vel, n, 1)[:, 0]
    psum = _accumulate(pa, pb, np.zeros(len(pa), dtype=int), pp.astype(float), n, 1)[:, 0]
    pcnt = _accumulate(pa, pb, np.zeros(len(pa), dtype=int), np.ones(len(pa)), n, 1)[:, 0]
    pitch_mean = np.where(pcnt > 0, psum / np.maximum(pcnt, 1), 0.0)
    top, bottom = _sounding_extremes(pa, pb, pp, n)
    onset_idx = np.clip(np.floor(on_c + 0.25).astype(int), 0, n - 1)
    onsets = np.bincount(onset_idx, minlength=n)[:n].astype(float)
    drums = np.zeros((n, len(DRUM_CLASSES)))
    d = score.is_drum
    if d.any():
        np.add.at(drums, (onset_idx[d], drum_class(score.pitch[d])), vel[d])
    track_onsets = np.zeros((n, n_tracks))
    np.add.at(track_onsets, (onset_idx, score.track), 1.0)
    return CountFeatures(
        on_c, chroma, tracks.astype(float), drums, loud, onsets, pitch_mean, top, bottom, bass, track_onsets
    )


def pool(x: np.ndarray, starts: np.ndarray, n: int) -> np.ndarray:
    """Mean of count rows over units starting at ``starts`` (the last unit runs to ``n``)."""
    x2 = x if x.ndim == 2 else x[:, None]
    cs = np.vstack([np.zeros((1, x2.shape[1])), np.cumsum(x2, axis=0)])
    ends = np.append(starts[1:], n)
    out = (cs[ends] - cs[starts]) / np.maximum(ends - starts, 1)[:, None]
    value: np.ndarray = out if x.ndim == 2 else out[:, 0]
    return value


def unit_matrix(f: CountFeatures, starts: np.ndarray, n: int) -> dict[str, np.ndarray]:
    """Feature blocks per unit (bar or eight): the input of :func:`gunbu.music.structure.segment`."""
    chroma = pool(f.chroma, starts, n)
    chroma = chroma / np.maximum(np.linalg.norm(chroma, axis=1, keepdims=True), 1e-9)
    bass = pool(f.bass_chroma, starts, n)
    bass = bass / np.maximum(np.linalg.norm(bass, axis=1, keepdims=True), 1e-9)
    tracks = pool(f.tracks, starts, n)
    drums = pool(f.drums, starts, n)
    dyn = np.column_stack(
        [pool(f.loudness, starts, n), pool(f.onsets, starts, n), pool(f.pitch_mean, starts, n)]
    )
    texture = np.log1p(pool(f.track_onsets, starts, n))
    return {
        "chroma": chroma,
        "bass": bass,
        "tracks": tracks,
        "drums": drums,
        "dynamics": dyn,
        "texture": texture,
    }


@dataclass(frozen=True)
class MelodyNotes:
    """The melody line (one note per onset, the highest) in counts: onset, end and pitch."""

    on: np.ndarray
    off: np.ndarray
    pitch: np.ndarray


def melody_notes(score: Score, counts_s: np.ndarray, track: int | None) -> MelodyNotes | None:
    if track is None:
        return None
    m = (score.track == track) & ~score.is_drum
    if not m.any():
        return None
    on = fractional_counts(counts_s, score.onset_s[m])
    off = fractional_counts(counts_s, score.offset_s[m])
    pitch = score.pitch[m].astype(float)
    order = np.lexsort((-pitch, on))
    on, off, pitch = on[order], off[order], pitch[order]
    keep = np.concatenate([[True], np.diff(on) > 0.05])  # chords in the melody track: the top note
    return MelodyNotes(on[keep], off[keep], pitch[keep])


MELODY_BINS = 8


def melody_character(mel: MelodyNotes, starts: np.ndarray, n: int) -> np.ndarray:
    """Per unit, what the tune does (issue 14: a change of melodic character is a boundary):
    where in the unit its notes start (``MELODY_BINS`` equal slices of the unit), how long they are
    held (mean log length in counts), how far and which way it moves (mean absolute and signed
    interval) and its register. A unit where the melody rests is all zeros."""
    ends = np.append(starts[1:], n)
    out = np.zeros((len(starts), MELODY_BINS + 4))
    lo = np.searchsorted(mel.on, starts - 0.25)
    hi = np.searchsorted(mel.on, ends - 0.25)
    step = np.diff(mel.pitch, prepend=mel.pitch[:1])
    for u, (a, b) in enumerate(zip(lo, hi, strict=True)):
        if b <= a:
            continue
        span = max(float(ends[u] - starts[u]), 1.0)
        rel = np.clip((mel.on[a:b] - starts[u]) / span, 0.0, 0.999)
        out[u, :MELODY_BINS] = np.bincount((rel * MELODY_BINS).astype(int), minlength=MELODY_BINS) > 0
        out[u, MELODY_BINS] = float(np.mean(np.log2(np.clip(mel.off[a:b] - mel.on[a:b], 0.125, 8.0))))
        out[u, MELODY_BINS + 1] = float(np.mean(np.abs(step[a:b])))
        out[u, MELODY_BINS + 2] = float(np.mean(np.sign(step[a:b])))
        out[u, MELODY_BINS + 3] = float(np.mean(mel.pitch[a:b])) / 12.0
    return out
