"""Song structure from any unit-synchronous feature matrix (bars or eights; MIDI or audio front end).

METHOD §3.2(3): intro, A-melody, chorus (サビ) … ; a formation lasts at least 2 eights, so sections
are at least that long. The method here is the field's standard recipe:

* self-similarity of time-delay-embedded unit features (Foote 2000; Serrà et al. 2012),
* boundary evidence = checkerboard novelty (Foote) on an absolute scale, plus energy change and an
  optional per-unit cue (Serrà's time-lag "structure features" are available, off by default),
* boundaries chosen by dynamic programming with a phrase-length prior (pop sections are mostly
  4, 8 or 16 bars long),
* segments clustered by aligned-diagonal similarity; the chorus is the most repeated high-energy
  cluster.

Inputs are plain arrays so the audio front end (issue 10) can feed it the same way.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy.cluster.hierarchy import fcluster, linkage
from scipy.ndimage import gaussian_filter1d
from scipy.spatial.distance import squareform

from gunbu.music.params import PARAMS


@dataclass(frozen=True)
class Structure:
    bounds: tuple[int, ...]  # unit indices: 0 = b0 < b1 < … < bk = n_units
    labels: tuple[str, ...]  # one per segment
    clusters: tuple[int, ...]  # repeated material shares a cluster id
    ssm: np.ndarray
    novelty: np.ndarray


def stack_blocks(blocks: dict[str, np.ndarray], weights: Mapping[str, float]) -> np.ndarray:
    """One feature matrix: each block z-scored per column and scaled to unit row norm times its weight."""
    parts = []
    for name in sorted(blocks):
        w = float(weights.get(name, 1.0))
        x = np.asarray(blocks[name], dtype=float)
        if x.ndim == 1:
            x = x[:, None]
        if w <= 0 or x.size == 0:
            continue
        sd = x.std(axis=0)
        x = (x - x.mean(axis=0)) / np.where(sd > 1e-9, sd, 1.0)
        norm = np.sqrt(x.shape[1])
        parts.append(w * x / norm)
    if not parts:
        return np.zeros((len(next(iter(blocks.values()))), 1))
    return np.hstack(parts)


def self_similarity(x: np.ndarray, embed: int) -> np.ndarray:
    """Cosine self-similarity in 0..1 of ``embed``-unit time-delay-embedded rows."""
    n = len(x)
    if embed > 1 and n > 1:
        pad = np.vstack([x, np.repeat(x[-1:], embed - 1, axis=0)])
        x = np.hstack([pad[k : k + n] for k in range(embed)])
    norm = np.linalg.norm(x, axis=1, keepdims=True)
    y = x / np.where(norm > 1e-9, norm, 1.0)
    s = y @ y.T
    return np.clip((s + 1.0) / 2.0, 0.0, 1.0)


def checkerboard_novelty(s: np.ndarray, half: int) -> np.ndarray:
    """Foote's novelty at each unit boundary, on an absolute scale.

    For the boundary before unit i: the Gaussian-tapered mean similarity within the ``half`` units
    before and within the ``half`` after, minus the mean similarity across. Near the song's ends the
    kernel is truncated (not padded), so short songs are not biased toward their middle.
    """
    n = len(s)
    out = np.zeros(n)
    if n < 2 or half < 1:
        return out
    for i in range(1, n):
        a, b = max(0, i - half), min(n, i + half)
        wp = np.exp(-0.5 * ((i - 0.5 - np.arange(a, i)) / (half * 0.6)) ** 2)
        wf = np.exp(-0.5 * ((np.arange(i, b) - i + 0.5) / (half * 0.6)) ** 2)
        past, fut = s[a:i, a:i], s[i:b, i:b]
        within_p = wp @ past @ wp / (wp.sum() ** 2)
        within_f = wf @ fut @ wf / (wf.sum() ** 2)
        cross = wp @ s[a:i, i:b] @ wf / (wp.sum() * wf.sum())
        out[i] = 0.5 * (within_p + within_f) - cross
    return np.maximum(out, 0.0)


def recurrence(s: np.ndarray, k_share: float) -> np.ndarray:
    """Mutual k-nearest-neighbour recurrence plot (Serrà et al. 2012), 0/1, main diagonal excluded."""
    n = len(s)
    k = int(np.clip(round(k_share * n), 2, max(2, n - 1)))
    off = s - 2.0 * np.eye(n)
    kth = np.sort(off, axis=1)[:, -k][:, None]
    nn = off >= kth
    return (nn & nn.T).astype(float)


def structure_novelty(s: np.ndarray, smooth: float, k_share: float = 0.1) -> np.ndarray:
    """Serrà et al.'s structure features: changes in the time-lag repetition pattern."""
    n = len(s)
    if n < 3:
        return np.zeros(n)
    r = recurrence(s, k_share)
    idx = np.arange(n)
    lag = r[idx[:, None], (idx[:, None] + idx[None, :]) % n]
    lag = gaussian_filter1d(lag, smooth, axis=0, mode="nearest")
    d = np.zeros(n)
    # A boundary at i: rows before and after differ.
    d[1:] = np.linalg.norm(np.diff(lag, axis=0), axis=1)
    return d


