"""The transition network and the fill search (METHOD §3.6)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gunbu.errors import InputError
from gunbu.motion import Library, MoveGraph
from gunbu.motion import graph as graph_module

LIB = Library.load_builtin()
GRAPH = MoveGraph(LIB)


@settings(max_examples=40, deadline=None)
@given(n=st.integers(1, 40), seed=st.integers(0, 10_000), energy=st.floats(0.0, 1.0))
def test_fill_returns_exactly_the_gap(n, seed, energy):
    moves = GRAPH.fill(n, "step_touch", "arm_wave", energy, np.random.default_rng(seed))
    assert sum(LIB.get(m).counts for m in moves) == n


def test_fill_leaves_out_travel_and_accent_moves_unless_asked():
    moves = GRAPH.fill(32, None, None, 0.8, np.random.default_rng(1))
    assert not any(LIB.get(m).tags.travels or LIB.get(m).tags.category == "accent" for m in moves)


def test_fill_is_deterministic_for_a_seed_and_varies_between_seeds():
    a = GRAPH.fill(16, "grapevine", "box_step", 0.4, np.random.default_rng(7))
    b = GRAPH.fill(16, "grapevine", "box_step", 0.4, np.random.default_rng(7))
    assert a == b
    others = {
        tuple(GRAPH.fill(16, "grapevine", "box_step", 0.4, np.random.default_rng(s))) for s in range(12)
    }
    assert len(others) > 1


def test_the_wanted_energy_steers_the_fill():
    calm = GRAPH.fill(16, None, None, 0.05, np.random.default_rng(0))
    wild = GRAPH.fill(16, None, None, 0.95, np.random.default_rng(0))

    def mean_energy(ms: list[str]) -> float:
        return sum(LIB.get(m).tags.energy * LIB.get(m).counts for m in ms) / 16

    assert mean_energy(calm) < mean_energy(wild) - 0.2


def test_a_focus_keeps_to_moves_of_that_body_part():
    moves = GRAPH.fill(12, None, None, 0.5, np.random.default_rng(2), focus="upper")
    assert all(LIB.get(m).tags.focus in ("upper", "whole") for m in moves)


def test_following_a_move_with_its_natural_partner_is_cheap():
    # a step touch to the right is followed most easily by one to the left (its mirror), more easily than
    # by a deep crouch; and joins are never negative
    assert GRAPH.cost("step_touch", "step_touch_mirror") < GRAPH.cost("step_touch", "tuck_hop")
    assert (GRAPH.weights >= 0).all()


def test_fill_is_the_cheapest_sequence():
    # Against brute force on a small library (no pruning: every move keeps every successor).
    small = Library(
        [
            LIB.get(n)
            for n in (
                "bounce_1",
                "clap_1",
                "knee_bounce",
                "hip_sway",
                "groove_nod",
                "kick_ball_change",
                "step_touch",
                "arm_wave",
            )
        ]
    )
    g = MoveGraph(small)
    rng_seed, n, energy = 5, 6, 0.4
    got = g.fill(n, "hip_sway", "arm_wave", energy, np.random.default_rng(rng_seed))
    jitter = np.random.default_rng(rng_seed).uniform(0.0, graph_module.JITTER_PER_COUNT, size=len(g.names))

    def total(seq: tuple[int, ...]) -> float:
        cost, prev = 0.0, g.index["hip_sway"]
        for i in seq:
            cost += (
                g.weights[prev, i]
                + (graph_module.W_ENERGY_FIT * abs(g.energy[i] - energy) + jitter[i]) * g.counts[i]
            )
            prev = i
        return cost + g.weights[prev, g.index["arm_wave"]]

    fill_ok = [i for i, c in enumerate(g.category) if c in graph_module.FILL_CATEGORIES]
    best = min(
        (
            seq
            for k in range(1, n + 1)
            for seq in itertools.product(fill_ok, repeat=k)
            if sum(g.counts[i] for i in seq) == n
        ),
        key=total,
    )
    assert pytest.approx(total(tuple(g.index[m] for m in got)), abs=1e-6) == total(best)


def test_unknown_moves_are_a_clear_error():
    with pytest.raises(InputError, match="unknown move"):
        GRAPH.fill(4, "moonwalk", None, 0.5, np.random.default_rng(0))
    assert GRAPH.fill(0, None, None, 0.5, np.random.default_rng(0)) == []


def test_filled_sequences_join_more_smoothly_than_random_ones():
    rng = np.random.default_rng(11)
    fill_ok = [
        n
        for n in LIB.names()
        if LIB.get(n).tags.category in graph_module.FILL_CATEGORIES and not LIB.get(n).tags.travels
    ]

    def join_cost(seq: list[str]) -> float:
        return float(np.mean([GRAPH.cost(a, b) for a, b in zip(seq[:-1], seq[1:], strict=True)]))

    filled, random_ = [], []
    for k in range(20):
        seq = [
            "step_touch",
            *GRAPH.fill(12, "step_touch", "grapevine", 0.4, np.random.default_rng(k)),
            "grapevine",
        ]
        filled.append(join_cost(seq))
        rand = ["step_touch"]
        while sum(LIB.get(m).counts for m in rand[1:]) < 12:
            left = 12 - sum(LIB.get(m).counts for m in rand[1:])
            rand.append(str(rng.choice([n for n in fill_ok if LIB.get(n).counts <= left])))
        random_.append(join_cost([*rand, "grapevine"]))
    assert np.mean(filled) < 0.6 * np.mean(random_)


def test_the_fill_prefers_a_captured_move_as_danced_to_its_mirror(monkeypatch):
    aist = Library.load("aist", mirrors=True)
    part = aist.subset(n for n in aist.names() if aist.tags_of(n).genre == "lock")
    assert any(n.endswith("_mirror") for n in part.names())

    def mirrored_share() -> float:
        g = MoveGraph(part)
        moves = [m for s in range(6) for m in g.fill(32, None, None, 0.5, np.random.default_rng(s))]
        return sum(m.endswith("_mirror") for m in moves) / len(moves)

    with_cost = mirrored_share()
    monkeypatch.setattr(graph_module, "W_MIRROR", 0.0)
    assert with_cost < mirrored_share()


def test_continuations_pair_a_move_with_what_its_dancer_danced_next():
    spans = [("take", 0, 121, False), ("take", 120, 61, False), ("take", 120, 61, True), None,
             ("other", 120, 10, False), ("take", 0, 121, True)]  # fmt: skip
    src, dst = graph_module.continuations(spans)
    # The next eight of the same take, on the same side; not another take's frames, not the mirror.
    assert sorted(zip(src.tolist(), dst.tolist(), strict=True)) == [(0, 1), (5, 2)]


def test_a_captured_move_followed_by_its_own_next_phrase_joins_for_free():
    lib = Library.vocabulary("aist").subset(
        n for n in Library.vocabulary("aist").names() if n.startswith("aist_pop_fm0")
    )
    g = MoveGraph(lib)
    src, dst = graph_module.continuations([lib.source_span(n) for n in g.names])
    assert len(src) > 10
    assert np.all(g.weights[src, dst] == graph_module.W_CONTINUE)
    # Everything else keeps its measured cost.
    other = g.weights.copy()
    other[src, dst] = np.inf
    assert np.min(other) > 0.0


def test_reuse_makes_the_fill_go_round_the_vocabulary():
    rng = np.random.default_rng(3)
    first = GRAPH.fill(8, None, None, 0.5, rng)
    used = {m.removesuffix("_mirror"): 16 for m in first}
    again = GRAPH.fill(8, None, None, 0.5, np.random.default_rng(3), reuse=GRAPH.reuse_cost(used))
    assert GRAPH.fill(8, None, None, 0.5, np.random.default_rng(3)) == first
    assert set(again) != set(first)
    cost = GRAPH.reuse_cost({"step_touch": 8, "arm_wave": 100})
    assert cost[GRAPH.index["step_touch"]] == pytest.approx(0.5 * graph_module.W_REUSE)
    assert cost[GRAPH.index["arm_wave"]] == pytest.approx(graph_module.W_REUSE)
    assert cost[GRAPH.index["step_touch_mirror"]] == cost[GRAPH.index["step_touch"]]
