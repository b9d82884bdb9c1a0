"""Levels (Gunbu's group device, beyond METHOD §3.2; issue 18 item 3): some dancers low while the
others stand, where the music breathes.

A choreographer changes the height of the picture to let a passage breathe: the front row sinks so the
row behind is seen, alternate dancers go down and come up, the group kneels around a featured dancer.
Here, with the rules of ``[formation.levels]``:

- **where**: in a calm part (quieter than the song's median, ``texture.calm``) its quietest free eight;
  the last free eight before a section of ``before_labels`` (the group goes low and rises into it);
  the first free eight of a featured formation (the group low, the featured dancers standing);
- **who**: the front row (the dancers within ``row_m`` of the front-most place) when it is a real row
  (at least two, not everybody); else alternate dancers in stage order, chosen mirror-wise so the
  picture stays symmetric; everybody but the featured dancers behind a featured one;
- **what**: the library's low-level moves (``MoveTags.level``, measured on the captured motion) of the
  categories ``categories`` (no jumps: the stamina budget), the nearest in energy to the part, tiled
  over the eight's own slots count for count. Only eights whose moves are free to change (no travel,
  accent, canon, mirrored halves, hook return or pinned move) change, at least ``min_counts`` of the
  eight, so every earlier guarantee holds.

The low moves carry the role ``group`` and say it in their reason; ``show.json`` marks every move that
is not danced standing with its ``level``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from gunbu.choreo.allocation import stage_order
from gunbu.choreo.context import PlanContext
from gunbu.choreo.model import Decision, FormationSpan, MoveSlot
from gunbu.choreo.sections import SectionDesign
from gunbu.choreo.timeline import Timeline

LOW = ("low", "floor")
KEEP_ROLES = ("travel", "accent", "canon")


@dataclass(frozen=True)
class _Spot:
    """An eight to stage in levels: where, why, and who stays standing whatever the rule says."""

    start: int
    label: str
    why: str
    standing: tuple[int, ...] = ()
    featured: bool = False


def level_slots(slots: list[MoveSlot], ctx: PlanContext) -> list[MoveSlot]:
    """``slots`` with each move's level (standing, low, floor) from the move table."""
    return [
        replace(s, level=ctx.moves[s.move].level)
        if s.move in ctx.moves and ctx.moves[s.move].level != s.level
        else s
        for s in slots
    ]


def low_moves(ctx: PlanContext) -> dict[int, list[str]]:
    """counts -> the low moves of that length the levels device may use, sorted by name."""
    cats = set(ctx.rules.formation.levels.categories)
    out: dict[int, list[str]] = {}
    for name, m in sorted(ctx.moves.items()):
        if m.level in LOW and m.category in cats and not m.travels and not m.finish:
            out.setdefault(m.counts, []).append(name)
    return out


def _free_slots(mine: list[MoveSlot], k: int, a: int, b: int, min_counts: int) -> list[MoveSlot] | None:
    """Dancer k's slots (``mine``) wholly inside [a, b) that are free to change (no travel, accent,
    canon, device, hook return or pinned move), when they cover at least ``min_counts`` counts; else None."""
    own = [
        s
        for s in mine
        if s.dancer == k
        and a <= s.start_count
        and s.end_count <= b
        and s.role not in KEEP_ROLES
        and s.origin == "plan"  # not a hook's return nor a user's pin
        and not s.reason.startswith(("mirrored halves", "levels"))
    ]
    if sum(s.n_counts for s in own) < min_counts:
        return None
    return sorted(own, key=lambda s: s.start_count)


def _tile(counts: int, energy: float, pool: dict[int, list[str]], ctx: PlanContext, turn: int) -> list[str]:
    """Low moves filling ``counts`` exactly (longest first), nearest ``energy``; [] when none fit."""
    out: list[str] = []
    left = counts
    for c in sorted(pool, reverse=True):
        while c <= left and pool[c]:
            near = sorted(pool[c], key=lambda n: (abs(ctx.moves[n].energy - energy), n))[:3]
            out.append(near[(turn + len(out)) % len(near)])
            left -= c
    return out if left == 0 else []


def _low_runs(
    slots: list[MoveSlot], energy: float, pool: dict[int, list[str]], ctx: PlanContext, min_counts: int
) -> list[tuple[list[MoveSlot], list[str]]] | None:
    """The runs of back-to-back free ``slots`` with the low moves that tile each exactly (a run no
    low moves tile keeps its moves); None when the tiled runs cover fewer than ``min_counts``."""
    runs: list[list[MoveSlot]] = []
    for x in slots:
        if runs and runs[-1][-1].end_count == x.start_count:
            runs[-1].append(x)
        else:
            runs.append([x])
    out = []
    for j, run in enumerate(runs):
        moves = _tile(run[-1].end_count - run[0].start_count, energy, pool, ctx, j)
        if moves:
            out.append((run, moves))
    if sum(r[-1].end_count - r[0].start_count for r, _ in out) < min_counts:
        return None
    return out


