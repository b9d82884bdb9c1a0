"""Planning around the user's pins (``gunbu.edits/1``, :mod:`gunbu.edits`), Gunbu's addition.

The plan is explicit, so a choreographer's corrections can be kept while everything else is planned
again: the song's sections are corrected before anything reads them (:func:`corrected_music`: the
plan, the returning hooks and the lights follow), formation pins start formations at their counts
(:mod:`gunbu.choreo.pinned_changes`, :mod:`gunbu.choreo.pinned_formations`), and after the travels are on the timeline the pinned moves,
the unison spans and the featured spans are put on it before the key motions (which then go to the
dancers still free, METHOD §3.1 step 3(b)). Every pin's effect is recorded as a :class:`PinNote`.
Pins that cannot all hold raise one :class:`InputError` naming them.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from gunbu.choreo.context import PlanContext
from gunbu.choreo.fill import exact_fill
from gunbu.choreo.formations import FormationPlan, _Chooser
from gunbu.choreo.model import Decision, PinNote, TransitionSpan
from gunbu.choreo.pinned_changes import choose_pinned, pins_of
from gunbu.choreo.sections import SectionDesign, design_at
from gunbu.choreo.seeding import rng_for
from gunbu.choreo.timeline import Timeline
from gunbu.edits import Edits, MovePin, SpanPin
from gunbu.errors import InputError
from gunbu.motion import MoveGraph
from gunbu.music.model import MusicAnalysis, Section

ACCOMPANY_ENERGY = 0.7  # the accompanying dancers dance this share of the section's energy
FEATURED_ENERGY_UP = 0.15  # and the featured ones a little more


def corrected_music(music: MusicAnalysis, edits: Edits | None) -> tuple[MusicAnalysis, list[PinNote]]:
    """``music`` with the ``sections`` pins applied: boundaries added, removed, sections relabelled."""
    if edits is None or not edits.sections:
        return music, []
    n = music.n_counts
    starts = {s.start_count: s.label for s in music.sections}
    notes = []
    for p in edits.sections:
        if not 0 <= p.start_count < n:
            raise InputError(f"{p.ref}: count {p.start_count} is outside the song (counts 0..{n - 1})")
        if p.boundary is False:
            if p.start_count == 0:
                raise InputError(f"{p.ref}: the song's first section cannot be removed")
            # Declarative, so applying the edits twice (a show planned with them) changes nothing more.
            starts.pop(p.start_count, None)
            what = f"no section boundary at count {p.start_count}"
        else:
            held = starts[max(c for c in starts if c <= p.start_count)]
            starts[p.start_count] = p.label or held
            what = f"section {starts[p.start_count]} from count {p.start_count}"
        notes.append(PinNote(p.ref, "section", p.start_count, p.start_count, (), what))
    bounds = sorted(starts)
    sections = tuple(
        Section(starts[a], music.count_to_s(a), music.count_to_s(b) if b < n else music.duration_s, a, b)
        for a, b in zip(bounds, [*bounds[1:], n], strict=True)
    )
    return dataclasses.replace(music, sections=sections), notes


def check_names(edits: Edits | None, n: int) -> None:
    for k in edits.names if edits is not None else {}:
        if k >= n:
            raise InputError(f"dancers: dancer {k + 1} is named but the show has {n} dancers")


def check_pins(edits: Edits, ctx: PlanContext) -> None:
    """The pins' counts, dancers and moves exist; no two pins ask for the same counts differently."""
    n, n_counts = ctx.n, ctx.music.n_counts
    for f in edits.formations:
        if f.start_count >= n_counts:
            raise InputError(f"{f.ref}: count {f.start_count} is past the song's last count {n_counts - 1}")
    for m in edits.moves:
        _check_move(m, ctx)
    by_dancer: dict[int, list[MovePin]] = {}
    for m in sorted(edits.moves, key=lambda m: (m.dancer, m.start_count)):
        prev = by_dancer.setdefault(m.dancer, [])
        if prev and prev[-1].start_count + ctx.moves[prev[-1].move].counts > m.start_count:
            raise InputError(
                f"{prev[-1].ref} and {m.ref} overlap: dancer {m.dancer + 1} cannot dance "
                f"{prev[-1].move} and {m.move} at count {m.start_count}"
            )
        prev.append(m)
    spans = sorted((*edits.featured, *edits.unison), key=lambda s: (s.start_count, s.ref))
    for s in spans:
        if s.end_count > n_counts:
            raise InputError(f"{s.ref}: end_count {s.end_count} is past the song's end (count {n_counts})")
        if any(k >= n for k in s.dancers):
            raise InputError(f"{s.ref}: dancer {max(s.dancers) + 1} is featured but the show has {n} dancers")
        if s.dancers and len(s.dancers) >= n:
            raise InputError(f"{s.ref}: featuring all {n} dancers leaves nobody to accompany; use unison")
    for a, b in zip(spans[:-1], spans[1:], strict=False):
        if b.start_count < a.end_count:
            raise InputError(
                f"{a.ref} and {b.ref} overlap at count {b.start_count}; a span is featured or unison"
            )
    for u in edits.unison:
        inside = [m for m in edits.moves if u.start_count <= m.start_count < u.end_count]
        if inside:
            raise InputError(
                f"{inside[0].ref} pins dancer {inside[0].dancer + 1}'s own move inside {u.ref} "
                f"(counts {u.start_count}-{u.end_count}), where everyone dances the same"
            )


