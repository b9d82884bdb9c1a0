"""Structure of a recording: sections and their repeats from beat-synchronous features (issue 14).

A recording has no tracks or notes, so what marks a section is what a listener hears change or come
back: harmony (chroma), timbre (MFCC) and loudness, onsets and cymbal-band bursts, pooled per bar.
Boundaries come from the shared :func:`gunbu.music.structure.segment` (Foote's checkerboard novelty
on the bar self-similarity, chosen by dynamic programming with the phrase-length prior, so they fall
on bar lines). Which sections are the same material is decided on the bars' chord sequences: each
bar's four counts of chroma side by side, time-delay embedded over two bars, compared along the
aligned diagonal of two segments (Serrà et al.'s delay embedding; a verse and a chorus over similar
chords differ in the order of their chords, which the bar mean loses). The families then go through
the MIDI path's chorus rule (:func:`gunbu.music.structure.label_sections`: the most repeated,
fullest, loudest family).

Tried on the tuning renders and not kept (docs/MUSIC.md): constant-Q chroma in place of the STFT
chroma, and McFee & Ellis's Laplacian repetition embedding (ISMIR 2014; librosa.segment's
recurrence_matrix and path_enhance, the graph Laplacian's first eigenvectors) as a block of the bar
features or as the family similarity: each lowered chorus recall and F@3s on those renders.
"""

from __future__ import annotations

import numpy as np

from gunbu.music.features import pool
from gunbu.music.params import PARAMS
from gunbu.music.structure import (
    cluster_segments,
    label_sections,
    segment,
    segment_similarity,
    self_similarity,
    stack_blocks,
)

WEIGHTS = {"chroma": 1.0, "timbre": 1.0, "dynamics": 0.6}  # the bar blocks of the boundary search
FAMILY_EMBED_BARS = 2  # chord sequences compared over two bars (a bar's chords alone recur too often)


def bar_stacked(x: np.ndarray, bars: np.ndarray, n: int) -> np.ndarray:
    """(n_bars, 4 d): each bar's four counts of (d, n) features side by side, unit-normalised per
    count (the bar's chord sequence, not only its mean)."""
    u = x / np.maximum(np.linalg.norm(x, axis=0, keepdims=True), 1e-9)
    idx = np.clip(bars[:, None] + np.arange(4)[None, :], 0, n - 1)
    value: np.ndarray = u[:, idx].transpose(1, 2, 0).reshape(len(bars), -1)
    return value


def recording_sections(
    chroma: np.ndarray, mfcc: np.ndarray, dynamics: np.ndarray, energy: np.ndarray, bars: np.ndarray
) -> tuple[list[int], list[str]]:
    """Section bounds (count indices, 0 … n) and labels from per-count features: ``chroma`` (12, n),
    ``mfcc`` (13, n), ``dynamics`` (n, d) and ``energy`` (n,); ``bars`` the counts that start a bar."""
    n = len(energy)
    min_units = max(1, int(PARAMS.structure.min_counts) // 4)
    blocks = {
        "chroma": pool(chroma.T, bars, n),
        "timbre": pool(mfcc.T, bars, n),
        "dynamics": pool(dynamics, bars, n),
    }
    e_bar = pool(energy, bars, n)
    st = segment(blocks, e_bar, min_units, weights=WEIGHTS)
    seg = list(st.bounds)
    chords = self_similarity(stack_blocks({"chords": bar_stacked(chroma, bars, n)}, {}), FAMILY_EMBED_BARS)
    clusters = cluster_segments(segment_similarity(chords, seg), float(PARAMS.structure.cluster_similarity))
    seg_e = np.array([np.mean(e_bar[a:b]) for a, b in zip(seg[:-1], seg[1:], strict=True)])
    labels = label_sections(clusters, np.diff(seg), seg_e, min_units)
    bounds = [0] + [int(bars[b]) for b in seg[1:-1]] + [n]
    return bounds, labels