def who_goes_low(p: np.ndarray, standing: tuple[int, ...], row_m: float) -> tuple[list[int], str]:
    """The dancers who go low in formation places ``p`` (see the module), and how to say it."""
    n = len(p)
    others = [k for k in range(n) if k not in standing]
    if standing:
        return others, "the group low around the featured " + _names(standing)
    front = [k for k in range(n) if p[k, 1] >= p[:, 1].max() - row_m]
    if 2 <= len(front) < n and len(front) <= n // 2 + 1:
        return sorted(front), "the front row low, the row behind standing"
    order = [int(k) for k in stage_order(p)]  # left to right as the audience sees it
    # Every other dancer from the second, taken mirror-wise from both wings (an odd group is symmetric
    # by itself; an even one alternates outside-in on each half).
    picks = {order[i] for i in range(1, (n + 1) // 2, 2)} | {
        order[n - 1 - i] for i in range(1, (n + 1) // 2, 2)
    }
    return sorted(picks), "alternate dancers low"


def _names(ks: tuple[int, ...] | list[int]) -> str:
    nums = [str(k + 1) for k in ks]
    if len(nums) == 1:
        return f"dancer {nums[0]}"
    return f"dancers {', '.join(nums[:-1])} and {nums[-1]}"


def _spots(designs: list[SectionDesign], spans: list[FormationSpan], ctx: PlanContext) -> list[_Spot]:
    lv = ctx.rules.formation.levels
    eights = [int(e.start_count) for e in ctx.music.eights]
    inten = np.asarray(ctx.music.intensity, dtype=float)
    out: list[_Spot] = []
    for i, d in enumerate(designs):
        inside = [e for e in eights if d.start_count <= e and e + 8 <= d.end_count]
        if not inside:
            continue
        nxt = designs[i + 1].texture.label if i + 1 < len(designs) else ""
        if d.texture.calm and lv.calm:
            quiet = sorted(
                inside, key=lambda e: (float(inten[e : e + 8].mean()) if len(inten) > e else 0.0, e)
            )
            out += [
                _Spot(e, d.texture.label, "the music breathes: a part quieter than the song's median")
                for e in quiet
            ]
        if nxt in lv.before_labels and nxt != d.texture.label:
            out += [
                _Spot(e, d.texture.label, f"low before the {nxt}, rising into it") for e in reversed(inside)
            ]
    if lv.featured:
        for f in spans:
            if f.featured:
                starts = [e for e in eights if f.start_count <= e and e + 8 <= f.end_count]
                out += [_Spot(e, "", "a featured span", f.featured, True) for e in starts]
    # Featured spans first, then the rises into a section, then the breaths.
    return sorted(out, key=lambda s: (not s.featured, "breathes" in s.why))


def stage_levels(
    tl: Timeline, designs: list[SectionDesign], spans: list[FormationSpan], ctx: PlanContext
) -> list[Decision]:
    """Levels in the plan (see the module): one eight per place the rules name, the decisions."""
    pool = low_moves(ctx)
    if not pool or ctx.n < 2:
        return []
    lv = ctx.rules.formation.levels
    done: set[tuple[str, int]] = set()  # (why, section start): one eight per reason and part
    taken: set[int] = set()
    out: list[Decision] = []
    # Each dancer's slots, indexed once and kept up as the levels change them, and the slots the
    # levels replace, dropped from the timeline at the end: not a pass over the whole show's slots
    # per place and dancer (issue 17).
    by_dancer: dict[int, list[MoveSlot]] = {}
    for x in tl.slots:
        by_dancer.setdefault(x.dancer, []).append(x)
    drop: set[int] = set()
    for spot in _spots(designs, spans, ctx):
        a = spot.start
        d = next((x for x in designs if x.start_count <= a < x.end_count), None)
        f = next((s for s in spans if s.start_count <= a and a + 8 <= s.end_count), None)
        if d is None or f is None or any(abs(a - t) < lv.min_gap_counts for t in taken):
            continue
        key = (spot.why, f.start_count if spot.featured else d.start_count)
        if key in done:
            continue
        low, who_why = who_goes_low(f.positions, spot.standing, lv.row_m)
        rows = {k: _free_slots(by_dancer.get(k, []), k, a, a + 8, lv.min_counts) for k in low}
        if not low or any(r is None for r in rows.values()):
            continue
        plans = {k: _low_runs(rows[k] or [], d.texture.energy, pool, ctx, lv.min_counts) for k in low}
        if any(pl is None for pl in plans.values()):
            continue
        reason = f"levels: {who_why} ({spot.why}; rules [formation.levels])"
        gone = {id(x) for k in low for run, _ in plans[k] or [] for x in run}
        drop |= gone
        for k in low:
            by_dancer[k] = [x for x in by_dancer.get(k, []) if id(x) not in gone]
            for run, moves in plans[k] or []:
                c = run[0].start_count
                tl.busy[k, c : run[-1].end_count] = False
                for m in moves:
                    tl.put(k, m, c, c + ctx.moves[m].counts, "group", reason)
                    by_dancer[k].append(tl.slots[-1])
                    c += ctx.moves[m].counts
        done.add(key)
        taken.add(a)
        text = f"{spot.label or d.texture.label}: {_names(low)} low while the others stand: {who_why} ({spot.why})"
        out.append(Decision(a, a + 8, "levels", text, tuple(low)))
    if drop:  # a level's own moves are never replaced by a later one (reason "levels")
        tl.slots = [x for x in tl.slots if id(x) not in drop]
    return out
