"""Accents and repetition patterns of a recording (METHOD §3.2(1), §3.2(2)), on the count grid of
:mod:`gunbu.music.audio`: cymbal-like bursts, loudness peaks and density changes; repeated 4-count
rhythm and melody units."""

from __future__ import annotations

import numpy as np
from scipy.ndimage import median_filter

from gunbu.music.model import Accent, Repetition


def _local_peaks(x: np.ndarray, half: int, rise: float) -> np.ndarray:
    """Strength (0..1) where x stands out from the median of its ±half neighbourhood."""
    base = median_filter(x, size=2 * half + 1, mode="nearest")
    spread = np.percentile(np.abs(x - base), 75) + 1e-9
    z = (x - base) / spread
    peak = np.zeros(len(x))
    for i in range(len(x)):
        lo, hi = max(0, i - 1), min(len(x), i + 2)
        if x[i] >= x[lo:hi].max() and z[i] > rise:
            peak[i] = min(1.0, (z[i] - rise) / (2 * rise) + 0.5)
    return peak


def audio_accents(
    counts_s: np.ndarray,
    high_c: np.ndarray,
    rms_c: np.ndarray,
    onset_c: np.ndarray,
    eights: list[int],
    duration_s: float,
) -> list[Accent]:
    """METHOD §3.2(1) from audio: cymbal-like high-band bursts, loudness peaks, density changes, the end."""
    n = len(counts_s)
    kinds: dict[int, dict[str, float]] = {}

    def add(c: int, kind: str, s: float) -> None:
        if 0 <= c < n and s > 0:
            kinds.setdefault(c, {})
            kinds[c][kind] = max(kinds[c].get(kind, 0.0), s)

    cym = _local_peaks(np.log1p(high_c), 8, 2.5)
    # A burst that comes back on most counts around it is a ride/hi-hat rhythm, not an accent.
    regular = np.convolve((cym > 0).astype(float), np.ones(9), mode="full")[4 : 4 + n]
    for c in np.flatnonzero((cym > 0) & (regular <= 2)):
        add(int(c), "cymbal", 0.55 + 0.4 * cym[c])
    loud_db = 20 * np.log10(np.maximum(rms_c, 1e-6))
    vel = _local_peaks(loud_db, 4, 2.0)
    for c in np.flatnonzero(vel > 0):
        add(int(c), "velocity", 0.45 + 0.35 * vel[c])
    ends = eights[1:] + [n]
    dens = np.array([onset_c[a:b].mean() if b > a else 0.0 for a, b in zip(eights, ends, strict=True)])
    for k in range(1, len(dens)):
        lo, hi = min(dens[k], dens[k - 1]), max(dens[k], dens[k - 1])
        if lo > 0 and hi / lo >= 1.6:
            add(
                int(eights[k]),
                "density_up" if dens[k] > dens[k - 1] else "density_down",
                min(1.0, 0.5 + 0.2 * np.log2(hi / lo)),
            )
    sounding = np.flatnonzero(loud_db > loud_db.max() - 40) if n else np.array([], int)
    if len(sounding):
        add(int(sounding[-1]), "ending", 1.0)
    out = []
    budget = max(2, int(round(n / 8)))  # musical density: at most about one accent per bar
    ranked = sorted(kinds, key=lambda c: -max(kinds[c].values()))
    keep = set(ranked[:budget]) | {c for c in kinds if "ending" in kinds[c]}
    for count in sorted(keep):
        ks = kinds[count]
        strength = min(1.0, max(ks.values()) + 0.1 * (len(ks) - 1))
        out.append(Accent(float(counts_s[count]), int(count), tuple(sorted(ks)), float(strength)))
    return out


def audio_repetitions(
    env_frames: np.ndarray,
    chroma_frames: np.ndarray,
    frame_times: np.ndarray,
    counts_s: np.ndarray,
    eights: list[int],
) -> list[Repetition]:
    """Repeated 4-count units: rhythm from the onset envelope on a 16th grid, melody from chroma."""
    n = len(counts_s)
    if n < 12:
        return []
    # Fractional-count positions sampled on a 16th grid.
    sub = np.interp(np.arange(0, n - 1, 0.25), np.arange(n), counts_s)
    idx = np.clip(np.searchsorted(frame_times, sub), 0, len(frame_times) - 1)
    rhythm = env_frames[idx]
    chroma = chroma_frames[:, idx]
    starts = sorted({s for e in eights for s in (e, e + 4) if s + 4 <= n - 1})
    out = []
    for part in ("rhythm", "melody"):
        units = []
        for s in starts:
            if part == "rhythm":
                u = rhythm[4 * s : 4 * s + 16]
                u = (u - u.mean()) / (u.std() + 1e-9)
            else:
                u = chroma[:, 4 * s : 4 * s + 16].reshape(12, 8, 2).mean(axis=2)
                u = u / (np.linalg.norm(u) + 1e-9)
            units.append(u)
        i = 0
        while i < len(starts) - 2:
            run = [i]
            j = i + 1
            while j < len(starts) and starts[j] == starts[run[-1]] + 4:
                a, b = units[i], units[j]
                if part == "rhythm":
                    sim = float(np.dot(a, b) / len(a))
                else:  # transposition-invariant: a figure repeated a step higher still repeats
                    sim = max(float(np.sum(a * np.roll(b, k, axis=0))) for k in range(12))
                if sim < (0.8 if part == "rhythm" else 0.9):
                    break
                run.append(j)
                j += 1
            if len(run) >= 3:
                u = (
                    units[i]
                    if part == "rhythm"
                    else chroma[:, 4 * starts[i] : 4 * starts[i] + 16].sum(axis=0)
                )
                u = np.asarray(u, float)
                # a flat pulse on every 16th or every count is not a pattern worth a canon
                hits = tuple(float(k / 4) for k in np.flatnonzero(u > u.mean() + 0.5 * u.std()))
                if 2 <= len(hits) <= 12 and not _isochronous(hits):
                    out.append(Repetition(4, part, tuple(starts[k] for k in run), hits))
                i = j
            else:
                i += 1
    return out


def _isochronous(hits: tuple[float, ...]) -> bool:
    d = np.diff(hits)
    return len(d) > 0 and float(np.ptp(d)) < 1e-6
