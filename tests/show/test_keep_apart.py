"""Moves' own travel never carries two dancers into each other (collision frame rate 0)."""

from __future__ import annotations

import numpy as np

from gunbu.show.spacing import keep_bodies_apart


def two_dancers_stepping_together(frames: int = 90) -> tuple[np.ndarray, np.ndarray]:
    mark = np.zeros((2, frames, 2))
    mark[0, :, 0], mark[1, :, 0] = -0.6, 0.6  # marks 1.2 m apart
    t = np.sin(np.linspace(0, np.pi, frames))  # out and back, 0.5 m each at the middle
    root = np.zeros((2, frames, 3))
    root[:, :, 1] = 0.95
    root[0, :, 0] = mark[0, :, 0] + 0.5 * t
    root[1, :, 0] = mark[1, :, 0] - 0.5 * t
    return root, mark


def test_dancers_stepping_into_each_other_are_kept_apart() -> None:
    root, mark = two_dancers_stepping_together()
    assert np.abs(root[0, :, 0] - root[1, :, 0]).min() < 0.3
    touched = keep_bodies_apart(root, mark, 0.7, smooth_frames=5)
    assert touched > 0
    assert np.abs(root[0, :, 0] - root[1, :, 0]).min() >= 0.7 - 1e-9
    # far from the close frames the move is danced in full
    assert np.isclose(root[0, 2, 0] - mark[0, 2, 0], 0.5 * np.sin(np.pi * 2 / 89), atol=1e-3)


def test_dancers_far_apart_are_left_alone() -> None:
    root, mark = two_dancers_stepping_together()
    mark[1, :, 0] += 3.0
    root[1, :, 0] += 3.0
    before = root.copy()
    assert keep_bodies_apart(root, mark, 0.7, smooth_frames=5) == 0
    assert np.array_equal(root, before)


def test_a_move_danced_on_the_outermost_mark_stays_on_the_stage() -> None:
    from gunbu.show.spacing import keep_on_stage

    frames = 60
    mark = np.zeros((1, frames, 2))
    mark[0, :, 0] = 4.5  # 0.5 m from the edge of a 10 m stage
    root = np.zeros((1, frames, 3))
    root[0, :, 0] = 4.5 + 0.55 * np.sin(np.linspace(0, np.pi, frames))  # a grapevine toward the edge
    assert root[0, :, 0].max() > 5.0 - 0.3
    keep_on_stage(root, mark, 5.0, 4.0, 0.3, smooth_frames=4)
    assert root[0, :, 0].max() <= 5.0 - 0.3
    assert root[0, 0, 0] == 4.5


def test_a_dancer_held_back_by_one_neighbour_is_not_walked_into_by_another() -> None:
    # Three in a row 1.2 m apart; the middle one's step carries it 0.9 m toward the right one while
    # the left one's step carries it 1.5 m toward the middle: damping the middle for its right
    # neighbour leaves it where the left one arrives unless the pairs are checked again.
    frames = 90
    t = np.sin(np.linspace(0, np.pi, frames))
    mark = np.zeros((3, frames, 2))
    for k, x in enumerate((-1.2, 0.0, 1.2)):
        mark[k, :, 0] = x
    root = np.zeros((3, frames, 3))
    root[:, :, 0] = mark[:, :, 0]
    root[0, :, 0] += 1.5 * t
    root[1, :, 0] += 0.9 * t
    keep_bodies_apart(root, mark, 0.7, smooth_frames=5)
    xs = root[:, :, 0]
    gaps = np.minimum(np.abs(xs[0] - xs[1]), np.abs(xs[1] - xs[2]))
    assert gaps.min() >= 0.7 - 1e-6