def _norm01(x: np.ndarray) -> np.ndarray:
    hi = np.percentile(x, 98) if len(x) else 0.0
    return np.clip(x / hi, 0.0, 1.0) if hi > 0 else np.zeros_like(x)


def choose_bounds(
    nov: np.ndarray, min_len: int, length_bonus: dict[int, float], seg_cost: float, max_len: int
) -> list[int]:
    """Boundaries maximising novelty at boundaries + phrase-length bonus (DP over unit positions)."""
    n = len(nov)
    if n <= 2 * min_len - 1:
        return [0, n]
    best = np.full(n + 1, -np.inf)
    back = np.zeros(n + 1, dtype=int)
    best[0] = 0.0
    for e in range(min_len, n + 1):
        lo = max(0, e - max_len)
        starts = np.arange(lo, e - min_len + 1)
        if len(starts) == 0:
            continue
        lens = e - starts
        bonus = np.array([length_bonus.get(int(L), 0.0) for L in lens])
        gain = nov[e] if e < n else 0.0
        cand = best[starts] + bonus - seg_cost + gain
        k = int(np.argmax(cand))
        best[e] = cand[k]
        back[e] = starts[k]
    if not np.isfinite(best[n]):
        return [0, n]
    b = [n]
    while b[-1] > 0:
        b.append(int(back[b[-1]]))
    return b[::-1]


def segment_similarity(s: np.ndarray, bounds: list[int]) -> np.ndarray:
    """Mean similarity along the best-aligned diagonal between each pair of segments."""
    k = len(bounds) - 1
    out = np.eye(k)
    for i in range(k):
        a0, a1 = bounds[i], bounds[i + 1]
        for j in range(i + 1, k):
            b0, b1 = bounds[j], bounds[j + 1]
            m = min(a1 - a0, b1 - b0)
            start = np.mean(s[np.arange(a0, a0 + m), np.arange(b0, b0 + m)])
            end = np.mean(s[np.arange(a1 - m, a1), np.arange(b1 - m, b1)])
            ratio = m / max(a1 - a0, b1 - b0)
            out[i, j] = out[j, i] = max(start, end) * (0.75 + 0.25 * ratio)
    return out


def _cut_height(heights: np.ndarray, threshold: float) -> float:
    """Where to cut the dendrogram: at the widest gap between merge heights inside the allowed band
    (material is "the same" when clearly more alike than the rest), else at ``1 - threshold``."""
    lo, hi = PARAMS.structure.cluster_band
    h = np.sort(np.concatenate([[lo], heights[(heights > lo) & (heights < hi)], [hi]]))
    gaps = np.diff(h)
    if len(h) <= 2 or gaps.max() < PARAMS.structure.cluster_min_gap:
        return 1.0 - threshold
    k = int(np.argmax(gaps))
    return float(0.5 * (h[k] + h[k + 1]))


def cluster_segments(sim: np.ndarray, threshold: float) -> np.ndarray:
    k = len(sim)
    if k == 1:
        return np.zeros(1, dtype=int)
    dist = np.clip(1.0 - sim, 0.0, None)
    np.fill_diagonal(dist, 0.0)
    z = linkage(squareform(dist, checks=False), method="average")
    raw = fcluster(z, t=_cut_height(z[:, 2], threshold), criterion="distance")
    # Renumber clusters by first appearance so labels are deterministic and readable.
    order: dict[int, int] = {}
    return np.array([order.setdefault(int(c), len(order)) for c in raw], dtype=int)


