"""Staging for the house (issue 18): windows, depth, a rotating front centre, featured dancers,
designed transitions, canons spaced by the tempo — each with every earlier guarantee kept."""

from __future__ import annotations

import numpy as np
import pytest
from choreo_helpers import make_music

import gunbu.choreo.allocation as alloc
from gunbu.choreo import plan
from gunbu.choreo.rules import default_rules
from gunbu.music.model import Repetition
from gunbu.stage.audience import front_centre_place, front_centre_places, hidden_mask

SONG = [
    ("intro", 16),
    ("A", 32),
    ("B", 32),
    ("chorus", 32),
    ("A", 32),
    ("B", 32),
    ("chorus", 32),
    ("bridge", 32),
    ("chorus", 32),
    ("outro", 16),
]


def _energy(c: int) -> float:
    # verses calm, choruses loud, the bridge quietest
    bounds = np.cumsum([0] + [n for _, n in SONG])
    label = SONG[int(np.searchsorted(bounds, c, side="right")) - 1][0]
    return {"chorus": 0.9, "bridge": 0.2, "intro": 0.3, "outro": 0.3}.get(label, 0.5)


@pytest.fixture(scope="module")
def song_plan(test_library, stage):  # noqa: ANN001, ANN201
    return plan(make_music(120, SONG, intensity=_energy), 7, test_library, stage, seed=2)


def test_nobody_is_hidden_in_any_formation(song_plan, stage) -> None:  # noqa: ANN001
    for f in song_plan.formations:
        assert not hidden_mask(f.positions, stage).any(), f.formation.name


def test_the_song_uses_the_depth_of_the_stage(song_plan, stage) -> None:  # noqa: ANN001
    z = np.concatenate([f.positions[:, 1] for f in song_plan.formations])
    assert np.ptp(z) >= 0.6 * stage.depth_m


def test_the_front_centre_place_goes_round(song_plan, stage) -> None:  # noqa: ANN001
    who = {front_centre_place(f.positions, stage) for f in song_plan.formations} - {None}
    assert len(who) >= 3


def test_a_chorus_features_a_dancer_out_in_front(song_plan) -> None:  # noqa: ANN001
    featured = [f for f in song_plan.formations if f.featured]
    assert featured
    for f in featured:
        k = f.featured[0]
        assert f.positions[k, 1] == pytest.approx(f.positions[:, 1].max())
    assert any(d.rule == "featured" for d in song_plan.decisions)


def test_transitions_are_staged_and_keep_the_guarantees(song_plan, stage) -> None:  # noqa: ANN001
    trs = song_plan.transitions
    staged = [t for t in trs if np.any(t.transition.window != (0.0, 1.0))]
    assert len(staged) >= 0.3 * len(trs)
    for t in trs:
        assert t.transition.crossings == 0
        assert t.transition.min_clearance_m >= stage.min_clearance_m - 1e-9
        assert 2 <= t.end_count - t.start_count <= 8


def test_formations_sit_where_they_are_placed_not_shifted_by_eq1(song_plan) -> None:  # noqa: ANN001
    assert not any("~shift" in f.formation.name for f in song_plan.formations)


def test_every_travel_and_formation_decision_is_explained(song_plan) -> None:  # noqa: ANN001
    text = song_plan.explain()
    assert "front centre" in text and "rules [formation.audience.depth]" in text
    assert any(w in text for w in ("ripple", "front row first", "peel off", "centre out", "back row first"))


def test_the_canon_offset_follows_the_tempo() -> None:
    rp = default_rules().repetition
    assert alloc.canon_delay(90, rp.canon_delay_tempo_bpm, rp.canon_delays_counts) == 1
    assert alloc.canon_delay(128, rp.canon_delay_tempo_bpm, rp.canon_delays_counts) == 2
    assert alloc.canon_delay(170, rp.canon_delay_tempo_bpm, rp.canon_delays_counts) == 4


def test_a_quick_song_passes_its_canon_two_counts_apart(test_library, stage) -> None:  # noqa: ANN001
    rep = Repetition(4, "melody", (0, 4, 8, 12), (0.0, 1.0, 2.0, 3.0))
    m = make_music(
        128, [("intro", 16), ("A", 32)], repetitions=[rep], intensity=lambda c: 0.3 if c < 16 else 0.7
    )
    p = plan(m, 6, test_library, stage, seed=1)
    canon = [s for s in p.slots if s.role == "canon" and s.start_count < 16]
    assert canon
    starts = sorted({min(s.start_count for s in canon if s.dancer == k) for k in range(6)})
    assert set(np.diff(starts)) == {2}
    # a large, clear move is passed along, not a small one
    assert all(
        test_library.get(s.move).tags.energy >= default_rules().repetition.canon_min_energy for s in canon
    )


