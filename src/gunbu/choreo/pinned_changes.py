"""The formation timeline with the user's formation and featured pins (``gunbu.edits/1``), Gunbu's
addition: the chooser's own changes at section starts (:mod:`gunbu.choreo.formations`), except where
a pinned formation comes too soon after one; the pinned changes at their counts, each travel taking
the counts its longest path needs (METHOD §3.4). The geometry of a pinned change is
:mod:`gunbu.choreo.pinned_formations`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

import numpy as np

from gunbu.choreo.model import Decision, PinNote
from gunbu.choreo.pinned_formations import (
    FEATURED_SPACING_M,
    Pinned,
    featured_places,
    opening_formation,
    pinned_change,
)
from gunbu.choreo.sections import SectionDesign, design_at
from gunbu.choreo.seeding import rng_for
from gunbu.edits import FormationPin
from gunbu.errors import InputError
from gunbu.stage import Stage, Transition

if TYPE_CHECKING:
    from gunbu.choreo.formations import _Chooser as _ChooserLike


def shifted_design(d: SectionDesign, count: int) -> SectionDesign:
    """``d`` as if it began at ``count`` (the texts and draws of a change inside a section)."""
    return dataclasses.replace(d, texture=dataclasses.replace(d.texture, start_count=count))


def pin_note(pin: Pinned, what: str) -> tuple[PinNote, Decision]:
    note = PinNote(
        pin.ref,
        "formation",
        pin.start_count,
        pin.start_count,
        tuple(sorted(pin.places)),
        what,
        (pin.start_count,),
    )
    return note, Decision(pin.start_count, pin.start_count, "pin", f"{pin.ref}: {what}", note.dancers)


def pins_of(
    formations: tuple[FormationPin, ...], featured: list[tuple[str, int, int, tuple[int, ...]]], stage: Stage
) -> list[Pinned]:
    """The formation pins in count order: the user's, then a featured span's where no user pin starts."""
    out = [Pinned(f.ref, f.start_count, f.shape, {k: (x, z) for k, x, z in f.positions}) for f in formations]
    taken = {p.start_count for p in out}
    for ref, s, e, dancers in featured:
        if s not in taken:
            out.append(Pinned(ref, s, None, featured_places(dancers, stage), featured_until=e))
    return sorted(out, key=lambda p: p.start_count)


def travel_need(longest_m: float, min_counts: int, step_m: float) -> int:
    """Counts a pinned travel needs: the longest path at a comfortable step, even (METHOD §3.4)."""
    need = math.ceil(max(0.0, longest_m) / step_m - 1e-9)
    need += need % 2
    return max(min_counts, need)


def choose_pinned(
    ch: _ChooserLike, designs: list[SectionDesign], pins: list[Pinned], blocked: list[tuple[int, int, str]]
) -> list[PinNote]:
    """The formation timeline with ``pins``: the chooser's own changes at section starts, except
    where a pinned formation comes too soon after; the pinned changes at their counts. ``blocked``:
    (start, end, ref) of pinned moves, which no travel may take."""
    notes: list[PinNote] = []
    rules = ch.rules
    min_hold, max_travel = rules.structure.min_hold_counts, rules.travel.max_counts
    if pins and pins[0].start_count == 0:
        first = pins[0]
        f = opening_formation(first, ch.pool, ch.n, ch.stage)
        ch.current = f
        note, dec = pin_note(first, f"opening formation {f.name}, pinned")
        ch.spans.append((0, f, f"{designs[0].texture.label}: {f.name}, pinned by {first.ref}"))
        ch.decisions.append(dec)
        notes.append(note)
        pins = pins[1:]
    else:
        ch.open(designs[0])
    events: list[tuple[int, int, object]] = [(d.start_count, 1, d) for d in designs[1:]]
    events += [(p.start_count, 0, p) for p in pins]
    events += [(p.featured_until, 2, p) for p in pins if p.featured_until is not None]
    previous_start = 0
    last_pin: Pinned | None = None
    for count, kind, obj in sorted(events, key=lambda e: (e[0], e[1])):
        if count >= ch.music.n_counts:
            continue
        d = design_at(designs, count)
        soon = [p for p in pins if count <= p.start_count < count + min_hold + max_travel and p is not obj]
        if kind == 0:
            assert isinstance(obj, Pinned)
            notes.append(_pinned_travel(ch, d, obj, last_pin, blocked))
            last_pin = obj
            continue
        if kind == 1:
            entered, previous_start = previous_start, count
        else:
            entered = previous_start
        if soon:
            ch.held(
                count,
                f"{d.texture.label} at count {count}: {ch.current.name} kept, the formation pinned "
                f"by {soon[0].ref} comes at count {soon[0].start_count}",
            )
            continue
        ch.change_at(d if kind == 1 else shifted_design(d, count), entered)
    return notes


def _pinned_travel(
    ch: _ChooserLike, d: SectionDesign, pin: Pinned, last: Pinned | None, blocked: list[tuple[int, int, str]]
) -> PinNote:
    """Commit the change into ``pin``'s formation, arriving on its count."""
    c = pin.start_count
    here = np.asarray(ch.current.positions, dtype=float)
    if pin.featured_until is not None:
        # The featured dancers take the front places in the order they stand, so their paths do not cross.
        order = sorted(pin.places, key=lambda k: (float(here[k, 0]), k))
        spots = sorted(pin.places.values())
        pin = dataclasses.replace(pin, places=dict(zip(order, spots, strict=True)))
    tr = (
        _featured_change(here, pin, ch)
        if pin.featured_until is not None
        else pinned_change(here, pin, ch.pool, ch.n, ch.stage)
    )
    tr_rules = ch.rules.travel
    need = travel_need(float(tr.longest_distance_m), tr_rules.min_counts, tr_rules.step_m_per_count)
    room = c - ch.held_since
    if need > room:
        since = (
            f"the formation pinned by {last.ref} at count {last.start_count}"
            if last and last.start_count == ch.held_since
            else f"the formation at count {ch.held_since}"
        )
        raise InputError(
            f"{pin.ref}: the dancers need {need} counts to walk the {float(tr.longest_distance_m):.1f} m "
            f"into the formation at count {c}, but {since} leaves {room}; move the pins apart"
        )
    for s, e, ref in blocked:
        if s < c and e > c - need:
            raise InputError(
                f"{ref} (counts {s}-{e}) falls in the {need}-count travel into the formation pinned by "
                f"{pin.ref} at count {c}; move one of them"
            )
    saved = ch.rules
    # The chooser's travel counts are capped for its own changes; a pinned one takes what it needs.
    ch.rules = dataclasses.replace(
        saved, travel=dataclasses.replace(tr_rules, max_counts=max(need, tr_rules.max_counts))
    )
    try:
        what = f"{tr.formation.name} pinned at count {c}" + (
            f" ({len(pin.places)} dancers placed)" if pin.places else ""
        )
        ch.travel(shifted_design(d, c), tr, need, c, what, _rng(ch, pin))
    finally:
        ch.rules = saved
    start, form, _why = ch.spans[-1]
    ch.spans[-1] = (start, form, f"{d.texture.label}: {form.name}, pinned by {pin.ref}")
    kind = "featured" if pin.featured_until is not None else "formation"
    note, dec = pin_note(
        pin,
        f"{what}; travel {need} counts, {int(tr.crossings)} crossings, clearance {float(tr.min_clearance_m):.2f} m",
    )
    ch.decisions.append(dec)
    return dataclasses.replace(note, kind=kind)


def _featured_change(here: np.ndarray, pin: Pinned, ch: _ChooserLike) -> Transition:
    """Front and centre; when no way there is free of crossings, the front row a little to the side
    the featured dancers stand on, or a row further back."""
    side = 1.0 if float(np.mean([here[k, 0] for k in pin.places])) >= 0 else -1.0
    first: InputError | None = None
    for dz in (0.0, -FEATURED_SPACING_M / 2):
        for dx in (0.0, 0.75, 1.5):
            places = {k: (x + side * dx, z + dz) for k, (x, z) in pin.places.items()}
            if not ch.stage.contains(np.array(list(places.values()))):
                continue
            try:
                return pinned_change(here, dataclasses.replace(pin, places=places), ch.pool, ch.n, ch.stage)
            except InputError as exc:
                first = first or exc
    assert first is not None
    raise first


def _rng(ch: _ChooserLike, pin: Pinned) -> np.random.Generator:
    return rng_for(ch.seed, "pin", pin.ref, pin.start_count)
