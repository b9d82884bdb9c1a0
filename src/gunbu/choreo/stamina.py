"""Gunbu (issue 18 item 4): the dancers' stamina, after METHOD §3.1's five steps.

A person dancing a whole song cannot jump through it: in any ``window_counts`` counts a dancer
jumps or hops at most ``max_jump_share`` of the counts, and after ``hard_run_counts`` counts in a row
of hard moves takes a breath (``breath_counts`` counts at a calmer energy). Both are kept by swapping
filled moves (role ``fill``, never a key motion or a travel) for the move of the same counts that
joins their neighbours as well (the move network's costs, METHOD §3.6), chosen by the move alone so
unison dancers swap alike. The same measures are reported by ``gunbu evaluate``
(:func:`stamina_report`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from gunbu.choreo.context import PlanContext
from gunbu.choreo.hooks import HookReturn
from gunbu.choreo.keymotions import MoveInfo, hit_offset
from gunbu.choreo.model import Decision, MoveSlot, TransitionSpan
from gunbu.choreo.rules import StaminaRules
from gunbu.choreo.timeline import Timeline
from gunbu.motion import MoveGraph
from gunbu.motion.graph import FILL_CATEGORIES

# How much a swap's energy may differ from the wanted one, per unit, against the join costs.
W_ENERGY = 1.0


def is_jump(m: MoveInfo) -> bool:
    """A jump or hop: category jump, or a travel that jumps."""
    return m.category == "jump" or m.travel_kind == "jump" or m.travel_family == "jump"


def jump_counts(
    moves: list[tuple[str, int, int]],
    info: dict[str, MoveInfo],
    n_counts: int,
    jumps: frozenset[str] | None = None,
) -> np.ndarray:
    """Per count, 1 where the dancer's move (name, start, end) jumps; ``jumps``: the names of
    ``info`` that jump (:func:`jumping`) when known."""
    out = np.zeros(n_counts)
    for name, s, e in moves:
        if (name in jumps) if jumps is not None else (name in info and is_jump(info[name])):
            out[s:e] = 1.0
    return out


def jumping(info: dict[str, MoveInfo]) -> frozenset[str]:
    """The names of the moves of ``info`` that jump or hop (:func:`is_jump`)."""
    return frozenset(name for name, m in info.items() if is_jump(m))


def window_share(mask: np.ndarray, window: int) -> np.ndarray:
    """The share of each ``window``-count window (sliding by a count) where ``mask`` is set."""
    if mask.size == 0:
        return np.zeros(0)
    if mask.size <= window:
        return np.array([float(mask.mean())])
    c = np.concatenate([[0.0], np.cumsum(mask)])
    return (c[window:] - c[:-window]) / window


def hard_runs(energy: np.ndarray, hard: float, run: int) -> list[int]:
    """Counts right after each run of ``run`` counts in a row at energy >= ``hard`` (a breath is due)."""
    out, length = [], 0
    for c, e in enumerate(energy):
        if length >= run:
            out.append(c)
            length = 0
        length = length + 1 if e >= hard else 0
    return out


class _Swapper:
    """The same-count replacement of a move, cached by (move, purpose) so every dancer swaps alike."""

    def __init__(
        self, graph: MoveGraph, info: dict[str, MoveInfo], keep: tuple[tuple[int, int], ...] = ()
    ) -> None:
        self.graph, self.info, self.keep = graph, info, keep
        self.jumps = jumping(info)
        self.cache: dict[tuple[str, ...], str | None] = {}
        ok = [
            i
            for i, n in enumerate(graph.names)
            if n in info
            and info[n].category in FILL_CATEGORIES
            and not info[n].travels
            and not is_jump(info[n])
            and not info[n].finish
        ]
        self.cand = np.array(ok, dtype=int)

    def swap(
        self,
        name: str,
        purpose: str,
        max_energy: float,
        target: float,
        keep_hit: bool = False,
        avoid: tuple[str, ...] = (),
    ) -> str | None:
        """``avoid``: the moves danced just before and after, so a swap makes no run of one move
        (dancers in unison have the same neighbours and still swap alike)."""
        key = (name, purpose, *sorted(avoid))
        if key not in self.cache:
            self.cache[key] = self._best(name, max_energy, target, keep_hit, avoid)
        return self.cache[key]

    def _best(
        self, name: str, max_energy: float, target: float, keep_hit: bool, avoid: tuple[str, ...]
    ) -> str | None:
        g = self.graph
        if name not in g.index or not len(self.cand):
            return None
        i = g.index[name]
        ok = (g.counts[self.cand] == g.counts[i]) & (g.energy[self.cand] <= max_energy + 1e-9)
        if avoid:
            ok &= np.array([g.names[j] not in avoid for j in self.cand])
        if keep_hit:
            # A key motion's swap hits where it did: the accent stays met.
            offset = hit_offset(self.info[name])
            ok &= np.array(
                [
                    bool(self.info[g.names[j]].hits) and hit_offset(self.info[g.names[j]]) == offset
                    for j in self.cand
                ]
            )
        c = self.cand[ok]
        if not len(c):
            return None
        cost = g.weights[i, c] + g.weights[c, i] + W_ENERGY * np.abs(g.energy[c] - target)
        return g.names[int(c[int(np.argmin(cost))])]


def keep_stamina(
    tl: Timeline,
    graph: MoveGraph,
    ctx: PlanContext,
    transitions: list[TransitionSpan],
    hooks: Sequence[HookReturn] = (),
) -> list[Decision]:
    """Swap filled moves until every dancer keeps the jump budget and takes a breath after a hard run;
    where only a jumping travel is left over the budget, everybody walks it instead (``transitions``
    is updated). A move of a hook (its first time or one of its ``hooks`` returns) is swapped only
    with its copies, alike in the first time and every return, so the hook still repeats move for
    move; the breaths leave the hooks as they are."""
    sr, info = ctx.rules.stamina, ctx.moves
    keep = tuple(sorted({(h.src_start, h.src_start + h.length) for h in hooks}))
    swapper = _Swapper(graph, info, keep)
    near = _Neighbours(tl)
    decisions: list[Decision] = []
    for k in range(tl.n):
        decisions += _jump_budget(tl, k, swapper, sr, transitions, near, hooks)
        decisions += _breaths(tl, k, swapper, sr, near)
    return decisions


def hook_copies(
    tl: Timeline, i: int, hooks: Sequence[HookReturn], own: Sequence[int] | None = None
) -> list[int]:
    """Slot ``i`` and its copies in the hook it belongs to (the first time and every return dance the
    same move at the same place in the hook): the slots of the same dancer and move at those counts.
    ``own``: the indices of that dancer's slots when known (:class:`_Neighbours`), else all are read."""
    s = tl.slots[i]
    src = next(
        (
            (h.src_start, s.start_count - h.dst_start)
            for h in hooks
            if s.origin == "hook" and h.dst_start <= s.start_count < h.dst_start + h.length
        ),
        None,
    ) or next(
        (
            (h.src_start, s.start_count - h.src_start)
            for h in hooks
            if s.origin != "hook" and h.src_start <= s.start_count < h.src_start + h.length
        ),
        None,
    )
    if src is None:
        return [i]
    first, at = src
    starts = {first + at} | {h.dst_start + at for h in hooks if h.src_start == first}
    slots = tl.slots
    return [
        j
        for j, o in ((j, slots[j]) for j in (range(len(slots)) if own is None else sorted(own)))
        if o.dancer == s.dancer
        and o.move == s.move
        and o.start_count in starts
        and o.n_counts == s.n_counts
        and o.role != "travel"
    ] or [i]


