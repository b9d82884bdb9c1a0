"""The light show's dynamics over the song (Gunbu's, beyond METHOD §4.1).

The effects of :mod:`~gunbu.lighting.design` are chosen span by span; nothing there makes the chorus
the brightest part of the show (issue 18 measured 0.33 in the real choruses of one song against 0.5
in its verses). A lighting designer sets the levels of the whole song first: the peak (the chorus) at
the top, the quietest passages darkest, and the light building into the chorus. Here each section's
measured mean brightness (all spots, per count) is scaled to its level, which is set by the rank of
the section's music intensity between ``floor`` and 1 (a chorus at 1, every other section at most
``1 - peak_gap``), with the last counts before a chorus ramping up to it. The peak is at most
``peak_share`` of the song: where the analysis labels more of it chorus (seen on the RWC songs where
the human choruses were not the brightest), only the loudest chorus sections get the peak. Numbers in
``data/lighting/dynamics.toml``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from gunbu.lighting.cues import LightCue, LightTrack, rgb_to_hex
from gunbu.music.model import MusicAnalysis
from gunbu.tables import packaged_table


@dataclass(frozen=True)
class DynamicsParams:
    floor: float
    peak_labels: tuple[str, ...]
    peak_gap: float
    peak_share: float
    build_counts: int
    max_gain: float
    min_gain: float
    samples_per_count: int


DYNAMICS: DynamicsParams = packaged_table(DynamicsParams, "lighting/dynamics.toml")


def section_levels(music: MusicAnalysis, p: DynamicsParams = DYNAMICS) -> np.ndarray:
    """The level (0..1 of the peak) of each section of ``music.sections``."""
    intensity = np.asarray(music.intensity, dtype=float)
    means = []
    for s in music.sections:
        seg = intensity[int(s.start_count) : max(int(s.end_count), int(s.start_count) + 1)]
        means.append(float(seg.mean()) if len(seg) else 0.0)
    m = np.asarray(means)
    order = np.argsort(np.argsort(m, kind="stable"), kind="stable")
    rank = order / max(len(m) - 1, 1)
    peak = peak_sections(music, m, p)
    top = 1.0 - p.peak_gap if peak.any() else 1.0
    level = p.floor + (top - p.floor) * rank
    level[peak] = 1.0
    return level


def peak_sections(music: MusicAnalysis, means: np.ndarray, p: DynamicsParams = DYNAMICS) -> np.ndarray:
    """Which sections are lit as the peak: the peak-labelled ones (the chorus), loudest first, up to
    ``peak_share`` of the song (the loudest always). Where the analysis calls much of a song chorus,
    only its loudest parts get the full look; the others are lit by their intensity like the rest."""
    size = np.array([max(int(s.end_count) - int(s.start_count), 0) for s in music.sections], dtype=float)
    labelled = [i for i, s in enumerate(music.sections) if s.label in p.peak_labels]
    peak = np.zeros(len(size), dtype=bool)
    used, budget = 0.0, p.peak_share * float(size.sum())
    for i in sorted(labelled, key=lambda i: (-means[i], i)):
        if used == 0.0 or used + size[i] <= budget:
            peak[i] = True
            used += size[i]
    return peak


def count_levels(music: MusicAnalysis, p: DynamicsParams = DYNAMICS) -> np.ndarray:
    """The level of every count, with a build over the ``build_counts`` before each peak section."""
    n = int(music.n_counts)
    out = np.zeros(n)
    levels = section_levels(music, p)
    for s, lv in zip(music.sections, levels, strict=True):
        out[int(s.start_count) : int(s.end_count)] = lv
    for s, lv in zip(music.sections, levels, strict=True):
        b = int(s.start_count)
        a = max(0, b - p.build_counts)
        if lv >= 1.0 and b > 0 and out[b - 1] < lv:
            # rising count by count from the level before, to just under the peak on its last count
            out[a:b] = np.linspace(out[a], lv, b - a + 2)[1:-1]
    return out


def _brightness_per_count(tracks: list[LightTrack], music: MusicAnalysis, samples: int) -> np.ndarray:
    n = int(music.n_counts)
    c = (np.arange(n * samples) + 0.5) / samples
    t = np.array([music.count_to_s(x) for x in c])
    level = np.mean([tr.state_at(t)["intensity"] for tr in tracks if tr.cues], axis=0)
    return np.asarray(level).reshape(n, samples).mean(axis=1)


def _section_means(measured: np.ndarray, music: MusicAnalysis) -> np.ndarray:
    """Each count's section mean of ``measured`` (so the effects keep their rises and falls)."""
    out = np.zeros(len(measured))
    for s in music.sections:
        a, b = int(s.start_count), int(s.end_count)
        if b > a:
            out[a:b] = measured[a:b].mean()
    return out


def apply_dynamics(tracks: list[LightTrack], music: MusicAnalysis, p: DynamicsParams = DYNAMICS) -> None:
    """Scale every track's intensities so each section (and each count of a build) sits at its level.

    Two passes: the first scales to the brightest section; a spot cannot go above full, so a peak
    whose effect leaves spots dark may fall short of it. The second measures again and sets every
    level against the brightness the peak really reached (the ratios between sections are what the
    audience sees)."""
    n = int(music.n_counts)
    if n == 0 or not any(tr.cues for tr in tracks):
        return
    target = count_levels(music, p)
    sec_mean = _section_means(_brightness_per_count(tracks, music, p.samples_per_count), music)
    peak = float(max(sec_mean.max(), 1e-6))
    _scale(tracks, music, np.clip(target * peak / np.maximum(sec_mean, 1e-6), p.min_gain, p.max_gain))
    sec_mean = _section_means(_brightness_per_count(tracks, music, p.samples_per_count), music)
    top = target >= 1.0
    reached = float(sec_mean[top].mean()) if top.any() else float(sec_mean.max())
    gain = np.clip(target * reached / np.maximum(sec_mean, 1e-6), p.min_gain, p.max_gain)
    _scale(tracks, music, np.where(top, np.maximum(gain, 1.0), gain))


def _scale(tracks: list[LightTrack], music: MusicAnalysis, gain: np.ndarray) -> None:
    """Multiply each cue's intensity by its count's ``gain`` (at most full), with a cue on every count
    where the gain changes, so the level steps (and builds) where it should."""
    n = int(music.n_counts)
    starts = np.array([music.count_to_s(k) for k in range(n)])
    steps = [k for k in range(1, n) if abs(gain[k] - gain[k - 1]) > 1e-6]
    for tr in tracks:
        if not tr.cues:
            continue
        have = {round(c.t_s, 6) for c in tr.cues}
        new = [float(starts[k]) for k in steps if round(float(starts[k]), 6) not in have]
        if new:
            st = tr.state_at(np.array(new))
            tr.cues = sorted(
                tr.cues
                + [
                    LightCue(
                        round(t, 6),
                        rgb_to_hex(st["rgb"][i]),
                        float(st["intensity"][i]),
                        float(st["pan_deg"][i]),
                        float(st["tilt_deg"][i]),
                        "dynamics",
                    )
                    for i, t in enumerate(new)
                ],
                key=lambda c: c.t_s,
            )
        out = []
        for c in tr.cues:
            k = int(np.clip(np.searchsorted(starts, c.t_s + 1e-9, side="right") - 1, 0, n - 1))
            out.append(dataclasses.replace(c, intensity=round(float(min(1.0, c.intensity * gain[k])), 4)))
        tr.cues = out
