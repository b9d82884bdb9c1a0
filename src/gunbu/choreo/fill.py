"""Step 5 of METHOD §3.1: every count still empty is filled through the move network (§3.6).

Each gap of a dancer's timeline, cut at section starts, becomes the cheapest sequence of moves of
exactly its counts from the move before it to the move after it (:meth:`gunbu.motion.MoveGraph.fill`,
Dijkstra), at the section's energy and body focus. Unison dancers share their fills, and a returning
hook meets the same gaps in the same order, so it gets the same fills.
"""

from __future__ import annotations

from bisect import bisect_left, bisect_right
from collections.abc import Iterable

import numpy as np

from gunbu.choreo.context import PlanContext
from gunbu.choreo.keymotions import MoveInfo, base_name
from gunbu.choreo.model import MoveSlot
from gunbu.choreo.rules import FillRules
from gunbu.choreo.sections import SectionDesign
from gunbu.choreo.seeding import rng_for
from gunbu.choreo.texture import SectionTexture
from gunbu.choreo.timeline import Timeline
from gunbu.errors import DataError
from gunbu.motion import MoveGraph


def fill_timeline(
    tl: Timeline,
    designs: list[SectionDesign],
    graph: MoveGraph,
    ctx: PlanContext,
    only: set[int] | None = None,
    skip: set[int] | frozenset[int] = frozenset(),
    usage: dict[str, int] | None = None,
) -> None:
    """Fill every empty count of the sections ``only`` (all but ``skip``) through ``graph``.

    ``usage``: the danced counts per move of the timeline so far (:func:`danced_counts`) when the
    caller keeps them (a hook's returns fill one after another); the dict is updated here."""
    moves, rules, seed = ctx.moves, ctx.rules, ctx.seed
    repeat_labels = set(rules.structure.repeat_labels)
    cache: dict[tuple, list[str]] = {}
    bounds = [d.start_count for d in designs]
    usage = danced_counts(tl.slots) if usage is None else usage
    ordered = all(a <= b for a, b in zip(bounds[:-1], bounds[1:], strict=True))
    lo, hi = 0, tl.n_counts
    if only and ordered:
        # The counts the sections ``only`` cover (each runs to the next one's start): a hook's return
        # looks at its own counts, not at every dancer's whole song once per return (issue 17).
        lo = min(bounds[i] if i > 0 else 0 for i in only)
        hi = max(bounds[i + 1] if i + 1 < len(bounds) else tl.n_counts for i in only)
    # A hook's fills are danced again at every return (hook_copy): they count that many times.
    times: dict[str, int] = {}
    for d in designs:
        times[d.key] = times.get(d.key, 0) + 1
    for k in range(tl.n):
        seen: dict[tuple, int] = {}
        for gs, ge in tl.gaps(k, lo, hi):
            inner = (
                bounds[bisect_right(bounds, gs) : bisect_left(bounds, ge)]
                if ordered
                else [b for b in bounds if gs < b < ge]
            )
            cuts = [gs, *inner, ge]
            for s, e in zip(cuts[:-1], cuts[1:], strict=True):
                di = _design_index(bounds, s, ordered)
                if di in skip or (only is not None and di not in only):
                    continue
                d = designs[di]
                t = d.texture
                before = tl.move_at[k][s - 1] if s > 0 else None
                if s == t.start_count and t.label in repeat_labels:
                    before = None  # the hook starts the same way each time it returns
                after = tl.move_at[k][e] if e < tl.n_counts else None
                # The n-th gap of this shape in this section: a returning hook meets the same gaps in
                # the same order and gets the same fills; unison dancers share them.
                base = (d.key, e - s, before, after)
                nth = seen.get((t.index, base), 0)
                seen[(t.index, base)] = nth + 1
                ckey = (*base, nth)
                if ckey not in cache:
                    cache[ckey] = _spread_fill(
                        graph,
                        moves,
                        e - s,
                        before,
                        after,
                        t,
                        usage,
                        [
                            rng_for(seed, "fill", *ckey, j) if j else rng_for(seed, "fill", *ckey)
                            for j in range(rules.fill.tries)
                        ],
                        rules.fill,
                    )
                c = s
                for name in cache[ckey]:
                    length = moves[name].counts
                    usage[base_name(name)] = usage.get(base_name(name), 0) + length * times[d.key]
                    tl.put(
                        k,
                        name,
                        c,
                        c + length,
                        "fill",
                        f"filled through the move network ({t.label}, energy {t.energy:.2f}, METHOD §3.6)",
                    )
                    c += length


