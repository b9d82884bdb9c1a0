"""Designed transitions: ripples, front row first, peel-offs keep eq. (1)'s paths and the clearance."""

from __future__ import annotations

import numpy as np
import pytest

from gunbu.stage import Stage, patterns, plan_transition
from gunbu.stage.paths import min_clearance
from gunbu.stage.timing import DESIGNS, departure_groups, designed, own_counts

STAGE = Stage()


def _line_to_v():  # noqa: ANN202
    pool = {f.name: f for f in patterns(7, STAGE)}
    return plan_transition(pool["line"].positions, [pool["v"]], STAGE)


@pytest.mark.parametrize("kind", sorted(DESIGNS))
def test_a_design_keeps_the_paths_and_the_clearance(kind: str) -> None:
    tr = _line_to_v()
    out = designed(tr, kind, 8, STAGE, 2, 0.84)
    if kind in ("front_row_first", "back_row_first"):
        assert out is None  # a line is a single row: nobody is in front to go first
        return
    assert out is not None
    assert np.array_equal(out.end, tr.end) and out.crossings == 0
    assert min_clearance(out.start, out.end, out.window, out.detour_m) >= 0.6 - 1e-9
    dep, arr = own_counts(out, 100, 108)
    assert len(set(dep)) > 1 or len(set(arr)) > 1  # not everybody together
    assert all(float(d).is_integer() and float(a).is_integer() for d, a in zip(dep, arr, strict=True))
    assert min(dep) == 100 and max(arr) == 108


def test_a_ripple_runs_left_to_right() -> None:
    tr = _line_to_v()
    out = designed(tr, "ripple_left_to_right", 8, STAGE, 2, 0.84)
    assert out is not None
    dep, _ = own_counts(out, 0, 8)
    moving = np.linalg.norm(tr.end - tr.start, axis=1) > 1e-6
    order = np.argsort(tr.start[:, 0])
    d = np.asarray(dep)[order][moving[order]]
    assert np.all(np.diff(d) >= 0)


def test_front_row_first_arrives_together_on_the_last_count() -> None:
    start = np.array([[-2.4, 1.0], [0.0, 1.0], [2.4, 1.0], [-1.2, -1.0], [1.2, -1.0]])
    end = start + np.array([0.0, 1.5])
    from gunbu.stage import Formation

    tr = plan_transition(start, [Formation("moved", "staggered", end)], STAGE)
    out = designed(tr, "front_row_first", 6, STAGE, 2, 0.84)
    assert out is not None
    dep, arr = own_counts(out, 0, 6)
    assert set(arr) == {6.0}
    assert max(dep[:3]) < min(dep[3:])


def test_too_few_counts_leave_no_room_for_a_design() -> None:
    tr = _line_to_v()
    need = int(np.ceil(tr.longest_distance_m / 0.84))
    assert designed(tr, "peel_off", need, STAGE, 2, 0.84) is None


def test_dancers_who_stay_are_in_the_first_group() -> None:
    start = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    g = departure_groups(start, np.array([False, True, True]), "x", 4)
    assert g[0] == 0 and g[1] < g[2]


def test_the_planner_and_the_measure_count_crossings_by_one_rule_on_designed_transitions() -> None:
    # Every designed timing between library formations: the planner's count (the rule on its final
    # paths) and gunbu evaluate's (the rule on show.json's rounded paths sampled in time) agree, at 0.
    from gunbu.canonical import rounded
    from gunbu.metrics.group import path_crossings
    from gunbu.show.document import _transition_paths

    pool = patterns(7, STAGE)
    checked = 0
    for a in pool[:6]:
        for b in pool[:6]:
            if a.name == b.name:
                continue
            tr = plan_transition(a.positions, [b], STAGE)
            for kind in sorted(DESIGNS):
                out = designed(tr, kind, 8, STAGE, 2, 0.84)
                if out is None:
                    continue
                paths = [np.asarray(p, dtype=float) for p in rounded(_transition_paths(out, 8))]
                assert out.crossings == len(out.crossing_pairs()) == path_crossings(paths) == 0
                checked += 1
    assert checked >= 10


def test_farthest_first_fits_where_the_longest_path_leaves_no_slack() -> None:
    from gunbu.stage.timing import FARTHEST_FIRST

    tr = _line_to_v()
    d = tr.distances_m
    counts = int(max(2, np.ceil(d.max() / 0.84 - 1e-9)))  # exactly what the longest path needs
    assert designed(tr, "ripple_left_to_right", counts, STAGE, 2, 0.84) is None
    out = designed(tr, FARTHEST_FIRST, counts, STAGE, 2, 0.84)
    assert out is not None and out.crossings == 0
    assert min_clearance(out.start, out.end, out.window, out.detour_m) >= 0.6 - 1e-9
    dep, arr = own_counts(out, 0, counts)
    moving = d > 1e-6
    assert set(np.asarray(arr)[moving]) == {float(counts)}  # everyone arrives on the count
    # the longer the way, the earlier the departure, and each walks at most the comfortable step
    order = np.argsort(-d[moving])
    assert np.all(np.diff(np.asarray(dep)[moving][order]) >= 0)
    assert np.all(d[moving] <= (counts - np.asarray(dep)[moving]) * 0.84 + 1e-9)
    assert designed(tr, FARTHEST_FIRST, counts - 1, STAGE, 2, 0.84) is None  # too short for the longest