def chorus_score(reps: int, mean_len: float, energy: float, sung: float | None = None) -> float:
    """How much a family of segments is the chorus: the most repeated (repeats beyond the first,
    times their length) and the fullest and most energetic (energy 0..1 relative to the song's
    sections, squared: the loudest family wins over a quieter one repeated more, as verses A and B
    merged into one family would otherwise). With a known melody, ``sung`` (the share of the
    family's time in which it sounds) weighs the score: the chorus is sung, an instrumental riff
    that returns between the verses is not (issue 14). The weight is the share itself: on the RWC
    dev songs any floor under it from 0 to 0.5 chose the same families."""
    base = (reps - 1) * mean_len * energy**2
    if sung is not None:
        base *= sung
    return base


def family_returns(members: np.ndarray) -> int:
    """How often a family comes back: its runs of consecutive segments (verse A A is one visit)."""
    return int(np.sum(members & ~np.concatenate([[False], members[:-1]])))


def chorus_continues(
    labels: list[str | None], lengths: np.ndarray, e_rel: np.ndarray, lead: np.ndarray
) -> None:
    """A chorus of two phrases that fell into two families (issue 14): a segment right after a chorus
    segment that is sung (melody sounding at least ``chorus_follow_sung`` of it), no lower than the
    chorus (its melody at most ``chorus_follow_register`` semitones below the chorus's) and about as
    full (energy at least ``chorus_follow_energy`` times the chorus's) goes on with the chorus.
    A verse after a chorus starts lower; an instrumental interlude is not sung."""
    p = PARAMS.structure
    ch = np.array([lbl == "chorus" for lbl in labels])
    if not ch.any():
        return
    ch_reg = float(np.average(lead[ch, 1], weights=lengths[ch]))
    ch_e = float(np.average(e_rel[ch], weights=lengths[ch]))
    for i in range(1, len(labels)):
        if (
            ch[i - 1]
            and not ch[i]
            and lead[i, 0] >= float(p.chorus_follow_sung)
            and lead[i, 1] >= ch_reg - float(p.chorus_follow_register)
            and e_rel[i] >= float(p.chorus_follow_energy) * ch_e
        ):
            labels[i] = "chorus"
            ch[i] = True


def chorus_without_verse(
    labels: list[str | None], members: np.ndarray, lengths: np.ndarray, lead: np.ndarray
) -> None:
    """A chorus family that holds the verse too (issue 14; RWC_P041: every sung section "chorus"):
    a chorus is at most two phrases, so a family coming back as three or more consecutive segments
    has verses in it. There the chorus is the high part: a member sung more than
    ``chorus_follow_register`` semitones below the family's sung register is not chorus (the rule
    by which a verse after a chorus does not continue it)."""
    runs = np.diff(np.flatnonzero(np.diff(np.concatenate([[0], members.astype(int), [0]]))))[::2]
    ch = np.array([lbl == "chorus" for lbl in labels])
    if not ch.any() or runs.max(initial=0) < 3:
        return
    reg = float(np.average(lead[ch, 1], weights=lengths[ch]))
    for i in np.flatnonzero(ch & (lead[:, 1] < reg - float(PARAMS.structure.chorus_follow_register))):
        labels[i] = None


def chorus_family(
    clusters: np.ndarray, lengths: np.ndarray, e_rel: np.ndarray, lead: np.ndarray | None
) -> int:
    """The family with the highest :func:`chorus_score`. With a melody, a repeat is a return (sung
    families of consecutive verse phrases do not outnumber the chorus); without one (recordings)
    every segment counts."""
    ids = sorted(set(int(c) for c in clusters))
    score = {}
    for c in ids:
        m = clusters == c
        reps = int(m.sum()) if lead is None else family_returns(m)
        sung = None if lead is None else float(np.average(lead[m, 0], weights=lengths[m]))
        score[c] = chorus_score(
            reps, float(np.mean(lengths[m])), float(np.average(e_rel[m], weights=lengths[m])), sung
        )
    return max(ids, key=lambda c: (score[c], -c))


