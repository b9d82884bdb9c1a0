"""The light show's dynamics: the chorus brightest, the quietest passage darkest, a build into it."""

from __future__ import annotations

import numpy as np
from lighting_helpers import make_energy, make_music, make_plan

from gunbu.lighting import design_lights
from gunbu.lighting.dynamics import DYNAMICS, count_levels, section_levels
from gunbu.metrics.staging import tracks_light_ratio


def _mean_in(tracks, music, a: int, b: int) -> float:  # noqa: ANN001
    t = np.linspace(music.count_to_s(a), music.count_to_s(b) - 1e-3, 40)
    return float(np.mean([tr.state_at(t)["intensity"] for tr in tracks]))


def test_the_chorus_is_the_peak_and_the_quietest_section_the_floor() -> None:
    m = make_music()
    levels = section_levels(m)
    labels = [s.label for s in m.sections]
    assert levels[labels.index("chorus")] == 1.0
    others = [lv for lv, lab in zip(levels, labels, strict=True) if lab != "chorus"]
    assert max(others) <= 1.0 - DYNAMICS.peak_gap + 1e-9
    assert min(others) == DYNAMICS.floor


def test_the_light_builds_into_the_chorus() -> None:
    m = make_music()
    lv = count_levels(m)
    chorus = next(s for s in m.sections if s.label == "chorus")
    build = lv[chorus.start_count - DYNAMICS.build_counts : chorus.start_count]
    assert np.all(np.diff(build) > 0) and build[-1] < 1.0 <= lv[chorus.start_count]


def test_the_chorus_is_lit_brighter_than_the_verse_by_a_fifth() -> None:
    plan = make_plan()
    tracks = design_lights(plan, make_energy(), seed=3)
    m = plan.music
    sections = [(s.start_s, s.end_s, s.label) for s in m.sections]
    assert tracks_light_ratio(tracks, sections) >= 1.2
    intro = next(s for s in m.sections if s.label == "intro")
    chorus = next(s for s in m.sections if s.label == "chorus")
    assert _mean_in(tracks, m, intro.start_count, intro.end_count) < _mean_in(
        tracks, m, chorus.start_count, chorus.end_count
    )


def _sections_song(labels: list[str], intensity: list[float], counts: int):  # noqa: ANN202
    """A 120 BPM song of ``counts``-count sections with these labels, each at one intensity."""
    from gunbu.music.model import MusicAnalysis, Section

    n = len(labels) * counts
    secs = tuple(
        Section(lab, i * counts * 0.5, (i + 1) * counts * 0.5, i * counts, (i + 1) * counts)
        for i, lab in enumerate(labels)
    )
    return MusicAnalysis(
        duration_s=n * 0.5,
        tempo_bpm=120.0,
        counts_s=tuple(i * 0.5 for i in range(n)),
        downbeats_s=(),
        eights=(),
        sections=secs,
        accents=(),
        repetitions=(),
        intensity=tuple(v for v in intensity for _ in range(counts)),
    )


def test_only_the_loudest_choruses_are_the_peak_when_most_of_the_song_is_chorus():
    # Four of five sections labelled chorus: only the loudest, up to peak_share of the song, get the
    # full level; the quieter "choruses" are lit by their intensity like the rest.
    from gunbu.lighting.dynamics import DYNAMICS, section_levels

    music = _sections_song(["A", "chorus", "chorus", "chorus", "chorus"], [0.5, 0.6, 0.9, 0.55, 0.65], 8)
    level = section_levels(music)
    assert DYNAMICS.peak_share < 0.4
    assert level[2] == 1.0  # the loudest chorus
    assert all(level[i] <= 1.0 - DYNAMICS.peak_gap + 1e-9 for i in (0, 1, 3, 4))
    assert level[4] > level[1] > level[3]  # the others by their intensity


def test_a_chorus_whose_effect_leaves_spots_dark_still_outshines_the_verse():
    # The chorus's effect lights half the spots at full (mean 0.5), the verse's all ten at 0.8: a spot
    # cannot go above full, so the verse must come down to its level under what the chorus reached.
    from gunbu.lighting.cues import LightCue, LightTrack
    from gunbu.lighting.dynamics import apply_dynamics

    c = 16
    music = _sections_song(["intro", "A", "chorus"], [0.2, 0.6, 0.9], c)

    def cues(levels: tuple[float, float, float]) -> list[LightCue]:
        out = []
        for i, lv in enumerate(levels):
            for t in (i * c * 0.5, (i + 1) * c * 0.5 - 0.01):
                out.append(LightCue(t, "#ffffff", lv, 0.0, 0.0, "test"))
        return out

    tracks = [LightTrack(k, np.zeros(3), 20.0, cues((0.3, 0.8, 1.0 if k < 5 else 0.0))) for k in range(10)]
    apply_dynamics(tracks, music)
    sections = [(s.start_s, s.end_s, s.label) for s in music.sections]
    ratio = tracks_light_ratio(tracks, sections)
    assert ratio >= 1.0 / (1.0 - DYNAMICS.peak_gap) - 0.05