def _walk_instead(
    tl: Timeline, i: int, info: dict[str, MoveInfo], transitions: list[TransitionSpan], why: str
) -> list[Decision]:
    """Everybody's jumping travel of slot ``i`` walked instead (a walk or step-touch of the same counts)."""
    s = tl.slots[i]
    t_i = next(
        (
            j
            for j, t in enumerate(transitions)
            if t.start_count <= s.start_count and s.end_count <= t.end_count
        ),
        None,
    )
    if t_i is None:
        return []
    walks = sorted(
        (n for n, m in info.items() if m.travels and not is_jump(m) and m.counts == info[s.move].counts),
        key=lambda n: (abs(info[n].energy - info[s.move].energy), n),
    )
    if not walks:
        return []
    new = walks[0]
    t = transitions[t_i]
    kind = info[new].travel_family or info[new].travel_kind or ""
    transitions[t_i] = replace(t, travel_move=new, travel_kind=kind, reason=f"{t.reason}; {why}")
    out = []
    for j, o in enumerate(tl.slots):
        if (
            o.role == "travel"
            and o.move == s.move
            and o.start_count == s.start_count
            and o.end_count == s.end_count
        ):
            out.append(_swap(tl, j, new, why))
    return out[:1]


def _is_hook(s: MoveSlot, keep: tuple[tuple[int, int], ...] = ()) -> bool:
    """A returning hook's move (gunbu.choreo.hooks) or one of its first time (``keep``): repeated move
    for move, as --explain says."""
    return s.origin == "hook" or any(s.start_count < b and a < s.end_count for a, b in keep)


