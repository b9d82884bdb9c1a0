"""Putting the key motions on the dancers' timelines (METHOD §3.1 step 3(b), §3.2, §3.4).

In order: everybody's travels (same move, same counts, §3.4), the finishing pose on the ending
(§3.2(1)), accents — far apart to everyone, close ones alternating between halves, rows or soloists
(§3.2(1)) —, drum-linked moves answered between the halves (§4.2), canon chains along the
formation (§3.2(2), §3.3(4)) and, Gunbu's addition, an opening pose in the pickup counts.
Groups are read from where the dancers stand (:mod:`gunbu.choreo.allocation`).
"""

from __future__ import annotations

from functools import cache

import numpy as np

import gunbu.choreo.allocation as alloc
from gunbu.choreo.context import PlanContext
from gunbu.choreo.hooks import hook_sources
from gunbu.choreo.keymotions import (
    MoveInfo,
    accent_moves,
    downbeat_moves,
    finish_moves,
    hit_offset,
    mirror_of,
    opening_moves,
    pick_near_energy,
)
from gunbu.choreo.model import Decision, FormationSpan, TransitionSpan
from gunbu.choreo.rules import AccentRules, Rules
from gunbu.choreo.sections import SectionDesign
from gunbu.choreo.seeding import rng_for
from gunbu.choreo.timeline import Timeline
from gunbu.music.model import Accent, MusicAnalysis


def _positions_at(spans: list[FormationSpan], count: int) -> np.ndarray:
    """Places at ``count``; during a travel, the formation being travelled to."""
    for f in spans:
        if count < f.end_count:
            return f.positions
    return spans[-1].positions


def _accent_text(a: Accent) -> str:
    return f"accent at count {a.count} ({', '.join(a.kinds) or 'accent'}, strength {a.strength:.2f})"


def place_key_motions(
    tl: Timeline,
    designs: list[SectionDesign],
    spans: list[FormationSpan],
    transitions: list[TransitionSpan],
    ctx: PlanContext,
) -> list[Decision]:
    """Every key motion on the timeline (see the module docstring); the decisions they make."""
    moves, music, rules, seed = ctx.moves, ctx.music, ctx.rules, ctx.seed
    n = tl.n
    everyone = list(range(n))
    decisions: list[Decision] = []
    # METHOD §3.4: everybody travels with the same move in the same counts.
    for tr in transitions:
        tl.put_many(everyone, tr.travel_move, tr.start_count, tr.n_counts, "travel", tr.reason)

    # METHOD §3.2(1): the end of the song is an accent, so the dance ends in a finishing pose.
    decisions += _place_finish(tl, designs[-1], moves, rules, seed)

    for d in designs:
        decisions += _place_accents(tl, d, spans, moves, rules.accents)
    returns = hook_sources(designs, rules)
    for i, d in enumerate(designs):
        if i in returns and not (d.texture.canon is not None and d.texture.canon.part == "section"):
            # A returning hook copies its first time's drum and canon moves (hook_copy); a chorus straight
            # after a chorus still passes its eights along (the music repeating itself, §3.2(2)).
            continue
        if d.drum_move:
            decisions += _place_drum(tl, d, spans, ctx)
        if d.canon_move:
            decisions += _place_canon(tl, d, spans, ctx)
    if rules.structure.opening_pose:
        decisions += _place_opening(tl, designs[0], moves, music, rules, seed)
    return decisions


