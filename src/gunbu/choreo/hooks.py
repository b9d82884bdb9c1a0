"""The hook (Gunbu's addition to METHOD §3.2): a returning chorus dances its first time's moves.

The sections whose label is in ``structure.repeat_labels`` come back with the same choreography:
each return copies its first time's moves count for count wherever its own travel and accents leave
the counts free, and the joins and what is left are filled through the move network as usual.
"""

from __future__ import annotations

from dataclasses import dataclass

from gunbu.choreo.context import PlanContext
from gunbu.choreo.fill import danced_counts, fill_timeline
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


@dataclass(frozen=True)
class HookReturn:
    """One return of a hook: where its first time starts, where it starts, counts compared, its label."""

    src_start: int
    dst_start: int
    length: int
    label: str


def repeat_hooks(
    tl: Timeline,
    designs: list[SectionDesign],
    returns: dict[int, int],
    graph: MoveGraph,
    ctx: PlanContext,
) -> list[HookReturn]:
    """Every return of a hook (``returns``: :func:`hook_sources`) danced as its first time, then filled.

    The decisions are stated by :func:`hook_decisions` once the plan's later steps (stamina, mirrored
    halves) have had their say, so the share they state is the show's."""
    out = []
    # The danced counts per move, kept up with the slots the returns add (they only add slots): not
    # counted again over the whole show at every return (issue 17).
    usage = danced_counts(tl.slots)
    seen = len(tl.slots)
    for i in sorted(returns):
        src, dst = designs[returns[i]], designs[i]
        length = hook_copy(tl, src, dst)
        danced_counts(tl.slots[seen:], usage)
        seen = len(tl.slots)
        fill_timeline(tl, designs, graph, ctx, only={i}, usage=dict(usage))  # the joins and this time's gaps
        danced_counts(tl.slots[seen:], usage)
        seen = len(tl.slots)
        out.append(HookReturn(src.start_count, dst.start_count, length, dst.texture.label))
    return out


def hook_decisions(tl: Timeline, hooks: list[HookReturn]) -> list[Decision]:
    """What each return repeats of its first time, measured on the finished timeline."""
    decisions = []
    for h in hooks:
        share = hook_share(tl, h.src_start, h.dst_start, h.length)
        decisions.append(
            Decision(
                h.dst_start,
                h.dst_start + h.length,
                "hook",
                (
                    f"{h.label} returns: {share:.0%} of the dancers' counts repeat counts {h.src_start}–"
                    f"{h.src_start + h.length - 1} move for move (the hook)"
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
    begin = src.start_count
    first = [sl for sl in tl.slots if sl.role != "travel" and sl.start_count >= begin and sl.end_count <= end]
    for sl in sorted(first, key=lambda x: (x.dancer, x.start_count)):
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