def test_a_v_passes_the_canon_out_from_its_point() -> None:
    v = np.array([[-2.8, -1.2], [2.8, -1.2], [-1.4, 0.0], [1.4, 0.0], [0.0, 1.2]])
    order, name = alloc.canon_order(v, reverse=False)
    assert name == "centre out" and order[0] == 4
    assert [abs(v[k, 0]) for k in order] == sorted(abs(v[k, 0]) for k in order)


def test_mirrored_halves_dance_the_mirror_of_their_partner(song_plan) -> None:  # noqa: ANN001
    mirrors = [d for d in song_plan.decisions if d.rule == "mirror"]
    assert mirrors
    for d in mirrors:
        f = song_plan.formation_at(d.start_count)
        p = f.positions
        for r in d.dancers:
            partner = int(np.argmin(np.linalg.norm(p - p[r] * np.array([-1.0, 1.0]), axis=1)))
            mine = [s for s in song_plan.slots_for(r) if d.start_count <= s.start_count < d.end_count]
            theirs = [s for s in song_plan.slots_for(partner) if d.start_count <= s.start_count < d.end_count]
            assert [(s.start_count, s.end_count) for s in mine] == [
                (s.start_count, s.end_count) for s in theirs
            ]
            for a, b in zip(mine, theirs, strict=True):
                # the same move, one of them its mirror
                assert a.move.removesuffix("_mirror") == b.move.removesuffix("_mirror") and a.move != b.move


def test_twelve_dancers_rotate_the_front_centre_pair_and_feature_a_duo(test_library, stage) -> None:  # noqa: ANN001
    # An even, mirror-symmetric group has no centre place (nobody hidden): front centre is the pair
    # either side of the centre line; it goes round, and a chorus features the duo out in front.
    p = plan(make_music(120, SONG, intensity=_energy), 12, test_library, stage, seed=2)
    who = {k for f in p.formations for k in front_centre_places(f.positions, stage)}
    assert len(who) >= 3
    featured = [f for f in p.formations if f.featured]
    assert featured
    for f in featured:
        assert min(f.positions[k, 1] for k in f.featured) == pytest.approx(f.positions[:, 1].max())
        assert not hidden_mask(f.positions, stage).any()


def test_a_song_opening_on_its_chorus_features_a_dancer_from_the_start(test_library, stage) -> None:  # noqa: ANN001
    song = [("chorus", 32), ("A", 32), ("outro", 16)]
    p = plan(make_music(120, song, intensity=0.6), 7, test_library, stage, seed=0)
    first = p.formations[0]
    assert first.start_count == 0 and first.featured
    k = first.featured[0]
    assert first.positions[k, 1] == pytest.approx(first.positions[:, 1].max())
    assert not hidden_mask(first.positions, stage).any()


def test_a_chorus_that_cannot_change_on_its_first_count_changes_later_in_it(test_library, stage) -> None:  # noqa: ANN001
    # The formation of A (from count 24) has stood too short to change again when the chorus starts
    # (count 40): the chorus changes later in it, on an eight. (The song has featured a dancer already,
    # so A does not keep its formation for the chorus: staging.kept_for_chorus.)
    song = [("intro", 24), ("A", 16), ("chorus", 48), ("outro", 16)]
    p = plan(make_music(120, song, intensity=0.6), 7, test_library, stage, seed=0)
    kept = [d for d in p.decisions if d.rule == "held" and "so that the chorus at count 40" in d.reason]
    assert kept and not any(40 < f.start_count < 88 for f in p.formations[1:2])
    song = [("chorus", 24), ("A", 16), ("chorus", 48), ("outro", 16)]
    p = plan(make_music(120, song, intensity=0.6), 7, test_library, stage, seed=0)
    assert any(d.rule == "held" and "chorus at count 40" in d.reason for d in p.decisions)
    late = [f for f in p.formations if 40 < f.start_count < 88]
    assert late and late[0].start_count % 8 == 0
    assert late[0].formation.pattern != p.formations[1].formation.pattern  # a change, not a step out
    assert "downstage" in late[0].formation.name  # where the chorus stands (rules [formation.audience.depth])