def _place_finish(
    tl: Timeline, last: SectionDesign, moves: dict[str, MoveInfo], rules: Rules, seed: int
) -> list[Decision]:
    """The finishing pose: it ends on the song's last count and, where a move allows, hits the ending accent."""
    finishes = [
        f
        for f in finish_moves(moves)
        if moves[f].counts <= min(rules.structure.max_finish_counts, tl.n_counts)
    ]
    if not finishes:
        return []
    ending = last.texture.ending
    if ending is not None and ending.count < tl.n_counts - rules.structure.finish_counts:
        ending = None  # an earlier "ending" crash is met as an accent of its own
    target = ending.count if ending is not None else tl.n_counts - 1

    def miss(name: str) -> int:  # counts between the move's hit and the ending accent
        m = moves[name]
        return abs(tl.n_counts - m.counts + hit_offset(m) - target)

    best = min(miss(f) for f in finishes)
    pool = [f for f in finishes if miss(f) == best]
    name = pick_near_energy(pool, moves, last.texture.energy, rng_for(seed, "finish"))
    assert name is not None
    length = moves[name].counts
    start = tl.n_counts - length
    why = "ending: finishing pose" + (
        f" on the {_accent_text(ending)}" if ending else " at the end of the song"
    )
    got = tl.put_many(list(range(tl.n)), name, start, length, "accent", why + " (METHOD §3.2(1))")
    out = [Decision(start, tl.n_counts, "finish", f"{name}: {why}, everyone", tuple(got))] if got else []
    if ending is not None and ending.count < start:
        # The pose is shorter than the tail after the ending accent: the accent gets its own hit first.
        fits = [
            a
            for a in accent_moves(moves)
            if 0 <= ending.count - hit_offset(moves[a])
            and ending.count - hit_offset(moves[a]) + moves[a].counts <= start
        ]
        hit = pick_near_energy(
            fits, moves, max(last.texture.energy, ending.strength), rng_for(seed, "ending")
        )
        if hit is not None:
            s0 = ending.count - hit_offset(moves[hit])
            why_hit = f"{_accent_text(ending)}: everyone, before the finishing pose (METHOD §3.2(1))"
            got = tl.put_many(list(range(tl.n)), hit, s0, moves[hit].counts, "accent", why_hit)
            if got:
                out.append(
                    Decision(s0, s0 + moves[hit].counts, "accent_unison", f"{hit}: {why_hit}", tuple(got))
                )
    return out


def _accent_options(preferred: str, moves: dict[str, MoveInfo]) -> list[str]:
    """The chosen accent move first, then the others shortest first, then any move hitting on its first
    count: when the chosen one does not fit between its neighbours, the accent still gets a hit."""
    pool = [n for n in accent_moves(moves) if n != preferred]
    pool.sort(key=lambda n: (moves[n].counts, abs(moves[n].energy - moves[preferred].energy), n))
    taken = set(pool)
    extra = [n for n in downbeat_moves(moves, min_energy=0.0) if n != preferred and n not in taken]
    extra.sort(key=lambda n: (moves[n].counts, -moves[n].energy, n))
    return [preferred, *pool, *extra]


def _fitting(
    tl: Timeline,
    dancers: list[int],
    a: Accent,
    options: list[str],
    moves: dict[str, MoveInfo],
    need_all: bool,
) -> tuple[str, int, list[int]] | None:
    """(move, start, free dancers) of the first option whose hit lands on the accent and that fits
    every dancer in ``dancers`` (or, with ``need_all`` false, the most of them)."""
    best: tuple[str, int, list[int]] | None = None
    for name in options:
        m = moves[name]
        start = a.count - hit_offset(m)
        if start < 0:
            continue
        free = [k for k in dancers if tl.free(k, start, start + m.counts)]
        if len(free) == len(dancers):
            return name, start, free
        if not need_all and free and (best is None or len(free) > len(best[2])):
            best = (name, start, free)
    return best


def _place_accents(
    tl: Timeline, d: SectionDesign, spans: list[FormationSpan], moves: dict[str, MoveInfo], rules: AccentRules
) -> list[Decision]:
    strong, close_gap = rules.strong, rules.close_gap_counts
    t = d.texture
    out: list[Decision] = []
    everyone = list(range(tl.n))
    # One list per accent move (issue 16: made for every accent, it was a tenth of the planner).
    options_of = cache(lambda preferred: _accent_options(preferred, moves))
    far, close = list(t.far_accents), list(t.close_accents)
    if tl.n == 1:  # a soloist takes every accent: there is nobody to alternate with
        far, close = far + close, []
    # Strong far accents first so that the weaker never take their counts.
    for a in sorted(far, key=lambda a: (-a.strength, a.count)):
        got = _fitting(
            tl,
            everyone,
            a,
            options_of(d.accent_move[a.count - t.start_count]),
            moves,
            need_all=False,
        )
        if got is None:
            continue
        name, start, free = got
        length = moves[name].counts
        why = f"{_accent_text(a)}: " + (
            "everyone (accents far apart, METHOD §3.2(1))" if tl.n > 1 else "the soloist"
        )
        took = tl.put_many(free, name, start, length, "accent", why)
        out.append(Decision(start, start + length, "accent_unison", f"{name}: {why}", tuple(took)))
    # METHOD §3.2(1): close accents alternate between individuals or groups.
    for i, a in enumerate(sorted(close, key=lambda a: a.count)):
        options = options_of(d.accent_move[a.count - t.start_count])
        groups, split = _split_groups(_positions_at(spans, a.count), d.split or "lr")
        placed: list[int] = []
        for j in range(len(groups)):
            side = (i + j) % len(groups)
            g = groups[side]
            got = _fitting(tl, g, a, options, moves, need_all=True)
            if got is None:
                continue
            name, start, _ = got

            # The right half dances the mirrored move, so a left/right split stays symmetric.
            def move_of(_k: int, nm: str = name, s: int = side, sp: str = split) -> str:
                return mirror_of(nm, moves) if sp == "lr" and s == 1 else nm

            role = "individual" if len(g) == 1 else "group"
            why = (
                f"{_accent_text(a)}: {_group_text(split, side, g)} "
                f"(accents every ≤ {close_gap} counts, METHOD §3.2(1))"
            )
            placed = tl.put_many(g, move_of, start, moves[name].counts, role, why)
            out.append(
                Decision(start, start + moves[name].counts, "accent_split", f"{name}: {why}", tuple(placed))
            )
            break
        if not placed and a.strength >= strong:
            # No whole group is free: whoever is free meets the accent (it must not go unanswered).
            got = _fitting(tl, everyone, a, options, moves, need_all=False)
            if got is not None:
                name, start, free = got
                why = f"{_accent_text(a)}: the dancers free at that count"
                placed = tl.put_many(
                    free,
                    name,
                    start,
                    moves[name].counts,
                    "individual" if len(free) == 1 else "group",
                    why,
                )
                out.append(
                    Decision(
                        start, start + moves[name].counts, "accent_split", f"{name}: {why}", tuple(placed)
                    )
                )
    return out


