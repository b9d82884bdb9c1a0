"""Captured moves read by what they are (genre, focus, length, level, travel, hits), not by their id."""

from __future__ import annotations

from gunbu.motion import MoveTags
from gunbu.motion.titles import move_title


def captured(**kw) -> MoveTags:
    base = dict(
        category="step", focus="whole", energy=0.6, genre="hiphop", source="gMH_sFM_cAll_d24_mMH5_ch20"
    )
    base.update(kw)
    return MoveTags(**base)


def test_a_captured_move_is_titled_from_its_tags() -> None:
    tags = captured(
        travels=True, travel_kind="walk", travel_family="walk", travel_m=1.24, travel_dir_deg=88.0
    )
    title = move_title("walk_aist_hiphop_fm20_d24_mmh5_e3c5_8", tags, 8, (0.0, 2.0, 4.5))
    assert title == "hiphop full-body eight · walks 1.2 m left · hits 1, 3, 5&"
    assert move_title("walk_aist_hiphop_fm20_d24_mmh5_e3c5_8", tags, 8, (0.0,), short=True) == (
        "hiphop full-body eight · walks 1.2 m left"
    )


def test_a_mirrored_copy_travels_and_turns_the_other_way() -> None:
    tags = captured(
        travels=True, travel_kind="slide", travel_family="slide", travel_m=0.8, travel_dir_deg=90.0
    )
    assert move_title("x", tags, 4) == "hiphop full-body four · slides 0.8 m left"
    # A mirror's tags are reflected where they are made (MoveTags.mirrored); the title reads them.
    assert (
        move_title("x_mirror", tags.mirrored(), 4) == "hiphop full-body four · slides 0.8 m right (mirrored)"
    )
    turn = captured(category="turn", facing_change_deg=180.0, level="low")
    assert move_title("y", turn, 2) == "hiphop turn two · low level · turns 180° left"


def test_accents_floor_work_and_arms() -> None:
    hit = captured(category="accent", focus="upper")
    assert move_title("z_hit", hit, 2, (1.0,)) == "hiphop arms hit · hit on 2"
    floor = captured(genre="break", focus="lower", level="floor")
    assert move_title("b", floor, 1) == "break footwork one · floor work"


def test_authored_and_unknown_moves_keep_their_names() -> None:
    assert move_title("step_touch", MoveTags(category="step", focus="lower", energy=0.4), 2) == "step touch"