def danced_counts(slots: Iterable[MoveSlot], out: dict[str, int] | None = None) -> dict[str, int]:
    """Danced counts per move (a move and its mirror together) of ``slots``, added to ``out``."""
    out = {} if out is None else out
    for sl in slots:  # base_name inlined: this runs over every slot of the show
        m = sl.move
        b = m[: -len("_mirror")] if m.endswith("_mirror") else m
        out[b] = out.get(b, 0) + sl.end_count - sl.start_count
    return out


def _overuse(
    seq: list[str], before: str | None, usage: dict[str, int], moves: dict[str, MoveInfo], fr: FillRules
) -> float:
    total = max(1, sum(usage.values()))
    cost = sum(max(0.0, usage.get(base_name(m), 0) / total - fr.max_share) * moves[m].counts for m in seq)
    names = [base_name(m) for m in ([before] if before else []) + seq]
    return cost + fr.repeat_penalty * sum(a == b for a, b in zip(names[:-1], names[1:], strict=False))


def _spread_fill(
    graph: MoveGraph,
    moves: dict[str, MoveInfo],
    n_counts: int,
    before: str | None,
    after: str | None,
    t: SectionTexture,
    usage: dict[str, int],
    rngs: list[np.random.Generator],
    fr: FillRules,
) -> list[str]:
    best: tuple[float, list[str]] | None = None
    total = max(1, sum(usage.values()))
    for net_i in range(2):
        net = graph
        if net_i == 1:
            if best is None:
                break
            # The over-used moves of the best draw leave the network (with their mirrors); the joins need
            # the moves either side of the gap, so those stay.
            over = {base_name(m) for m in best[1] if usage.get(base_name(m), 0) / total > fr.max_share}
            banned = frozenset(n for n in moves if base_name(n) in over and n not in (before, after))
            if not banned:
                break
            net = graph.without(banned)
        reuse = net.reuse_cost(usage)
        for rng in rngs:
            try:
                seq = exact_fill(net, moves, n_counts, before, after, t.energy, t.focus, rng, reuse)
            except DataError:
                break
            cost = _overuse(seq, before, usage, moves, fr)
            if best is None or cost < best[0] - 1e-12:
                best = (cost, seq)
            if best[0] <= 0.0:
                return best[1]
    if best is None:
        raise _no_fill(n_counts)
    return best[1]


def _design_index(bounds: list[int], count: int, ordered: bool) -> int:
    """The last section starting at or before ``count`` (the first one before them all)."""
    if ordered:
        return max(0, bisect_right(bounds, count) - 1)
    i = 0
    for j, b in enumerate(bounds):
        if b <= count:
            i = j
    return i


def exact_fill(
    graph: MoveGraph,
    moves: dict[str, MoveInfo],
    n_counts: int,
    before: str | None,
    after: str | None,
    energy: float,
    focus: str,
    rng: np.random.Generator,
    reuse: np.ndarray | None = None,
) -> list[str]:
    """A sequence of moves of exactly ``n_counts`` counts from ``before`` towards ``after`` (the move
    network's search, METHOD §3.6), of ``focus`` if the network has one, else of any focus;
    ``reuse``: the network's cost of dancing each move again (:meth:`MoveGraph.reuse_cost`)."""
    for f in (focus, None):
        seq = list(graph.fill(n_counts, before, after, energy, rng, focus=f, reuse=reuse))
        if seq and all(s in moves for s in seq) and sum(moves[s].counts for s in seq) == n_counts:
            return seq
    raise _no_fill(n_counts)


def _no_fill(n_counts: int) -> DataError:
    return DataError(
        f"the move network found no sequence of exactly {n_counts} counts; the library needs "
        "moves of 1 and 2 counts"
    )
