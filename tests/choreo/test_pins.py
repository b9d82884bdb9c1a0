"""The user's pins (gunbu.edits/1): each kind holds in the plan, every guarantee is kept, and pins that
cannot all hold give one line naming them."""

from __future__ import annotations

import json

import numpy as np
import pytest
from choreo_helpers import make_music

from gunbu.choreo import plan
from gunbu.choreo.checks import check_plan
from gunbu.choreo.pinned_formations import pinned_transition
from gunbu.edits import Edits, edits_to_dict, parse_edits, read_edits
from gunbu.errors import InputError
from gunbu.stage import Formation, Stage
from gunbu.stage.geometry import crossing_pairs, polyline_crossing_pairs
from gunbu.stage.paths import min_clearance, path_points

SECTIONS = [("intro", 16), ("A", 32), ("chorus", 32), ("B", 32), ("chorus", 32), ("outro", 16)]
N = 5


@pytest.fixture(scope="module")
def music():  # noqa: ANN201
    return make_music(120, SECTIONS, accents=[(16, 0.8), (48, 0.9), (80, 0.7), (112, 0.9)])


def edits(**lists: object) -> Edits:
    return parse_edits({"format": "gunbu.edits/1", **lists})


def guarantees(p, pinned_starts: set[int] = frozenset()) -> None:  # noqa: ANN001
    c = check_plan(p)
    assert c["tiling_problems"] == []
    assert c["crossings"] == 0
    assert c["min_clearance_m"] >= 0.6 - 1e-6
    assert c["squeezed_travels"] == []
    # Formations stand two eights unless a pin asks otherwise (the pinned one, or the one it cuts short).
    short = [s for s in c["short_formations"] if s[0] not in pinned_starts]
    nxt = {f.start_count: g.start_count for f, g in zip(p.formations[:-1], p.formations[1:], strict=True)}
    assert all(nxt.get(s[0]) in pinned_starts for s in short), short


def test_no_pins_plan_as_before(music, test_library, stage):
    a = plan(music, N, test_library, stage, 3)
    b = plan(music, N, test_library, stage, 3, edits=Edits())
    assert [(s.dancer, s.move, s.start_count) for s in a.slots] == [
        (s.dancer, s.move, s.start_count) for s in b.slots
    ]
    assert b.pins == []


def test_section_pins_relabel_add_and_remove_boundaries(music, test_library, stage):
    e = edits(
        sections=[
            {"start_count": 48, "label": "B"},  # relabel the first chorus
            {"start_count": 80, "boundary": False},  # the B joins it
            {"start_count": 16, "label": "chorus"},  # mark the chorus
            {"start_count": 152, "boundary": True},  # a new boundary in the outro
        ]
    )
    p = plan(music, N, test_library, stage, 0, edits=e)
    got = [(s.label, s.start_count, s.end_count) for s in p.music.sections]
    assert got == [
        ("intro", 0, 16),
        ("chorus", 16, 48),
        ("B", 48, 112),
        ("chorus", 112, 144),
        ("outro", 144, 152),
        ("outro", 152, 160),
    ]
    assert {n.ref for n in p.pins if n.kind == "section"} == {
        "sections[0]",
        "sections[1]",
        "sections[2]",
        "sections[3]",
    }
    # The returning hook follows the corrected structure: the chorus at 112 repeats the one at 16.
    assert any(d.rule == "hook" and d.start_count == 112 for d in p.decisions)
    guarantees(p)


def test_formation_pin_by_shape_starts_that_shape_at_its_count(music, test_library, stage):
    p = plan(music, N, test_library, stage, 0, edits=edits(formations=[{"start_count": 40, "shape": "line"}]))
    f = p.formation_at(40)
    assert f is not None and f.start_count == 40 and f.formation.shape == "line"
    assert any(n.ref == "formations[0]" and n.formations == (40,) for n in p.pins)
    assert any(d.rule == "pin" and "formations[0]" in d.reason for d in p.decisions)
    guarantees(p, {40})