def _check_move(m: MovePin, ctx: PlanContext) -> None:
    info = ctx.moves.get(m.move)
    if m.dancer >= ctx.n:
        raise InputError(f"{m.ref}: dancer {m.dancer + 1} does not exist; the show has {ctx.n} dancers")
    if info is None:
        raise InputError(
            f"{m.ref}: no move {m.move!r} in the library ('gunbu moves --sheet m.pdf' lists them)"
        )
    if info.travels:
        raise InputError(f"{m.ref}: {m.move} travels; the planner puts travels between formations")
    if m.start_count + info.counts > ctx.music.n_counts:
        raise InputError(
            f"{m.ref}: {m.move} ({info.counts} counts) at count {m.start_count} runs past the song's end"
        )


def choose_with_pins(chooser: _Chooser, designs: list[SectionDesign], ctx: PlanContext) -> FormationPlan:
    """:func:`gunbu.choreo.formations.choose_formations` with the formation and featured pins."""
    edits = ctx.edits
    assert edits is not None
    check_pins(edits, ctx)
    blocked = [(m.start_count, m.start_count + ctx.moves[m.move].counts, m.ref) for m in edits.moves]
    # The planner's own travels leave pinned moves free, as they leave strong accents' key motions.
    chooser.key_spans = [*chooser.key_spans, *((s, e, s) for s, e, _ref in blocked)]
    featured = [(f.ref, f.start_count, f.end_count, f.dancers) for f in edits.featured]
    notes = choose_pinned(chooser, designs, pins_of(edits.formations, featured, ctx.stage), blocked)
    fp = chooser.result()
    return FormationPlan(fp.spans, fp.transitions, fp.decisions, notes)


def place_pins(
    tl: Timeline,
    designs: list[SectionDesign],
    transitions: list[TransitionSpan],
    graph: MoveGraph,
    ctx: PlanContext,
) -> tuple[list[Decision], list[PinNote]]:
    """Travels, then the pinned moves, unison and featured spans on the timeline (module docstring)."""
    edits = ctx.edits
    if edits is None or not (edits.moves or edits.unison or edits.featured):
        return [], []
    everyone = list(range(tl.n))
    for tr in transitions:  # METHOD §3.4, as place_key_motions puts them (it skips them once there)
        tl.put_many(everyone, tr.travel_move, tr.start_count, tr.n_counts, "travel", tr.reason)
    notes: list[PinNote] = []
    for m in edits.moves:
        length = ctx.moves[m.move].counts
        if not tl.free(m.dancer, m.start_count, m.start_count + length):
            raise InputError(
                f"{m.ref}: dancer {m.dancer + 1}'s {m.move} at count {m.start_count} falls in a travel"
            )
        tl.put(
            m.dancer, m.move, m.start_count, m.start_count + length, "individual", f"pinned by {m.ref}", "pin"
        )
        what = f"dancer {m.dancer + 1} dances {m.move} at counts {m.start_count}-{m.start_count + length - 1}"
        notes.append(
            PinNote(
                m.ref,
                "move",
                m.start_count,
                m.start_count + length,
                (m.dancer,),
                what,
                (),
                ((m.dancer, m.start_count),),
            )
        )
    for u in edits.unison:
        put = _fill_span(tl, u, everyone, "unison", 1.0, designs, graph, ctx, shared=True)
        notes.append(
            PinNote(
                u.ref,
                "unison",
                u.start_count,
                u.end_count,
                tuple(everyone),
                "everyone dances the same moves",
                (),
                put,
            )
        )
    for f in edits.featured:
        rest = [k for k in everyone if k not in f.dancers]
        put = _fill_span(
            tl, f, list(f.dancers), "individual", 1.0 + FEATURED_ENERGY_UP, designs, graph, ctx, shared=False
        )
        put += _fill_span(tl, f, rest, "group", ACCOMPANY_ENERGY, designs, graph, ctx, shared=True)
        names = ", ".join(str(k + 1) for k in f.dancers)
        notes.append(
            PinNote(
                f.ref,
                "featured",
                f.start_count,
                f.end_count,
                f.dancers,
                f"dancers {names} front and centre with their own moves; the rest accompany",
                (),
                put,
            )
        )
    decisions = [Decision(p.start_count, p.end_count, "pin", f"{p.ref}: {p.what}", p.dancers) for p in notes]
    return decisions, notes


def _fill_span(
    tl: Timeline,
    span: SpanPin,
    dancers: list[int],
    role: str,
    energy_share: float,
    designs: list[SectionDesign],
    graph: MoveGraph,
    ctx: PlanContext,
    shared: bool,
) -> tuple[tuple[int, int], ...]:
    """The free counts of ``dancers`` in ``span`` filled through the move network (METHOD §3.6): one
    sequence for all when ``shared`` (dancers with the same gap dance the same), else each their own."""
    placed: list[tuple[int, int]] = []
    cache: dict[tuple[int, int, str | None], list[str]] = {}
    for k in dancers:
        for gs, ge in tl.gaps(k):
            s, e = max(gs, span.start_count), min(ge, span.end_count)
            if e <= s:
                continue
            before = tl.move_at[k][s - 1] if s > 0 else None
            key = (s, e, before)
            if not shared or key not in cache:
                d = design_at(designs, s)
                energy = float(np.clip(d.texture.energy * energy_share, 0.0, 1.0))
                rng = rng_for(ctx.seed, "pin", span.ref, s, k if not shared else -1)
                cache[key] = exact_fill(graph, ctx.moves, e - s, before, None, energy, d.texture.focus, rng)
            c = s
            for name in cache[key]:
                length = ctx.moves[name].counts
                tl.put(k, name, c, c + length, role, f"pinned by {span.ref}", "pin")
                placed.append((k, c))
                c += length
    return tuple(placed)
