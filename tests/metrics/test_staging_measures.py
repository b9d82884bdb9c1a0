"""The staging measures read from show.json (gunbu evaluate)."""

from __future__ import annotations

from gunbu.metrics import staging

STAGE = {"width_m": 10.0, "depth_m": 8.0, "min_spacing_m": 1.2, "body_radius_m": 0.3}


def _doc(formations, transitions=(), moves=()):  # noqa: ANN001, ANN202
    return {
        "stage": STAGE,
        "formations": list(formations),
        "transitions": list(transitions),
        "moves": list(moves),
    }


def test_a_dancer_behind_another_counts_as_hidden_formation_time() -> None:
    hidden = {"start_count": 0, "end_count": 16, "positions": [[0.0, 1.0], [0.1, -1.0], [2.0, 0.0]]}
    clear = {"start_count": 20, "end_count": 36, "positions": [[0.0, 1.0], [1.2, -1.0], [-1.2, -1.0]]}
    assert staging.hidden_share(_doc([hidden, clear])) == 0.5
    assert staging.front_centre_dancers(_doc([hidden, clear])) == 1
    assert staging.depth_share(_doc([hidden, clear])) == 2.0 / 8.0


def test_staggered_transitions_are_those_whose_dancers_leave_or_arrive_apart() -> None:
    together = {"departure_counts": [10, 10], "arrival_counts": [14, 14]}
    ripple = {"departure_counts": [10, 11], "arrival_counts": [13, 14]}
    assert staging.staggered_share(_doc([], [together, ripple])) == 0.5


def test_a_canon_reports_its_order_offset_and_stage_order() -> None:
    f = {"start_count": 0, "end_count": 32, "positions": [[-2.0, 0.0], [0.0, 0.0], [2.0, 0.0]]}
    moves = [
        {
            "dancer": k + 1,
            "move": "punch_up",
            "start_count": 8 + 2 * k,
            "end_count": 12 + 2 * k,
            "role": "canon",
            "reason": "r",
        }
        for k in range(3)
    ]
    (c,) = staging.canon_report(_doc([f], [], moves))
    assert c == {"start_count": 8, "order": [1, 2, 3], "offset_counts": 2.0, "stage_order": "left to right"}


def test_level_eights_count_some_dancers_low_while_the_others_stand() -> None:
    def mv(k: int, a: int, level: str | None) -> dict:
        return {
            "dancer": k,
            "move": "x",
            "start_count": a,
            "end_count": a + 8,
            "role": "group",
            "reason": "",
        } | ({"level": level} if level else {})

    moves = [
        mv(1, 0, "low"),
        mv(2, 0, None),
        mv(1, 8, "low"),
        mv(2, 8, "low"),
        mv(1, 16, None),
        mv(2, 16, None),
    ]
    assert staging.level_eights(_doc([], [], moves)) == 1  # all low (8) and nobody low (16) do not count