def test_formation_pin_positions_place_the_dancers(music, test_library, stage):
    e = edits(
        formations=[
            {
                "start_count": 48,
                "positions": [{"dancer": 3, "x": 1.25, "z": 0.5}, {"dancer": 1, "x": -3.0, "z": 2.0}],
            }
        ]
    )
    p = plan(music, N, test_library, stage, 0, edits=e)
    assert np.allclose(p.positions(48)[2], [1.25, 0.5])
    assert np.allclose(p.positions(60)[0], [-3.0, 2.0])
    pos = p.positions(48)
    d = np.linalg.norm(pos[:, None] - pos[None], axis=2) + np.eye(N) * 9
    assert d.min() >= 0.8 - 1e-9  # the others keep room from the pinned places
    guarantees(p, {48})


def test_every_dancer_pinned_at_the_opening(music, test_library, stage):
    places = [{"dancer": k + 1, "x": -3.0 + 1.5 * k, "z": 1.0} for k in range(N)]
    p = plan(
        music, N, test_library, stage, 0, edits=edits(formations=[{"start_count": 0, "positions": places}])
    )
    assert np.allclose(p.positions(0), [[q["x"], q["z"]] for q in places])
    guarantees(p, {0})


def test_move_pin_is_danced_there(music, test_library, stage):
    p = plan(
        music,
        N,
        test_library,
        stage,
        0,
        edits=edits(moves=[{"dancer": 2, "start_count": 20, "move": "arm_wave"}]),
    )
    s = p.slot_at(1, 20)
    assert s is not None and (s.move, s.start_count, s.end_count) == ("arm_wave", 20, 24)
    assert s.reason == "pinned by moves[0]"
    guarantees(p)


def test_unison_span_everyone_dances_the_same(music, test_library, stage):
    p = plan(music, N, test_library, stage, 0, edits=edits(unison=[{"start_count": 88, "end_count": 104}]))
    for c in range(88, 104):
        assert len({p.slot_at(k, c).move for k in range(N)}) == 1, c
    guarantees(p)


def test_featured_dancers_front_and_centre_with_their_own_moves(music, test_library, stage):
    p = plan(
        music,
        N,
        test_library,
        stage,
        0,
        edits=edits(featured=[{"start_count": 64, "end_count": 96, "dancers": [2, 4]}]),
    )
    pos = p.positions(64)
    front = pos[[1, 3]]
    rest = pos[[0, 2, 4]]
    assert front[:, 1].min() > rest[:, 1].max()  # in front of everyone else
    assert abs(front[:, 0].mean()) < 0.5  # and centred
    roles = {p.slot_at(k, 70).role for k in (1, 3)}
    assert roles == {"individual"}
    assert len({p.slot_at(k, 70).move for k in (0, 2, 4)}) == 1  # the rest accompany together
    guarantees(p, {64})


def test_pins_plan_deterministically(music, test_library, stage):
    e = edits(
        formations=[{"start_count": 40, "shape": "V"}],
        moves=[{"dancer": 1, "start_count": 100, "move": "arm_roll"}],
        featured=[{"start_count": 112, "end_count": 136, "dancers": [5]}],
    )
    a, b = plan(music, N, test_library, stage, 1, edits=e), plan(music, N, test_library, stage, 1, edits=e)
    assert [(s.dancer, s.move, s.start_count) for s in a.slots] == [
        (s.dancer, s.move, s.start_count) for s in b.slots
    ]
    assert [f.positions.tolist() for f in a.formations] == [f.positions.tolist() for f in b.formations]