class _Neighbours:
    """Which slots of the same dancer end where a slot starts and start where it ends, indexed once
    (a swap changes a slot's move, never its counts, so the index holds while the moves change)."""

    def __init__(self, tl: Timeline) -> None:
        self.tl = tl
        self.ending: dict[tuple[int, int], list[int]] = {}
        self.starting: dict[tuple[int, int], list[int]] = {}
        self.by_dancer: dict[int, list[int]] = {}
        for j, o in enumerate(tl.slots):
            self.ending.setdefault((o.dancer, o.end_count), []).append(j)
            self.starting.setdefault((o.dancer, o.start_count), []).append(j)
            self.by_dancer.setdefault(o.dancer, []).append(j)
        for lst in self.by_dancer.values():
            lst.sort(key=lambda j: tl.slots[j].start_count)

    def slots_of(self, k: int) -> list[int]:
        """Dancer ``k``'s slots (indices into ``tl.slots``) in time order, as they were indexed."""
        return self.by_dancer.get(k, [])

    def of(self, i: int) -> tuple[str, ...]:
        """The moves the dancer of slot ``i`` dances right before and right after it."""
        s, slots = self.tl.slots[i], self.tl.slots
        near = self.ending.get((s.dancer, s.start_count), []) + self.starting.get((s.dancer, s.end_count), [])
        return tuple(sorted({slots[j].move for j in near}))


def _swap(tl: Timeline, i: int, new: str, why: str) -> Decision:
    s = tl.slots[i]
    tl.slots[i] = replace(s, move=new, reason=f"{s.reason}; {why}")
    for c in range(s.start_count, s.end_count):
        tl.move_at[s.dancer][c] = new
    return Decision(s.start_count, s.end_count, "stamina", f"{s.move} → {new}: {why}", (s.dancer,))


