"""Levels (issue 18 item 3): some dancers low while the others stand, where the music breathes — said
in --explain and marked in the plan's slots (show.json's ``level``)."""

from __future__ import annotations

import numpy as np
import pytest
from choreo_helpers import _still_clip, build_test_library, make_music

from gunbu.choreo import plan
from gunbu.choreo.levels import who_goes_low
from gunbu.choreo.rules import default_rules
from gunbu.motion import Library, MoveTags
from gunbu.show.document import _plan_entries

SONG = [("intro", 16), ("A", 32), ("B", 16), ("chorus", 32), ("bridge", 32), ("chorus", 32), ("outro", 16)]
QUIET = {"A": 0.25, "bridge": 0.15, "chorus": 0.9, "B": 0.6}


def _intensity(c: int) -> float:
    bounds = np.cumsum([0] + [n for _, n in SONG])
    label = SONG[int(np.searchsorted(bounds, c, side="right")) - 1][0]
    return QUIET.get(label, 0.4)


def _library() -> Library:
    clips = list(build_test_library().clips())
    for name, counts, cat, energy in (("kneel_arms", 4, "arm", 0.3), ("low_sweep", 8, "full_body", 0.4)):
        tags = MoveTags(category=cat, focus="whole", energy=energy, level="low")
        clips.append(_still_clip(name, counts, tags, (0.0,)))
    # A low jump: never used by the levels device (the stamina budget).
    clips.append(
        _still_clip("low_jump", 4, MoveTags(category="jump", focus="lower", energy=0.3, level="low"), (0.0,))
    )
    return Library(clips)


@pytest.fixture(scope="module")
def levels_plan(stage):  # noqa: ANN001, ANN201
    return plan(make_music(110, SONG, intensity=_intensity), 7, _library(), stage, seed=1)


def test_some_dancers_go_low_while_the_others_stand(levels_plan) -> None:  # noqa: ANN001
    decisions = [d for d in levels_plan.decisions if d.rule == "levels"]
    assert decisions
    for d in decisions:
        low = [
            s
            for s in levels_plan.slots
            if d.start_count <= s.start_count < d.end_count and s.reason.startswith("levels:")
        ]
        who = {s.dancer for s in low}
        assert who == set(d.dancers)
        assert 0 < len(who) < levels_plan.n_dancers  # some, never everybody
        assert all(s.level == "low" and s.move != "low_jump" for s in low)
        assert "low while the others stand" in d.reason


def test_levels_are_placed_where_the_rules_say(levels_plan) -> None:  # noqa: ANN001
    reasons = " ".join(d.reason for d in levels_plan.decisions if d.rule == "levels")
    assert "the music breathes" in reasons or "rising into" in reasons
    gap = default_rules().formation.levels.min_gap_counts
    starts = sorted(d.start_count for d in levels_plan.decisions if d.rule == "levels")
    assert all(b - a >= gap for a, b in zip(starts, starts[1:], strict=False))


def test_show_json_marks_the_low_moves(levels_plan) -> None:  # noqa: ANN001
    moves = _plan_entries(levels_plan)["moves"]
    low = [m for m in moves if m.get("level") == "low"]
    assert low and all(m["move"] in ("kneel_arms", "low_sweep", "low_jump") for m in low)
    assert not any("level" in m for m in moves if m["move"] not in ("kneel_arms", "low_sweep", "low_jump"))


def test_who_goes_low_front_row_alternate_and_around_the_featured() -> None:
    rows = np.array(
        [[-1.5, 1.0], [0.0, 1.0], [1.5, 1.0], [-2.2, -1.0], [-0.7, -1.0], [0.7, -1.0], [2.2, -1.0]]
    )
    low, why = who_goes_low(rows, (), 0.4)
    assert low == [0, 1, 2] and "front row" in why
    line = np.array([[x, 0.0] for x in (-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0)])
    low, why = who_goes_low(line, (), 0.4)
    assert low == [1, 3, 5] and "alternate" in why  # every other dancer, mirror symmetric
    even = np.array([[x, 0.0] for x in (-2.5, -1.5, -0.5, 0.5, 1.5, 2.5)])
    low, _ = who_goes_low(even, (), 0.4)
    assert sorted(-even[k, 0] for k in low) == sorted(even[k, 0] for k in low)  # symmetric pairs
    low, why = who_goes_low(rows, (1,), 0.4)
    assert low == [0, 2, 3, 4, 5, 6] and "featured dancer 2" in why


def test_levels_are_deterministic(stage) -> None:  # noqa: ANN001
    music = make_music(110, SONG, intensity=_intensity)
    a = plan(music, 5, _library(), stage, seed=3)
    b = plan(music, 5, _library(), stage, seed=3)
    assert a.slots == b.slots