def label_sections(
    clusters: np.ndarray,
    lengths: np.ndarray,
    energy: np.ndarray,
    min_len: int = 4,
    lead: np.ndarray | None = None,
) -> list[str]:
    """intro, A, B, C, chorus, bridge, interlude, outro from clusters, lengths (units) and energy;
    ``lead`` optionally per segment the melody's sung share and its mean pitch relative to the
    song's (semitones), from :func:`lead_summary`."""
    k = len(clusters)
    if k == 1:
        return ["A"]
    e = np.asarray(energy, dtype=float)
    e_rel = (e - e.min()) / (np.ptp(e) + 1e-9)
    chorus = chorus_family(clusters, lengths, e_rel, lead)
    has_chorus = sum(clusters == chorus) >= 2
    labels: list[str | None] = [None] * k
    # With a melody, the chorus is sung (issue 14): an instrumental member of its family (the
    # backing of the chorus played as an intro or an ending) is not chorus.
    is_sung = np.ones(k, bool) if lead is None else lead[:, 0] >= float(PARAMS.structure.chorus_follow_sung)
    if has_chorus:
        for i in range(k):
            if clusters[i] == chorus and is_sung[i]:
                labels[i] = "chorus"
        # Without a melody (recordings), material that follows every chorus and is as loud is
        # its second phrase; with one, chorus_continues decides segment by segment.
        if PARAMS.structure.chorus_two_phrases and lead is None:
            _chorus_second_phrase(labels, clusters, chorus, lengths, e_rel)
    if has_chorus and lead is not None:
        chorus_without_verse(labels, clusters == chorus, lengths, lead)
        chorus_continues(labels, lengths, e_rel, lead)
    if lead is not None:
        _unsung_sections(labels, is_sung)
    first_chorus = next((i for i in range(k) if labels[i] == "chorus"), k)
    # Intro/outro: the ends when they are not chorus material, or are quieter versions of it.
    if labels[0] is None or (e_rel[0] < 0.5 and k > 2 and lengths[0] <= np.median(lengths)):
        if sum(clusters == clusters[0]) == 1 or e_rel[0] < 0.5:
            labels[0] = "intro"
    # Outro: a quiet, unrepeated last section, or a return of the intro's material.
    last_unique = sum(clusters == clusters[-1]) == 1
    if (
        k > 2
        and labels[-1] != "chorus"
        and ((last_unique and e_rel[-1] < 0.5) or (labels[0] == "intro" and clusters[-1] == clusters[0]))
    ):
        labels[-1] = "outro"
    verse_names = iter(("A", "B", "C"))
    names: dict[int, str] = {}
    bridge_used = False
    for i in range(k):
        if labels[i] is not None:
            continue
        c = int(clusters[i])
        if c in names:
            labels[i] = names[c]
            continue
        if i < first_chorus or not has_chorus:
            name = next(verse_names, None)
            if name is None:
                name = "C"
        elif lengths[i] < 2 * min_len or (e_rel[i] < 0.35 and sum(clusters == c) == 1):
            name = "interlude"  # short or quiet new material between choruses
        elif not bridge_used:
            name, bridge_used = "bridge", True
        else:
            name = "interlude"
        names[c] = name
        labels[i] = name
    return [str(lbl) for lbl in labels]


def _unsung_sections(labels: list[str | None], sung: np.ndarray) -> None:
    """A verse is sung (issue 14): with a known melody, a section that is not chorus and in which
    the melody sounds less than half the time is instrumental: intro before the first sung section,
    outro after the last, interlude between (``labels`` marked in place)."""
    k = len(labels)
    if not sung.any():
        return
    first, last = int(np.argmax(sung)), k - 1 - int(np.argmax(sung[::-1]))
    for i in range(k):
        if labels[i] is None and not sung[i]:
            labels[i] = "intro" if i < first else ("outro" if i > last else "interlude")


def _chorus_second_phrase(
    labels: list[str | None], clusters: np.ndarray, chorus: int, lengths: np.ndarray, e_rel: np.ndarray
) -> None:
    """A chorus of two phrases (the RWC annotators' "chorus A" + "chorus B"): material that follows
    every repeat of the chorus, at least as loud, is part of it (``labels`` marked in place)."""
    is_chorus = clusters == chorus
    chorus_level = np.average(e_rel[is_chorus], weights=lengths[is_chorus])
    for c in sorted(set(int(x) for x in clusters)):
        if c == chorus or sum(clusters == c) < 2:
            continue
        at = np.flatnonzero(clusters == c)
        follows = all(i > 0 and clusters[i - 1] == chorus for i in at)
        if follows and np.average(e_rel[at], weights=lengths[at]) >= 0.9 * chorus_level:
            for unit in at:
                labels[unit] = "chorus"


