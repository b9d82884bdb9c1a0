"""Steps 2 and 3(a) of METHOD §3.1: each section's key motions and the formation shapes they ask for.

A :class:`SectionDesign` holds the moves chosen for a section's accents (METHOD §3.2(1)), its canon
chain (§3.2(2)) or drum-linked move (§4.2), how close accents are split between the dancers, and the
formation families that make those moves look best (§3.3). A returning hook (the chorus, Gunbu's
addition) repeats its first time's choices.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gunbu.choreo.context import PlanContext
from gunbu.choreo.keymotions import (
    MoveInfo,
    accent_moves,
    base_name,
    canon_moves,
    downbeat_moves,
    drum_moves,
    hit_offset,
    pick_near_energy,
)
from gunbu.choreo.rules import Rules
from gunbu.choreo.seeding import rng_for
from gunbu.choreo.texture import SectionTexture
from gunbu.errors import DataError

SPLIT_NAMES = {"lr": "left half / right half", "fb": "front row / back row", "solo": "one soloist at a time"}
SHAPE_NAMES = {"hachi": "八"}


def shape_list(shapes: tuple[str, ...]) -> str:
    """Shape families as a choreographer writes them (``hachi`` is 八)."""
    return ", ".join(SHAPE_NAMES.get(s, s) for s in shapes)


@dataclass
class SectionDesign:
    texture: SectionTexture
    key: str  # names the section's random draws; a returning hook shares its first time's key
    hook_of: int | None  # index of the design this one repeats (METHOD beyond: the chorus hook)
    split: str | None  # lr | fb | solo for close accents (METHOD §3.2(1)), else None
    accent_move: dict[int, str] = field(default_factory=dict)  # offset from section start -> move
    canon_move: str | None = None
    canon_reverse: bool = False
    drum_move: str | None = None
    drum_alternate: str | None = None  # a second drum-linked move, so a long groove alternates
    drum_match: float = 0.0
    shapes: tuple[str, ...] = ()
    shape_rule: str = ""

    @property
    def start_count(self) -> int:
        return self.texture.start_count

    @property
    def end_count(self) -> int:
        return self.texture.end_count


def design_at(designs: list[SectionDesign], count: int) -> SectionDesign:
    """The design of the section that holds ``count`` (the last one starting at or before it)."""
    d = designs[0]
    for x in designs:
        if x.start_count <= count:
            d = x
    return d


def _allowed_splits(n: int, rules: Rules) -> list[str]:
    splits = [s for s in rules.accents.splits if s in SPLIT_NAMES]
    if n > rules.accents.max_dancers_for_solo or n < 2:
        splits = [s for s in splits if s != "solo"]
    return splits or ["lr"]


@dataclass
class _Pools:
    """The move pools every section draws from, and what the song has used so far."""

    all_accent: list[str]
    short_accent: list[str]
    downbeat_hits: list[str]
    used_drum: set[str] = field(default_factory=set)
    used_canon: set[str] = field(default_factory=set)


def design_sections(textures: list[SectionTexture], ctx: PlanContext) -> list[SectionDesign]:
    """One design per texture: its key motions' moves and the formation families they ask for."""
    moves, n, rules, seed = ctx.moves, ctx.n, ctx.rules, ctx.seed
    repeat_labels = set(rules.structure.repeat_labels)
    first_of: dict[str, int] = {}
    designs: list[SectionDesign] = []
    all_accent = accent_moves(moves)
    pools = _Pools(all_accent, accent_moves(moves, max_counts=2) or all_accent, downbeat_moves(moves))
    if not all_accent:
        raise DataError("the move library has no accent moves (category 'accent'); add one to the library")
    for t in textures:
        hook_of = first_of.get(t.label) if t.label in repeat_labels else None
        if t.label in repeat_labels and hook_of is None:
            first_of[t.label] = len(designs)
        # A returning hook draws with its first time's key, so the same music gets the same moves.
        key = (
            f"hook:{t.label}:{t.start_count - t.section.start_count}"
            if t.label in repeat_labels
            else f"section:{t.index}:{t.label}"
        )
        rng = rng_for(seed, "design", key)
        first = designs[hook_of] if hook_of is not None else None
        d = SectionDesign(texture=t, key=key, hook_of=hook_of, split=None)
        if t.close_accents and n >= 2:
            splits = _allowed_splits(n, rules)
            d.split = first.split if first and first.split else splits[int(rng.integers(len(splits)))]
        _design_accents(d, first, moves, pools, rng)
        if t.drum is not None:
            _design_drum(d, first, moves, pools, rules, rng)
        if t.canon is not None:
            _design_canon(d, first, moves, pools, rng, rules.repetition.canon_min_energy)
        d.shapes, d.shape_rule = shapes_for(d, moves, rules)
        designs.append(d)
    return designs


