"""METHOD §4.2's two experiments, on the built-in demo songs, through the real analysis and library."""

from __future__ import annotations

import numpy as np
import pytest

from gunbu.choreo import plan
from gunbu.demo import write_demo_song
from gunbu.motion import Library
from gunbu.music import analyze


@pytest.fixture(scope="module")
def songs(tmp_path_factory):  # noqa: ANN001, ANN201
    d = tmp_path_factory.mktemp("paper_songs")
    return {name: analyze(write_demo_song(name, d / f"{name}.mid")) for name in ("paper1", "paper2")}


@pytest.fixture(scope="module")
def library() -> Library:
    return Library.load_builtin()


def _moves_at(p, count):  # noqa: ANN001, ANN202
    return [p.slot_at(k, count) for k in range(p.n_dancers)]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_song1_all_five_dancers_share_the_same_moves(songs, library, stage, seed):
    # Experiment 1: the features are far apart, so every dancer gets the same motion.
    p = plan(songs["paper1"], 5, library, stage, seed)
    for c in range(p.n_counts):
        assert len({(s.move, s.start_count) for s in _moves_at(p, c)}) == 1, f"count {c}"


def test_song1_key_motions_at_the_two_accents(songs, library, stage):
    music = songs["paper1"]
    strong = [a for a in music.accents if a.strength >= 0.5]
    assert len(strong) == 2 and "ending" in strong[-1].kinds, (
        "the analysis finds the accents of A's start and end"
    )
    p = plan(music, 5, library, stage, 0)
    for a in strong:
        roles = {s.role for s in _moves_at(p, a.count)}
        assert roles == {"accent"}, f"accent at {a.count}: {roles}"
    assert all(p.slots_for(k)[-1].role == "accent" for k in range(5)), "the ending is a finishing pose"


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_song1_changes_formation_between_intro_and_a_with_a_jumping_travel(songs, library, stage, seed):
    music = songs["paper1"]
    a_start = music.sections[1].start_count  # the intro is followed by the A-melody
    p = plan(music, 5, library, stage, seed)
    arrivals = {t.end_count: t for t in p.transitions}
    assert a_start in arrivals, "the dancers arrive in the new formation on count 1 of A"
    t = arrivals[a_start]
    assert t.travel_move.startswith("jump_")
    assert p.formation_at(a_start - t.n_counts - 1).formation.name != p.formation_at(a_start).formation.name


def test_song1_travel_speeds_are_proportional_to_distance(songs, library, stage):
    # METHOD §3.4: everyone takes the same counts, so half-way through each dancer has covered half
    # of its own distance: far dancers move faster, near ones slower.
    p = plan(songs["paper1"], 5, library, stage, 0)
    t = p.transitions[0]
    start, end = p.positions(t.start_count), p.positions(t.end_count)
    dist = np.linalg.norm(end - start, axis=1)
    assert dist.max() > 2 * max(dist.min(), 0.05) or np.ptp(dist) > 0.3, (
        "the dancers travel different distances"
    )
    straight = (
        np.linalg.norm(t.transition.detour_m, axis=1) < 1e-9
        if len(t.transition.detour_m)
        else np.ones(5, bool)
    )
    # A designed timing (docs/STAGE.md) gives each dancer their own window of the travel; within it
    # the dancer walks evenly, so half-way through their own window they have covered half the way
    # (with everybody's window the whole travel, this is METHOD §3.4's same counts for all).
    w = t.transition.window if len(t.transition.window) else np.tile([0.0, 1.0], (5, 1))
    counts = t.end_count - t.start_count
    covered = np.array(
        [
            np.linalg.norm(p.positions(t.start_count + counts * (w[k, 0] + w[k, 1]) / 2)[k] - start[k])
            for k in range(5)
        ]
    )
    moving = straight & (dist > 0.05)
    np.testing.assert_allclose(covered[moving] / dist[moving], 0.5, atol=0.05)


