"""The hook (Gunbu's addition to METHOD §3.2): a returning chorus dances its first time's moves.

The sections whose label is in ``structure.repeat_labels`` come back with the same choreography:
each return copies its first time's moves count for count wherever its own travel and accents leave
the counts free, and the joins and what is left are filled through the move network as usual.
"""

from __future__ import annotations

from gunbu.choreo.context import PlanContext
from gunbu.choreo.fill import fill_timeline
from gunbu.choreo.model import Decision
from gunbu.choreo.rules import Rules
from gunbu.choreo.sections import SectionDesign
from gunbu.choreo.timeline import Timeline
from gunbu.motion import MoveGraph


def hook_sources(designs: list[SectionDesign], rules: Rules) -> dict[int, int]:
    """{design index of a returning hook: index of its first time} (the same part of a repeated label)."""
    repeat_labels = set(rules.structure.repeat_labels)
    first: dict[str, int] = {}
    out: dict[int, int] = {}
    for i, d in enumerate(designs):
        if d.texture.label not in repeat_labels:
            continue
        if d.key in first:
            out[i] = first[d.key]
        else:
            first[d.key] = i
    return out


def repeat_hooks(
    tl: Timeline,
    designs: list[SectionDesign],
    returns: dict[int, int],
    graph: MoveGraph,
    ctx: PlanContext,
) -> list[Decision]:
    """Every return of a hook (``returns``: :func:`hook_sources`) danced as its first time, then filled."""
    decisions = []
    for i in sorted(returns):
        src, dst = designs[returns[i]], designs[i]
        length = hook_copy(tl, src, dst)
        fill_timeline(tl, designs, graph, ctx, only={i})  # the joins and this time's gaps
        share = hook_share(tl, src.start_count, dst.start_count, length)
        decisions.append(
            Decision(
                dst.start_count,
                dst.start_count + length,
                "hook",
                (
                    f"{dst.texture.label} returns: {share:.0%} of the dancers' counts repeat counts {src.start_count}–"
                    f"{src.start_count + length - 1} move for move (the hook)"
                    + ("" if share >= 1.0 else "; the rest is this time's travel, accents and joins")
                ),
            )
        )
    return decisions


def hook_copy(tl: Timeline, src: SectionDesign, dst: SectionDesign) -> int:
    """The hook (beyond the paper): the returning chorus dances its first time's moves count for count,
    wherever its own travel and accents leave the counts free. Returns the number of counts compared."""
    offset = dst.start_count - src.start_count
    length = min(src.end_count - src.start_count, dst.end_count - dst.start_count)
    end = src.start_count + length
    for sl in sorted(tl.slots, key=lambda x: (x.dancer, x.start_count)):
        if sl.role == "travel" or sl.start_count < src.start_count or sl.end_count > end:
            continue
        s0, e0 = sl.start_count + offset, sl.end_count + offset
        if tl.free(sl.dancer, s0, e0):
            why = f"{dst.texture.label} returns: as at counts {sl.start_count}–{sl.end_count - 1} (the hook); {sl.reason}"
            tl.put(sl.dancer, sl.move, s0, e0, sl.role, why, origin="hook")
    return length


def hook_share(tl: Timeline, src_start: int, dst_start: int, length: int) -> float:
    """Share of the dancers' counts of the return whose move is the first time's move at the same count."""
    if length <= 0:
        return 0.0
    same = sum(
        tl.move_at[k][dst_start + c] == tl.move_at[k][src_start + c]
        for k in range(tl.n)
        for c in range(length)
    )
    return same / (tl.n * length)