def _jump_budget(
    tl: Timeline,
    k: int,
    swapper: _Swapper,
    sr: StaminaRules,
    transitions: list[TransitionSpan],
    near: _Neighbours,
    hooks: Sequence[HookReturn] = (),
) -> list[Decision]:
    info = swapper.info
    out: list[Decision] = []
    limit = sr.max_jump_share + 1e-9
    start = 0  # windows before this one were over the budget with nothing left to swap
    why = (
        f"stamina: at most {sr.max_jump_share:.0%} of any {sr.window_counts} counts "
        "jumps or hops (rules.toml [stamina])"
    )
    while True:
        idx = near.slots_of(k)
        mask = jump_counts(
            [(tl.slots[i].move, tl.slots[i].start_count, tl.slots[i].end_count) for i in idx],
            info,
            tl.n_counts,
            swapper.jumps,
        )
        share = window_share(mask, sr.window_counts)
        over = np.flatnonzero(share[start:] > limit)
        if not over.size:
            return out
        w0 = start + int(over[0])
        w1 = w0 + min(sr.window_counts, tl.n_counts)
        options = [
            i
            for i in idx
            if tl.slots[i].start_count < w1
            and tl.slots[i].end_count > w0
            and tl.slots[i].move in swapper.jumps
        ]
        done = _calmer(
            tl,
            sorted(options, key=lambda i: _order(tl.slots[i], swapper.keep)),
            swapper,
            transitions,
            near,
            hooks,
            why,
        )
        out += done
        if not done:
            # Only moves with no stand-in jump there: reported, not forced; the later windows are kept.
            start = w0 + 1


def _order(s: MoveSlot, keep: tuple[tuple[int, int], ...]) -> tuple[int, int, int]:
    """The filled jump that lasts longest (then the latest) goes first, then the key motions (swapped
    for a move that hits on the same count), then a hook's move (with its copies), last everybody's
    travel."""
    rank = 3 if s.role == "travel" else 2 if _is_hook(s, keep) else 0 if s.role == "fill" else 1
    return (rank, -s.n_counts, -s.start_count)


def _calmer(
    tl: Timeline,
    options: list[int],
    swapper: _Swapper,
    transitions: list[TransitionSpan],
    near: _Neighbours,
    hooks: Sequence[HookReturn],
    why: str,
) -> list[Decision]:
    """The first of ``options`` (slots that jump) danced calmer: a walk for a travel, else the move of
    the same counts (and hit, for a key motion) that joins its neighbours best; no decision when none
    has a stand-in."""
    info = swapper.info
    for i in options:
        s = tl.slots[i]
        if s.role == "travel":
            done = _walk_instead(tl, i, info, transitions, why)
            if done:
                return done
            continue
        key = s.role != "fill"
        new = swapper.swap(
            s.move, "jump_key" if key else "jump", 1.0, info[s.move].energy, keep_hit=key, avoid=near.of(i)
        )
        if new is None:
            continue
        copies = hook_copies(tl, i, hooks, near.slots_of(s.dancer)) if _is_hook(s, swapper.keep) else [i]
        done = [
            _swap(tl, j, new, why + (" (with the hook's copies)" if len(copies) > 1 else "")) for j in copies
        ]
        return [done[0] if len(done) == 1 else _merged(done)]
    return []


def _merged(done: list[Decision]) -> Decision:
    """One decision for a hook's move swapped in its first time and its returns."""
    d = done[0]
    at = ", ".join(f"{x.start_count}–{x.end_count - 1}" for x in done)
    return Decision(d.start_count, done[-1].end_count, d.rule, f"{d.reason} (counts {at})", d.dancers)


def _breaths(tl: Timeline, k: int, swapper: _Swapper, sr: StaminaRules, near: _Neighbours) -> list[Decision]:
    info = swapper.info
    out: list[Decision] = []
    idx = near.slots_of(k)
    energy = np.zeros(tl.n_counts)
    for i in idx:
        s = tl.slots[i]
        energy[s.start_count : s.end_count] = info[s.move].energy
    for c in hard_runs(energy, sr.hard_energy, sr.hard_run_counts):
        for i in idx:
            s = tl.slots[i]
            if not (s.start_count <= c < s.end_count) or s.role != "fill" or _is_hook(s, swapper.keep):
                continue
            if info[s.move].energy <= sr.breath_energy:
                break
            new = swapper.swap(s.move, "breath", sr.breath_energy, sr.breath_energy, avoid=near.of(i))
            if new is not None:
                why = (
                    f"stamina: a breath after {sr.hard_run_counts} hard counts (energy ≥ "
                    f"{sr.hard_energy:.2f}) in a row"
                )
                out.append(_swap(tl, i, new, why))
            break
    return out
