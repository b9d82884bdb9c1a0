"""The --explain text says what the plan does (QA on real songs: RWC P002 with 7 dancers, P010 with 12)."""

from __future__ import annotations

import re

import numpy as np
import pytest

from gunbu.choreo import plan
from gunbu.choreo.rules import default_rules
from gunbu.motion import Library
from gunbu.music import analyze
from gunbu.stage import Stage

pytestmark = pytest.mark.data
CASES = (("RWC_P002", 7), ("RWC_P010", 12))
GROUP = re.compile(r"(left half|right half|front row|back row) \(dancers ([\d, ]+)\)")


@pytest.fixture(scope="module", params=CASES, ids=[f"{s}_{n}" for s, n in CASES])
def song_plan(request, rwc_dir):  # noqa: ANN001, ANN201
    song, n = request.param
    path = rwc_dir / "midi" / f"{song}.mid"
    if not path.exists():
        pytest.skip(f"{path} is absent")
    return plan(analyze(path), n, Library.load_builtin(), Stage(), 0)


def _named_groups(p):  # noqa: ANN001, ANN202
    """(decision, side name, dancers 0-based) of every split decision that names its dancers."""
    out = []
    for d in p.decisions:
        if d.rule in ("accent_split", "drum_pattern"):
            for side, who in GROUP.findall(d.reason):
                out.append((d, side, {int(x) - 1 for x in who.split(",")}))
    return out


def test_split_groups_are_disjoint_and_named_as_danced(song_plan):
    p = song_plan
    groups = _named_groups(p)
    assert groups, "the song has close accents or a drum groove: some split must be explained"
    for d, _side, who in groups:
        assert who == set(d.dancers), f"{d.reason} names {sorted(who)} but {sorted(d.dancers)} dance it"
    opposite = {"left half": "right half", "front row": "back row"}
    for f in p.formations:  # in one formation the halves are fixed: the two sides never share a dancer
        inside = [(s, w) for d, s, w in groups if f.start_count <= d.start_count < f.end_count]
        for side, other in opposite.items():
            a = set().union(*[w for s, w in inside if s == side])
            b = set().union(*[w for s, w in inside if s == other])
            assert not a & b, f"{side} and {other} share dancers {sorted(a & b)} in {f.formation.name}"


def test_returning_hook_repeats_its_first_time_as_stated(song_plan):
    p = song_plan
    hooks = [d for d in p.decisions if d.rule == "hook" and "move for move" in d.reason]
    for d in hooks:
        m = re.search(r"(\d+)% of the dancers' counts repeat counts (\d+)–(\d+)", d.reason)
        assert m, d.reason
        share, src = int(m.group(1)) / 100, int(m.group(2))
        length = d.end_count - d.start_count
        same = [
            p.slot_at(k, src + c).move == p.slot_at(k, d.start_count + c).move
            for k in range(p.n_dancers)
            for c in range(length)
        ]
        assert abs(np.mean(same) - share) <= 0.006, d.reason
        canon = any(s.role == "canon" and d.start_count <= s.start_count < d.end_count for s in p.slots)
        if not canon:  # a chorus straight after a chorus passes its eights along instead (test_rules)
            assert share >= 0.5, (
                f"the hook at count {d.start_count} repeats only {share:.0%} of its first time"
            )
    assert not [d for d in p.decisions if d.rule == "hook" and "the same choreography" in d.reason]


def test_canon_enters_in_the_stated_stage_order(song_plan):
    p = song_plan
    canons = [d for d in p.decisions if d.rule == "canon"]
    for d in canons:
        starts = []
        for k in d.dancers:
            s = next(
                s
                for s in p.slots_for(k)
                if s.role == "canon" and s.reason == d.reason and s.start_count >= d.start_count
            )
            starts.append(s.start_count)
        assert starts == sorted(starts), f"{d.reason}: entries {starts}"
        assert starts[0] == d.start_count
        named = re.search(r"\(([\d → ]+)\)", d.reason).group(1)
        assert [int(x) - 1 for x in named.split(" → ")] == list(d.dancers)
        pos = p.positions(d.start_count)
        direction = re.search(
            r"(left to right|right to left|front to back|back to front|centre out|outside in)", d.reason
        ).group(1)
        key = {
            "left to right": lambda q: q[0],
            "right to left": lambda q: -q[0],
            "front to back": lambda q: -q[1],
            "back to front": lambda q: q[1],
            "centre out": lambda q: abs(q[0]),
            "outside in": lambda q: -abs(q[0]),
        }[direction]
        along = [float(key(pos[k])) for k in d.dancers]
        assert all(b >= a - 1e-6 for a, b in zip(along[:-1], along[1:], strict=False)), f"{d.reason}: {along}"


def test_held_formation_reasons_do_not_contradict_the_rule(song_plan):
    rules = default_rules()
    limit = rules.structure.min_hold_counts + rules.travel.min_counts
    for d in song_plan.decisions:
        m = re.search(r"has stood (?:only )?(\d+) counts", d.reason)
        if d.rule == "held" and m:
            assert int(m.group(1)) < limit, d.reason


def test_the_move_legend_names_every_move_the_timeline_uses(rwc_dir):  # noqa: ANN001
    """A captured move's id is noise to a reader: the legend gives each id of the timeline its name
    (the default, captured library; the authored moves' ids are their names and get no legend)."""
    from gunbu.move_labels import move_label

    path = rwc_dir / "midi" / "RWC_P010.mid"
    if not path.exists():
        pytest.skip(f"{path} is absent")
    text = plan(analyze(path), 5, Library.vocabulary(), Stage(), 0).explain()
    assert "\nMoves (id as --edits pins it" in text
    legend = text.split("\nMoves (id as --edits pins it", 1)[1].splitlines()[1:]
    named = dict(line.split(None, 1) for line in legend if line.strip())
    timeline = set(re.findall(r"(\S+)\[\w+\] \d+–\d+", text))
    assert timeline and timeline <= set(named), sorted(timeline - set(named))[:3]
    for move, label in named.items():
        assert label.strip() == move_label(move)