def _design_accents(
    d: SectionDesign,
    first: SectionDesign | None,
    moves: dict[str, MoveInfo],
    pools: _Pools,
    rng: np.random.Generator,
) -> None:
    t = d.texture
    for a in (*t.far_accents, *t.close_accents):
        rel = a.count - t.start_count
        if first and rel in first.accent_move:
            d.accent_move[rel] = first.accent_move[rel]
            continue
        pool = pools.short_accent if a in t.close_accents else pools.all_accent
        if a.count == t.start_count:
            # On count 1 of a section the dancers may just be arriving (METHOD §3.4): the move must hit
            # on its first count so the travel before it keeps its counts; without such an accent
            # move, a dance move that hits on its first count stands in.
            pool = [p for p in pool if hit_offset(moves[p]) == 0] or pools.downbeat_hits or pool
        name = pick_near_energy(pool, moves, max(t.energy, a.strength), rng)
        assert name is not None
        d.accent_move[rel] = name


def _design_drum(
    d: SectionDesign,
    first: SectionDesign | None,
    moves: dict[str, MoveInfo],
    pools: _Pools,
    rules: Rules,
    rng: np.random.Generator,
) -> None:
    if first and first.drum_move:
        d.drum_move, d.drum_match, d.drum_alternate = first.drum_move, first.drum_match, first.drum_alternate
        return
    t = d.texture
    rep = t.drum
    assert rep is not None
    got = drum_moves(
        moves,
        rep.hits,
        rep.unit_counts,
        t.energy,
        rules.repetition.hit_tolerance_counts,
        rules.repetition.min_hit_match,
        rng,
        keep=rules.repetition.drum_candidates,
        near=rules.repetition.drum_near_match,
    )
    # A new groove takes the well-matching moves the song has not danced to a groove yet, so
    # one move does not carry every drum section (the first-best stays when nothing else fits).
    fresh = [g for g in got if base_name(g[0]) not in pools.used_drum]
    got = fresh + [g for g in got if g not in fresh]
    # The alternate must match about as well as the main move.
    got = got[:1] + [g for g in got[1:2] if got and g[1] >= got[0][1] - rules.repetition.drum_alternate_match]
    if got:
        pools.used_drum.update(base_name(g[0]) for g in got)
        d.drum_move, d.drum_match = got[0]
        d.drum_alternate = got[1][0] if len(got) > 1 else None


def _design_canon(
    d: SectionDesign,
    first: SectionDesign | None,
    moves: dict[str, MoveInfo],
    pools: _Pools,
    rng: np.random.Generator,
    min_energy: float,
) -> None:
    if first and first.canon_move:
        d.canon_move, d.canon_reverse = first.canon_move, first.canon_reverse
        return
    t = d.texture
    assert t.canon is not None
    pool = canon_moves(moves, t.canon.unit_counts, "upper")
    # Gunbu: a chain reads only with large, clear moves (a chest-height hand roll vanishes among knee
    # bounces): the moves of at least min_energy, and among them the nearest to the section's energy.
    pool = [c for c in pool if moves[c].energy >= min_energy] or pool
    pool = [c for c in pool if base_name(c) not in pools.used_canon] or pool  # vary the chains' moves
    d.canon_move = pick_near_energy(pool, moves, max(t.energy, min_energy), rng)
    if d.canon_move:
        pools.used_canon.add(base_name(d.canon_move))
    d.canon_reverse = bool(rng.integers(2))


def shapes_for(d: SectionDesign, moves: dict[str, MoveInfo], rules: Rules) -> tuple[tuple[str, ...], str]:
    """METHOD §3.3: the formation shapes that make the section's moves look best."""
    f = rules.formation.shapes
    if d.canon_move:
        shapes = f["canon"]
        return shapes, f"METHOD §3.3(4): a canon reads in a {shape_list(shapes)}"
    if d.split:
        shapes = f[d.split]
        return shapes, (
            f"METHOD §3.3(3): moves for {SPLIT_NAMES[d.split]} need a "
            f"{shape_list(shapes).replace('_', ' ')} formation"
        )
    focus = d.texture.focus
    if d.drum_move and moves[d.drum_move].focus in ("lower", "upper"):
        focus = moves[d.drum_move].focus
    shapes = f[focus]
    what = (
        "steps (lower body) are intense: spread over the stage"
        if focus == "lower"
        else f"arms (upper body) carry the moves: {shape_list(shapes)}"
    )
    rule = "METHOD §3.3(1)" if focus == "lower" else "METHOD §3.3(2)"
    return shapes, f"{rule}: {what}"