def _split_groups(pos: np.ndarray, split: str) -> tuple[list[list[int]], str]:
    """The groups that take turns on close accents; falls back when the formation can't split so."""
    n = len(pos)
    if split == "solo":
        return [[k] for k in alloc.soloist_order(pos)], "solo"
    for axis in (split, "fb" if split == "lr" else "lr"):
        a, b = alloc.halves(pos, axis)
        if b:
            return [a, b], axis
    return [[k] for k in alloc.soloist_order(pos)] if n > 1 else [list(range(n))], "solo"


def _group_text(split: str, side: int, group: list[int]) -> str:
    who = ", ".join(str(k + 1) for k in group)
    if split == "lr":
        return f"{'left' if side == 0 else 'right'} half (dancers {who})"
    if split == "fb":
        return f"{'front' if side == 0 else 'back'} row (dancers {who})"
    return f"soloist dancer {who}"


def _place_drum(
    tl: Timeline, d: SectionDesign, spans: list[FormationSpan], ctx: PlanContext
) -> list[Decision]:
    """METHOD §4.2 (song 2's B-melody): moves whose hits follow the drum pattern.

    Everybody dances it for the first ``drum_unison_counts``; then the halves answer each other
    occurrence by occurrence (a call and response), so a long drum groove is not one move tiled.
    """
    moves, rules = ctx.moves, ctx.rules
    t = d.texture
    rep = t.drum
    assert rep is not None and d.drum_move is not None
    hits = ", ".join(f"{h:g}" for h in rep.hits)
    unison_counts = rules.repetition.drum_unison_counts
    # Alternate the two best-matching moves every eight, so the groove stays linked but not monotonous.
    per = max(1, 8 // rep.unit_counts)
    out = []
    first = t.drum_starts[0] if t.drum_starts else 0
    answer = 0
    for i, o in enumerate(t.drum_starts):
        name = d.drum_move if d.drum_alternate is None or (i // per) % 2 == 0 else d.drum_alternate
        m = moves[name]
        link = (
            f"{name}'s hits follow the drum pattern every {rep.unit_counts} counts (hits {hits}; METHOD §4.2)"
        )
        if o - first < unison_counts or tl.n < 2:
            dancers, role, why, side, split = list(range(tl.n)), "unison", f"{link}: everyone", 0, "lr"
        else:
            groups, split = _split_groups(
                _positions_at(spans, o), d.split if d.split in ("lr", "fb") else "lr"
            )
            side = answer % len(groups)
            answer += 1
            # Only the dancers free for the whole answer take it, so the text names exactly who dances.
            dancers = [
                k
                for k in groups[side]
                if tl.free(k, o, o + max(m.counts, rep.unit_counts // m.counts * m.counts))
            ]
            role = "individual" if len(dancers) == 1 else "group"
            why = f"{link}: {_group_text(split, side, dancers)} answers"

        def move_of(_k: int, s: int = side, sp: str = split, nm: str = name) -> str:
            return mirror_of(nm, moves) if sp == "lr" and s == 1 else nm

        got: set[int] = set()
        for k in range(max(1, rep.unit_counts // m.counts)):
            got |= set(tl.put_many(dancers, move_of, o + k * m.counts, m.counts, role, why))
        if got:
            out.append(Decision(o, o + rep.unit_counts, "drum_pattern", why, tuple(sorted(got))))
    return out


def _place_canon(
    tl: Timeline, d: SectionDesign, spans: list[FormationSpan], ctx: PlanContext
) -> list[Decision]:
    """METHOD §3.2(2), §3.3(4): the repeated phrase passed along the dancers, 1, 2 or 4 counts apart by the tempo."""
    moves, rules = ctx.moves, ctx.rules
    t = d.texture
    rep = t.canon
    assert rep is not None and d.canon_move is not None
    m = moves[d.canon_move]
    rp = rules.repetition
    delay = alloc.canon_delay(ctx.music.tempo_bpm, rp.canon_delay_tempo_bpm, rp.canon_delays_counts)
    steps = alloc.canon_steps(tl.n, min(rp.max_canon_steps, rp.max_canon_chain_counts // delay + 1))
    out = []
    # A returning section passes only its first phrases along (the return is shown, then all together).
    waves = (
        rules.repetition.returning_canon_waves if rep.part == "section" else rules.repetition.max_canon_waves
    )
    for o in t.canon_starts[:waves]:
        order, direction = alloc.canon_order(_positions_at(spans, o), d.canon_reverse)

        def takers(start: int, order: list[int] = order) -> list[tuple[int, int]]:
            # A dancer who is busy is passed over and the next takes their step, so the chain keeps its
            # offset (a chain of two dancers ten counts apart does not read as a canon).
            got: list[tuple[int, int]] = []
            for k in order:
                s0 = start + steps[len(got)] * delay
                if s0 + m.counts <= t.end_count and tl.free(k, s0, s0 + m.counts):
                    got.append((k, s0))
            return got

        # The chain starts with the phrase, or a little later when an accent still holds its first
        # dancers, so that it runs through everyone in the stated order (nobody skipped at the head).
        shifts = range(max(1, min(rep.unit_counts, t.end_count - o)))
        start = max(shifts, key=lambda sh: (len(takers(o + sh)), -sh)) + o
        got = takers(start)
        if not got or (len({s0 for _, s0 in got}) < 2 and tl.n > 1):
            continue  # nobody to pass the phrase to: no canon
        what = (
            f"the {t.label} heard again"
            if rep.part == "section"
            else f"{rep.part} repeated every {rep.unit_counts} counts"
        )
        chain = " → ".join(str(k + 1) for k, _ in got)
        first_in = got[0][1]
        # Every wave names its first count, so waves of one phrase that overlap stay apart in
        # show.json (the moves of one chain share their reason; gunbu.metrics.staging.canon_report).
        late = f", from count {first_in}"
        why = (
            f"{what}: {d.canon_move} passed along the dancers {direction} ({chain}){late}, "
            f"{delay} count{'s' if delay > 1 else ''} apart at {ctx.music.tempo_bpm:.0f} BPM (canon, METHOD §3.2(2))"
        )
        for k, s0 in got:
            # A chain needs two dancers; a soloist simply dances the repeated phrase.
            tl.put(k, d.canon_move, s0, s0 + m.counts, "canon" if tl.n > 1 else "unison", why)
        out.append(Decision(first_in, got[-1][1] + m.counts, "canon", why, tuple(k for k, _ in got)))
    return out


def _place_opening(
    tl: Timeline, d: SectionDesign, moves: dict[str, MoveInfo], music: MusicAnalysis, rules: Rules, seed: int
) -> list[Decision]:
    """Gunbu: the intro may start from an opening pose — in the pickup counts when there are some."""
    pickup = music.eights[0].start_count if music.eights else 0
    limit = pickup if pickup > 0 else rules.structure.opening_pose_counts
    pool = opening_moves(moves, limit)
    if not pool:
        return []
    longest = max(moves[p].counts for p in pool)
    pool = [p for p in pool if moves[p].counts == longest]
    name = pick_near_energy(pool, moves, d.texture.energy, rng_for(seed, "opening"))
    assert name is not None
    length = moves[name].counts
    if not all(tl.free(k, 0, length) for k in range(tl.n)):
        return []
    why = "opening pose" + (f" in the {pickup} pickup counts" if pickup else "")
    got = tl.put_many(list(range(tl.n)), name, 0, length, "unison", why)
    return [Decision(0, length, "opening", f"{name}: {why}", tuple(got))]
