"""Group devices after the fill (Gunbu's, beyond METHOD §3.2): mirrored halves.

A choreographer shows a symmetric formation by having its halves dance mirror images: the audience's
left half dances the move, the right half its mirror (``<move>_mirror``), so the picture opens and
closes about the centre line. Here, in every section standing in a mirror-symmetric formation, the
first eight free of travel, accents and canons becomes mirrored halves (rules ``[formation.devices]``):
each right-half dancer dances the mirror of their left partner's moves, the dancers on the centre line
keep theirs. Only moves with a mirror in the library are used and the eight's counts stay whole, so
every earlier guarantee holds; an eight whose mirror would put a dancer over the stamina budget (more
jumps than they danced there) is left as it was.
"""

from __future__ import annotations

import numpy as np

from gunbu.choreo.context import PlanContext
from gunbu.choreo.model import Decision, FormationSpan, MoveSlot
from gunbu.choreo.stamina import jump_counts, window_share
from gunbu.choreo.timeline import Timeline

CENTRE_TOL_M = 0.15


def mirror_name(move: str, names: set[str]) -> str | None:
    """The library's mirror of ``move`` (``x`` ↔ ``x_mirror``), or None."""
    other = move[: -len("_mirror")] if move.endswith("_mirror") else f"{move}_mirror"
    return other if other in names else None


def _partners(p: np.ndarray) -> dict[int, int] | None:
    """right-half dancer -> their mirror partner on the left, when the formation is mirror symmetric."""
    m = p * np.array([-1.0, 1.0])
    d = np.linalg.norm(m[:, None, :] - p[None, :, :], axis=2)
    partner = d.argmin(axis=1)
    if len(p) < 2 or d.min(axis=1).max() > 0.05:
        return None
    return {k: int(partner[k]) for k in range(len(p)) if p[k, 0] > CENTRE_TOL_M}


def _slots_by_dancer(tl: Timeline) -> dict[int, list[MoveSlot]]:
    """Each dancer's slots (read once per section: 64 dancers scanned every slot for every eight)."""
    out: dict[int, list[MoveSlot]] = {k: [] for k in range(tl.n)}
    for s in tl.slots:
        out.setdefault(s.dancer, []).append(s)
    return out


def _eight_slots(by_dancer: dict[int, list[MoveSlot]], k: int, a: int, b: int) -> list[MoveSlot] | None:
    """Dancer k's slots in [a, b) when they lie wholly inside it and are free to change (no travel,
    accent, canon or pinned move)."""
    own = sorted(
        (s for s in by_dancer.get(k, []) if s.start_count < b and s.end_count > a),
        key=lambda s: s.start_count,
    )
    if not own or own[0].start_count < a or own[-1].end_count > b:
        return None
    if any(s.role in ("travel", "accent", "canon") or s.origin == "pin" for s in own):
        return None  # the user's pins (gunbu.choreo.pins) are kept as they were asked
    return own


def mirrored_halves(tl: Timeline, spans: list[FormationSpan], ctx: PlanContext) -> list[Decision]:
    """One eight per section in a symmetric formation becomes mirrored halves (see the module)."""
    labels = set(ctx.rules.formation.devices.mirror_labels)
    names = set(ctx.moves)
    out: list[Decision] = []
    eights = [int(e.start_count) for e in ctx.music.eights]
    why = "mirrored halves: the right half dances the mirror of the left (Gunbu's group device)"
    for sec in ctx.music.sections:
        if sec.label not in labels:
            continue
        by_dancer: dict[int, list[MoveSlot]] | None = None
        for a in (e for e in eights if sec.start_count <= e and e + 8 <= sec.end_count):
            f = next((s for s in spans if s.start_count <= a and a + 8 <= s.end_count), None)
            pairs = None if f is None else _partners(f.positions)
            if not pairs:
                continue
            by_dancer = _slots_by_dancer(tl) if by_dancer is None else by_dancer
            rows = {k: _eight_slots(by_dancer, k, a, a + 8) for k in range(tl.n)}
            if any(r is None for r in rows.values()):
                continue
            left = set(pairs.values())
            if not all(mirror_name(s.move, names) for k in left for s in rows[k] or []):
                continue
            if not _keeps_budget(tl, pairs, rows, a, ctx):
                continue
            drop = {id(s) for r in pairs for s in rows[r] or []}
            tl.slots = [s for s in tl.slots if id(s) not in drop]
            for r, partner in sorted(pairs.items()):
                tl.busy[r, a : a + 8] = False
                for s in rows[partner] or []:
                    tl.put(r, str(mirror_name(s.move, names)), s.start_count, s.end_count, "group", why)
            out.append(Decision(a, a + 8, "mirror", f"{sec.label}: {why}", tuple(sorted(pairs))))
            break
    return out


def _keeps_budget(
    tl: Timeline, pairs: dict[int, int], rows: dict[int, list[MoveSlot] | None], a: int, ctx: PlanContext
) -> bool:
    """Whether every right-half dancer keeps the jump budget (rules ``[stamina]``) dancing their partner's
    mirror in the eight at ``a`` (or jumps no more there than before, when already over it)."""
    sr, info = ctx.rules.stamina, ctx.moves
    for r, partner in pairs.items():
        own = [(s.move, s.start_count, s.end_count) for s in tl.slots if s.dancer == r]
        before = jump_counts(own, info, tl.n_counts)
        after = before.copy()
        after[a : a + 8] = jump_counts(
            [(s.move, s.start_count, s.end_count) for s in rows[partner] or []], info, tl.n_counts
        )[a : a + 8]
        worst = window_share(after, sr.window_counts).max(initial=0.0)
        if worst > sr.max_jump_share + 1e-9 and worst > window_share(before, sr.window_counts).max(
            initial=0.0
        ):
            return False
    return True