def lead_summary(lead: np.ndarray) -> tuple[float, float]:
    """A span's sung share and the lead's mean pitch where it sounds (0 when it never does)."""
    sung, pitch = lead[:, 0], lead[:, 1]
    has = np.isfinite(pitch)
    if not has.any():
        return float(sung.mean()), float("nan")
    return float(sung.mean()), float(np.average(pitch[has], weights=np.maximum(sung[has], 1e-3)))


def segment(
    blocks: dict[str, np.ndarray],
    energy: np.ndarray,
    min_len: int,
    weights: dict[str, float] | None = None,
    snap: np.ndarray | None = None,
    cue: np.ndarray | None = None,
    change_only: tuple[str, ...] = (),
    lead: np.ndarray | None = None,
) -> Structure:
    """Segment and label a song from unit-synchronous feature ``blocks`` (rows = units).

    ``energy`` is one value per unit (for chorus and intro/outro decisions); ``min_len`` the shortest
    section in units; ``snap`` optionally a boolean per unit saying where a section may start;
    ``cue`` optionally extra boundary evidence per unit, already weighted (e.g. a sung phrase
    starting there, a repeated figure starting or stopping); ``change_only`` names blocks that mark
    boundaries but are left out when segments are compared for repeats (a tune's rhythm follows its
    lyrics, so two verses differ in it while being the same material).
    """
    p = PARAMS.structure
    x = stack_blocks(blocks, weights or p.weights)
    n = len(x)
    if n == 0:
        return Structure((0, 0), (), (), np.zeros((0, 0)), np.zeros(0))
    s = self_similarity(x, 1)
    nov = p.w_checker * checkerboard_novelty(s, int(p.kernel_half_units))
    if p.w_structure > 0:
        # Serrà's structure features (off by default: on RWC the binarised recurrence of bar
        # features was noisier than the checkerboard alone). Paths are clearer when embedded.
        s_emb = self_similarity(x, int(p.embed_units)) if int(p.embed_units) > 1 else s
        nov = nov + p.w_structure * _norm01(
            structure_novelty(s_emb, float(p.lag_smooth_units), float(p.knn_share))
        )
    nov += p.w_energy * np.abs(np.diff(np.asarray(energy, float), prepend=energy[0] if n else 0))
    if cue is not None and len(cue) == n:
        nov = nov + np.clip(np.asarray(cue, dtype=float), 0.0, None)
    if snap is not None:
        nov = np.where(snap, nov, -1e3)
    bonus = {int(k): float(v) for k, v in p.length_bonus.items()}
    bounds = choose_bounds(nov, max(1, min_len), bonus, float(p.segment_cost), int(p.max_len_units))
    if any(name in blocks for name in change_only):
        kept = {k: v for k, v in blocks.items() if k not in change_only}
        s = self_similarity(stack_blocks(kept, weights or p.weights), 1) if kept else s
    sim = segment_similarity(s, bounds)
    clusters = cluster_segments(sim, float(p.cluster_similarity))
    lengths = np.diff(bounds)
    seg_energy = np.array([np.mean(energy[a:b]) for a, b in zip(bounds[:-1], bounds[1:], strict=True)])
    seg_lead = None
    if lead is not None and len(lead) == n:
        seg_lead = np.array([lead_summary(lead[a:b]) for a, b in zip(bounds[:-1], bounds[1:], strict=True)])
        has = np.isfinite(lead[:, 1])
        mid = float(np.median(lead[has, 1])) if has.any() else 0.0
        seg_lead[:, 1] = np.where(np.isfinite(seg_lead[:, 1]), seg_lead[:, 1] - mid, 0.0)
    labels = label_sections(clusters, lengths, seg_energy, max(1, min_len), seg_lead)
    return Structure(tuple(bounds), tuple(labels), tuple(int(c) for c in clusters), s, nov)