def test_song2_canon_chain_in_the_intro(songs, library, stage):
    music = songs["paper2"]
    intro = music.sections[0]
    p = plan(music, 6, library, stage, 0)
    firsts = []
    for k in range(6):
        canon = [s for s in p.slots_for(k) if s.role == "canon" and s.start_count < intro.end_count]
        assert canon, f"dancer {k + 1} is not in the chain"
        firsts.append(canon[0].start_count)
    assert sorted(firsts) == list(range(min(firsts), min(firsts) + 6)), "one count apart"
    assert len({s.move for s in p.slots if s.role == "canon"}) == 1


def _f_measure(move_hits, counts, pattern, unit, tol=0.26):  # noqa: ANN001, ANN202
    mine = sorted({(h % counts) + k * counts for k in range(unit // counts) for h in move_hits})
    rec = np.mean([any(abs(h - q) <= tol for h in mine) for q in pattern])
    prec = np.mean([any(abs(h - q) <= tol for q in pattern) for h in mine])
    return 2 * rec * prec / (rec + prec) if rec + prec else 0.0


def test_song2_drum_linked_moves_in_b(songs, library, stage):
    music = songs["paper2"]
    drums = [r for r in music.repetitions if r.part == "rhythm" and r.hits]
    assert drums, "the analysis extracts B's drum pattern"
    rep = drums[0]
    b = music.section_at(rep.occurrences[0])
    p = plan(music, 6, library, stage, 0)
    first = rep.occurrences[0]
    for s in _moves_at(p, first):
        clip = library.get(s.move)
        assert s.role in ("unison", "group"), s
        assert _f_measure(clip.hits, clip.counts, rep.hits, rep.unit_counts) >= 0.5, (
            s.move,
            clip.hits,
            rep.hits,
        )
    assert any(d.rule == "drum_pattern" and b.start_count <= d.start_count < b.end_count for d in p.decisions)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_song2_travels_with_a_sliding_move(songs, library, stage, seed):
    p = plan(songs["paper2"], 6, library, stage, seed)
    assert p.transitions
    assert all(t.travel_move.startswith("slide_") for t in p.transitions)


# The same experiments on analyses written down exactly as the paper describes the songs, so the
# planner's part is checked even where an automatic analysis reads a song differently.


def _paper_song1():  # noqa: ANN202
    from choreo_helpers import make_music

    return make_music(
        109,
        [("intro", 19), ("A", 32)],
        pickup=3,
        accents=[(19, 0.9, ("cymbal", "velocity")), (50, 1.0, ("cymbal", "ending"))],
        intensity=lambda c: 0.3 + 0.02 * c if c < 19 else 0.8,
    )


def _paper_song2():  # noqa: ANN202
    from choreo_helpers import make_music

    from gunbu.music.model import Repetition

    reps = [
        Repetition(4, "melody", (0, 4, 8, 12), (0.0, 1.0, 2.0)),
        Repetition(4, "rhythm", (32, 36, 40, 44), (0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5)),
    ]
    return make_music(
        92,
        [("intro", 16), ("A", 16), ("B", 16)],
        repetitions=reps,
        accents=[(47, 1.0, ("cymbal", "ending"))],
        intensity=lambda c: 0.2 if c < 16 else (0.4 if c < 32 else 0.9),
    )


def test_paper_song1_as_described(library, stage):
    p = plan(_paper_song1(), 5, library, stage, 0)
    for c in range(p.n_counts):
        assert len({(s.move, s.start_count) for s in _moves_at(p, c)}) == 1, f"count {c}: everyone shares"
    assert {s.role for s in _moves_at(p, 19)} == {"accent"}
    assert {s.role for s in _moves_at(p, 50)} == {"accent"}
    [t] = [t for t in p.transitions if t.end_count == 19]
    assert t.travel_move.startswith("jump_")


def test_paper_song2_as_described(library, stage):
    p = plan(_paper_song2(), 6, library, stage, 0)
    firsts = sorted(min(s.start_count for s in p.slots_for(k) if s.role == "canon") for k in range(6))
    assert firsts == list(range(firsts[0], firsts[0] + 6)) and firsts[-1] < 16
    assert any(d.rule == "drum_pattern" and d.start_count >= 32 for d in p.decisions)
    assert p.transitions and all(t.travel_move.startswith("slide_") for t in p.transitions)
    assert {s.role for s in _moves_at(p, 47)} == {"accent"}
