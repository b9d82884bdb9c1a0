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