@pytest.mark.parametrize(
    ("lists", "words"),
    [
        (
            {
                "formations": [
                    {
                        "start_count": 48,
                        "positions": [{"dancer": 1, "x": 0, "z": 0}, {"dancer": 2, "x": 0.3, "z": 0}],
                    }
                ]
            },
            ["formations[0]", "dancers 1 and 2", "0.30 m apart"],
        ),
        (
            {"formations": [{"start_count": 40, "shape": "line"}, {"start_count": 42, "shape": "V"}]},
            ["formations[1]", "formations[0]", "counts"],
        ),
        (
            {
                "moves": [
                    {"dancer": 1, "start_count": 20, "move": "arm_wave"},
                    {"dancer": 1, "start_count": 22, "move": "arm_roll"},
                ]
            },
            ["moves[0]", "moves[1]", "overlap"],
        ),
        (
            {
                "unison": [{"start_count": 88, "end_count": 104}],
                "moves": [{"dancer": 3, "start_count": 90, "move": "arm_roll"}],
            },
            ["moves[0]", "unison[0]"],
        ),
        (
            {
                "formations": [{"start_count": 40, "shape": "line"}],
                "moves": [{"dancer": 1, "start_count": 38, "move": "arm_roll"}],
            },
            ["moves[0]", "formations[0]", "travel"],
        ),
        ({"moves": [{"dancer": 9, "start_count": 20, "move": "arm_roll"}]}, ["moves[0]", "dancer 9"]),
        ({"moves": [{"dancer": 1, "start_count": 20, "move": "moonwalk"}]}, ["moves[0]", "moonwalk"]),
        ({"formations": [{"start_count": 40, "shape": "zigzag"}]}, ["formations[0]", "zigzag"]),
        (
            {"formations": [{"start_count": 40, "positions": [{"dancer": 1, "x": 7, "z": 0}]}]},
            ["formations[0]", "off the"],
        ),
    ],
)
def test_conflicting_pins_name_the_pins_in_one_line(music, test_library, stage, lists, words):
    with pytest.raises(InputError) as err:
        plan(music, N, test_library, stage, 0, edits=edits(**lists))
    msg = str(err.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, msg


def test_bad_documents_name_every_bad_field(tmp_path):
    path = tmp_path / "e.json"
    path.write_text(
        json.dumps({"format": "gunbu.edits/1", "moves": [{"dancer": 0, "start_count": "x"}], "extra": 1})
    )
    with pytest.raises(InputError) as err:
        read_edits(path)
    msg = str(err.value)
    assert "\n" not in msg and str(path) in msg
    for field in ("moves/0/dancer", "moves/0/start_count", "moves/0: 'move'", "'extra'"):
        assert field in msg, msg
    with pytest.raises(InputError, match="not a JSON file"):
        path.write_text("{nope")
        read_edits(path)
    with pytest.raises(InputError, match="end_count"):
        edits(unison=[{"start_count": 10, "end_count": 10}])


def test_edits_round_trip():
    doc = {
        "format": "gunbu.edits/1",
        "dancers": [{"dancer": 1, "name": "Aki"}],
        "formations": [
            {"start_count": 64, "shape": "line"},
            {"start_count": 128, "positions": [{"dancer": 3, "x": 1.2, "z": 0.6}]},
        ],
        "moves": [{"dancer": 2, "start_count": 32, "move": "arm_roll"}],
        "featured": [{"start_count": 96, "end_count": 128, "dancers": [4]}],
        "unison": [{"start_count": 160, "end_count": 192}],
        "sections": [{"start_count": 64, "label": "chorus"}, {"start_count": 100, "boundary": True}],
    }
    assert edits_to_dict(parse_edits(doc)) == doc


def test_names_of_dancers_past_the_group_are_refused(music, test_library):
    with pytest.raises(InputError, match="dancer 7 is named"):
        plan(music, N, test_library, Stage(), 0, edits=edits(dancers=[{"dancer": 7, "name": "Mio"}]))


def test_a_path_crossing_a_pinned_dancers_goes_round_it(stage):
    """The pinned dancer walks across the free one's only way: straight, the paths cross; the planner
    swings one round the other (the pinned place held exactly, clearance kept) instead of giving up."""

    here = np.array([[-2.0, 0.0], [0.0, -1.0]])
    target = np.array([[2.0, 0.0], [0.0, 1.0]])
    assert len(crossing_pairs(here, target)) == 1
    tr = pinned_transition(here, target, [0], Formation("custom", "custom", target), stage)
    assert tr is not None and tr.crossings == 0 and tr.fix == "curved"
    assert np.allclose(tr.end, target)
    vs = np.linspace(0.0, 1.0, 201)[:, None] * np.ones(2)
    paths = np.transpose(path_points(tr.start, tr.end, tr.detour_m, vs), (1, 0, 2))
    assert len(polyline_crossing_pairs(paths)) == 0
    assert min_clearance(tr.start, tr.end, tr.window, tr.detour_m) >= stage.min_clearance_m - 1e-9
    assert stage.contains(paths.reshape(-1, 2))