def test_a_crowd_beyond_the_window_limit_still_changes_formation() -> None:
    """A crowd (more than [windows] max_dancers) stands as drawn, hidden dancers and all: the change
    of formation is not refused for that (it was, so 24 or 64 dancers kept one formation all song)."""
    from choreo_helpers import build_test_library, make_music

    from gunbu.stage import Stage
    from gunbu.stage.audience import WINDOWS

    music = make_music(100, [("A", 32), ("chorus", 32), ("B", 32), ("chorus", 32)])
    p = plan(music, 2 * WINDOWS.max_dancers, build_test_library(), Stage(width_m=16.0, depth_m=12.0), 0)
    assert len(p.formations) > 1
    assert all(int(t.transition.crossings) == 0 for t in p.transitions)


def test_a_forward_line_features_its_centre_with_the_group_stepping_back(stage) -> None:  # noqa: ANN001
    from gunbu.choreo.staging import stepped_out
    from gunbu.stage import Formation

    # a line brought far downstage for the chorus: the centre dancer can step out in front (a long
    # travel from upstage) or stay at the front while the group steps back behind them
    line = Formation("line", "line", np.array([[-3.6, 2.2], [-2.4, 2.2], [0.0, 2.2], [2.4, 2.2], [3.6, 2.2]]))
    fwd, who = stepped_out(line, stage, 0.9)
    back, who_back = stepped_out(line, stage, 0.9, group_back=True)
    assert who == who_back == [2]
    assert fwd.positions[2, 1] == pytest.approx(3.1) and fwd.positions[0, 1] == pytest.approx(2.2)
    assert back.positions[2, 1] == pytest.approx(2.2) and back.positions[0, 1] == pytest.approx(1.3)
    assert "~featured" in back.name and not hidden_mask(back.positions, stage).any()


def test_overlapping_canon_waves_keep_their_own_reason(test_library, stage) -> None:  # noqa: ANN001
    # 12 dancers, a phrase every 4 counts: the waves overlap (a chain is longer than 4 counts); each
    # wave's moves share one reason, so show.json's canon report reads each chain in stage order
    from gunbu.metrics import staging

    rep = Repetition(4, "melody", tuple(range(16, 48, 4)), (0.0, 1.0, 2.0, 3.0))
    m = make_music(107, [("intro", 16), ("A", 32), ("B", 16)], repetitions=[rep])
    p = plan(m, 12, test_library, stage, seed=0)
    waves: dict[str, set[int]] = {}
    for s in p.slots:
        if s.role == "canon":
            waves.setdefault(s.reason, set()).add(s.dancer)
    assert len(waves) >= 2
    from gunbu.show.document import _plan_entries

    doc = _plan_entries(p)
    doc["stage"] = {
        "width_m": stage.width_m,
        "depth_m": stage.depth_m,
        "min_spacing_m": stage.min_spacing_m,
        "body_radius_m": stage.body_radius_m,
    }
    report = staging.canon_report(doc)
    assert report and all(c["stage_order"] for c in report)
    assert {c["offset_counts"] for c in report} <= {1.0, 2.0, 4.0}


@pytest.mark.parametrize("accent", [(18, 0.6), (20, 0.7), (22, 0.6)])
def test_a_canon_passes_over_a_busy_dancer_and_keeps_its_offset(test_library, stage, accent) -> None:  # noqa: ANN001
    # waves of a phrase every 4 counts overlap and an accent holds some dancers: whoever is busy is
    # passed over and the next dancer takes the step, so every chain runs 2 counts apart at 128 BPM
    rep = Repetition(4, "melody", (16, 20, 24, 28), (0.0, 1.0, 2.0, 3.0))
    m = make_music(
        128,
        [("intro", 16), ("A", 32), ("B", 16)],
        accents=[accent],
        repetitions=[rep],
        intensity=lambda c: 0.3 if c < 16 else 0.7,
    )
    p = plan(m, 7, test_library, stage, seed=1)
    chains: dict[str, set[int]] = {}
    for s in p.slots:
        if s.role == "canon":
            chains.setdefault(s.reason, set()).add(s.start_count)
    assert chains
    for starts in chains.values():
        assert len(starts) >= 2 and set(np.diff(sorted(starts))) == {2}


def test_a_short_verse_before_the_chorus_keeps_its_formation_so_the_chorus_features(
    test_library, stage
) -> None:  # noqa: ANN001
    # a change at the 16-count verse would stand too short for the chorus to change (2 eights and a
    # travel): while nobody is featured, the verse keeps its formation and the chorus features a dancer
    m = make_music(120, [("intro", 40), ("A", 16), ("chorus", 32), ("outro", 16)], intensity=_energy)
    p = plan(m, 7, test_library, stage, seed=0)
    kept = [d for d in p.decisions if d.rule == "held" and "so that the chorus" in d.reason]
    assert kept and kept[0].start_count == 40
    assert any(f.featured and 56 <= f.start_count < 88 for f in p.formations)
