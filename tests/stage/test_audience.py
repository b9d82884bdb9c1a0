"""Formations seen from the house: nobody hidden, back rows in windows, the front-centre place."""

from __future__ import annotations

import numpy as np
import pytest

from gunbu.stage import Formation, Stage, patterns
from gunbu.stage.audience import (
    audience_ready,
    front_centre_place,
    front_pair_places,
    hidden_by,
    hidden_mask,
    open_windows,
)

STAGE = Stage()


def test_a_dancer_straight_behind_another_is_hidden() -> None:
    # issue 18: dancer 2 at x -1.0 behind dancer 3 at x -1.2 shows only their number tag
    p = np.array([[-1.0, -0.6], [-1.2, 0.8]])
    assert hidden_mask(p, STAGE).tolist() == [True, False]
    assert hidden_by(p, STAGE) == [(1, 0)]


def test_a_back_row_dancer_in_a_window_is_seen() -> None:
    p = np.array([[-1.2, 1.0], [1.2, 1.0], [0.0, -1.0]])
    assert not hidden_mask(p, STAGE).any()


def test_dancers_side_by_side_never_hide_each_other() -> None:
    p = np.array([[x, 0.0] for x in (-2.4, -1.2, 0.0, 1.2, 2.4)])
    assert not hidden_mask(p, STAGE).any()


@pytest.mark.parametrize("n", [3, 5, 7, 9, 12])
def test_every_pattern_opened_into_windows_hides_nobody_and_keeps_spacing(n: int) -> None:
    ready = audience_ready(patterns(n, STAGE), STAGE)
    assert len(ready) >= 5
    for f in ready:
        assert not hidden_mask(f.positions, STAGE).any(), f.name
        assert f.min_spacing_m() >= STAGE.min_spacing_m - 1e-9, f.name
        assert STAGE.contains(f.positions), f.name


def test_windows_move_dancers_sideways_only_and_keep_a_symmetric_pattern_symmetric() -> None:
    pyramid = next(f for f in patterns(7, STAGE) if f.name == "pyramid")
    assert hidden_mask(pyramid.positions, STAGE).any()
    out = open_windows(pyramid, STAGE)
    assert out is not None
    assert np.allclose(out.positions[:, 1], pyramid.positions[:, 1])
    assert "lr_symmetric" in out.families
    assert not hidden_mask(out.positions, STAGE).any()


def test_a_formation_nobody_hides_in_is_left_as_drawn() -> None:
    line = next(f for f in patterns(7, STAGE) if f.name == "line")
    assert open_windows(line, STAGE) is line


def test_a_column_too_long_for_a_narrow_stage_cannot_be_opened() -> None:
    narrow = Stage(width_m=1.5, depth_m=12.0)
    column = Formation("column", "line", np.array([[0.0, z] for z in (-3.0, -1.5, 0.0, 1.5, 3.0)]))
    assert open_windows(column, narrow) is None


def test_front_centre_is_the_most_downstage_place_on_the_centre_line() -> None:
    v = np.array([[-2.0, 0.0], [2.0, 0.0], [0.0, 1.5], [0.0, -1.5]])
    assert front_centre_place(v, STAGE) == 2
    assert front_centre_place(np.array([[-1.0, 0.0], [1.0, 0.0]]), STAGE) is None


def test_an_even_group_has_a_front_centre_pair() -> None:
    p = np.array([[-0.9, 1.0], [0.9, 1.0], [-2.7, 0.0], [2.7, 0.0]])
    assert front_pair_places(p, STAGE) == (0, 1)


def test_a_crowd_beyond_the_window_limit_is_left_as_drawn_and_a_group_is_opened_once() -> None:
    """windows_opened: a crowd beyond [windows] max_dancers stays as drawn (its solve took minutes
    for 64 dancers and a crowd hides anyway); a group's opening is solved once and kept."""
    from gunbu.stage.audience import WINDOWS, hidden_mask, windows_opened

    stage = Stage()
    crowd = next(f for f in patterns(WINDOWS.max_dancers + 4, stage) if hidden_mask(f.positions, stage).any())
    assert windows_opened(crowd, stage) is crowd
    group = next(f for f in patterns(7, stage) if hidden_mask(f.positions, stage).any())
    first = windows_opened(group, stage)
    assert first is not None and first is not group
    assert not hidden_mask(first.positions, stage).any()
    assert windows_opened(group, stage) is first
