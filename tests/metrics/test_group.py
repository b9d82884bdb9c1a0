"""Crossings, collisions, clearance and travel on dancers whose paths are known by construction."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gunbu.metrics.group import (
    collision_frame_rate,
    min_body_gap_m,
    path_crossings,
    travel_against_optimum,
)


def crossing_pair(n_frames: int = 41) -> np.ndarray:
    """A walks (−2, 0)→(2, 0), B walks (0, −2)→(0, 2), same speed: both at the centre at frame 20."""
    u = np.linspace(0.0, 1.0, n_frames)
    a = np.stack([-2 + 4 * u, np.zeros_like(u)], axis=1)
    b = np.stack([np.zeros_like(u), -2 + 4 * u], axis=1)
    return np.stack([a, b], axis=1)  # (F, 2 dancers, 2)


def test_two_dancers_crossing_collide_for_the_frames_closer_than_two_radii():
    # distance = √2 |x| with x = −2 + 0.1 f; closer than 0.6 m while |x| < 0.424: frames 16..24.
    pos = crossing_pair()
    assert collision_frame_rate(pos, body_radius_m=0.3) == pytest.approx(9 / 41)


def test_two_dancers_crossing_meet_so_the_clearance_is_minus_two_radii():
    assert min_body_gap_m(crossing_pair(), body_radius_m=0.3) == pytest.approx(-0.6)


def test_crossing_paths_count_once():
    pos = crossing_pair()
    assert path_crossings([pos[:, 0], pos[:, 1]]) == 1


def test_parallel_paths_do_not_cross_and_keep_their_gap():
    u = np.linspace(0, 1, 21)[:, None]
    a = np.hstack([-2 + 4 * u, np.zeros_like(u)])
    b = np.hstack([-2 + 4 * u, np.full_like(u, 1.5)])
    assert path_crossings([a, b]) == 0
    pos = np.stack([a, b], axis=1)
    assert collision_frame_rate(pos, 0.3) == 0.0
    assert min_body_gap_m(pos, 0.3) == pytest.approx(1.5 - 0.6)


def test_a_curved_path_around_the_other_does_not_cross():
    straight = np.array([[0.0, 0.0], [0.0, 4.0]])
    around = np.array([[-1.0, 2.0], [-1.0, 5.0], [1.0, 5.0], [1.0, 2.0]])  # a U over the top end
    assert path_crossings([straight, around]) == 0
    through = np.array([[-1.0, 2.0], [1.0, 2.0]])
    assert path_crossings([straight, through]) == 1


def sampled(start, end, depart: float, arrive: float, samples: int = 17) -> np.ndarray:
    """A straight walk sampled evenly in time over the transition (show.json), moving in [depart, arrive]."""
    u = np.linspace(0.0, 1.0, samples)
    v = np.clip((u - depart) / (arrive - depart), 0.0, 1.0)[:, None]
    return np.round(np.asarray(start) + v * (np.asarray(end) - np.asarray(start)), 4)


def test_a_handover_is_not_a_crossing_but_arriving_before_the_other_left_is():
    # B leaves (0, 0) in the first half; A arrives there in the second half: a handover.
    leaver = sampled([0.0, 0.0], [0.0, 2.0], 0.0, 0.5)
    arriver = sampled([-2.0, -1.0], [0.0, 0.0], 0.5, 1.0)
    assert path_crossings([leaver, arriver]) == 0
    # A is on the spot before B has left it: the same floor paths, a crossing.
    late = sampled([0.0, 0.0], [0.0, 2.0], 0.75, 1.0)
    early = sampled([-2.0, -1.0], [0.0, 0.0], 0.0, 0.5)
    assert path_crossings([late, early]) == 1


def test_arriving_on_a_standing_dancers_spot_or_touching_a_path_mid_way_is_a_crossing():
    standing = sampled([0.0, 0.0], [0.0, 0.0], 0.0, 1.0)
    arriver = sampled([-2.0, 0.0], [0.0, 0.0], 0.0, 1.0)
    assert path_crossings([standing, arriver]) == 1
    row = sampled([-2.0, 1.0], [2.0, 1.0], 0.0, 1.0)
    up = sampled([0.0, -1.0], [0.0, 1.0], 0.0, 1.0)  # ends on the middle of the row's path
    assert path_crossings([row, up]) == 1


def test_a_train_along_a_row_is_not_a_crossing_an_overtake_is():
    front = sampled([0.0, 1.0], [2.0, 1.0], 0.0, 1.0)
    back = sampled([-1.0, 1.0], [1.0, 1.0], 0.0, 1.0)  # ends where the front one was, order kept
    assert path_crossings([front, back]) == 0
    overtake = sampled([-1.0, 1.0], [3.0, 1.0], 0.0, 1.0)
    assert path_crossings([front, overtake]) == 1


def test_the_measure_and_the_planner_agree_on_a_staggered_transition():
    from gunbu.stage.transition import transition_crossings

    start = np.array([[0.0, 0.0], [-2.0, -1.0], [1.5, 0.0]])
    end = np.array([[0.0, 2.0], [0.0, 0.0], [1.5, 0.0]])
    for window in ([[0.0, 0.5], [0.5, 1.0], [0.0, 1.0]], [[0.75, 1.0], [0.0, 0.5], [0.0, 1.0]]):
        w = np.array(window)
        planner = len(transition_crossings(start, end, w, np.zeros((3, 2))))
        paths = [sampled(start[k], end[k], w[k, 0], w[k, 1]) for k in range(3)]
        assert path_crossings(paths) == planner


def test_walking_through_a_standing_dancer_is_a_crossing():
    standing = np.array([[0.0, 1.0]])
    walker = np.array([[0.0, 0.0], [0.0, 2.0]])
    assert path_crossings([standing, walker]) == 1


def test_three_dancers_count_crossing_pairs():
    a = np.array([[-2.0, 0.0], [2.0, 0.0]])
    b = np.array([[0.0, -2.0], [0.0, 2.0]])
    c = np.array([[1.0, -2.0], [1.0, 2.0]])  # crosses a, parallel to b
    assert path_crossings([a, b, c]) == 2


def test_travel_against_the_optimum_of_a_swapped_assignment():
    # A at (0,0) and B at (2,0) go to (2,1) and (0,1): crossed paths of √5 each; the optimum is 1 + 1.
    start = np.array([[0.0, 0.0], [2.0, 0.0]])
    end = np.array([[2.0, 1.0], [0.0, 1.0]])
    tr = travel_against_optimum(start, end)
    assert tr["total_m"] == pytest.approx(2 * math.sqrt(5))
    assert tr["optimum_total_m"] == pytest.approx(2.0)
    assert tr["longest_m"] == pytest.approx(math.sqrt(5))
    assert tr["optimum_longest_m"] == pytest.approx(1.0)
    assert path_crossings([np.vstack([s, e]) for s, e in zip(start, end, strict=True)]) == 1


def test_travel_uses_the_path_length_when_paths_are_given():
    start = np.array([[0.0, 0.0]])
    end = np.array([[2.0, 0.0]])
    detour = [np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])]
    tr = travel_against_optimum(start, end, detour)
    assert tr["total_m"] == pytest.approx(2 * math.sqrt(2))
    assert tr["optimum_total_m"] == pytest.approx(2.0)


grid_points = st.lists(
    st.tuples(st.integers(-10, 10), st.integers(-8, 8)), min_size=2, max_size=7, unique=True
)


@settings(max_examples=60, deadline=None)
@given(grid_points, st.randoms(use_true_random=False))
def test_optimal_straight_assignment_never_crosses_and_never_beats_itself(pts, rnd):
    # A minimum-total Euclidean assignment has no crossing straight paths (so METHOD eq. (1)'s
    # N_intersect = 0 is met by the optimum the travel ratio compares against).
    from scipy.optimize import linear_sum_assignment

    start = np.array(pts, dtype=float) * 0.5
    end = start[::-1] * 0.9 + np.array([0.137, -0.211])
    order = list(range(len(end)))
    rnd.shuffle(order)
    tr = travel_against_optimum(start, end[order])
    assert tr["optimum_total_m"] <= tr["total_m"] + 1e-9
    cost = np.linalg.norm(start[:, None] - end[None], axis=2)
    _, cols = linear_sum_assignment(cost)
    straight = [np.vstack([start[i], end[cols[i]]]) for i in range(len(start))]
    assert path_crossings(straight) == 0


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 6), st.integers(0, 10_000), st.floats(-3, 3), st.floats(-3, 3))
def test_collision_rate_ignores_moving_the_whole_group_and_renumbering_it(n, seed, dx, dz):
    rng = np.random.default_rng(seed)
    pos = rng.uniform(-3, 3, size=(30, n, 2))
    base = collision_frame_rate(pos, 0.3)
    moved = pos + np.array([dx, dz])
    renumbered = pos[:, rng.permutation(n)]
    assert collision_frame_rate(moved, 0.3) == pytest.approx(base)
    assert collision_frame_rate(renumbered, 0.3) == base


def test_a_dancer_walking_over_the_stage_edge_is_off_stage_for_those_frames():
    from gunbu.metrics.group import off_stage_frame_rate

    x = np.linspace(0.0, 5.0, 11)  # 10 m wide stage, radius 0.3: over the edge once x > 4.7 (x = 5.0)
    pos = np.stack([np.stack([x, np.zeros_like(x)], axis=1), np.zeros((11, 2))], axis=1)
    assert off_stage_frame_rate(pos, 10.0, 8.0, 0.3) == pytest.approx(1 / 11)
