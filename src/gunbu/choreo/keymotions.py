"""Choosing the key motions' moves from the library (METHOD §3.1 step 2, §2 music–motion correlation).

Every choice prefers moves whose energy is near the section's (move energy follows intensity) and
draws among the closest few with the seeded generator, so seeds give different but fitting shows.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from gunbu.errors import DataError
from gunbu.motion import Library

# Categories that can be danced on the spot as a move of their own (not travels, not pauses).
DANCE_CATEGORIES = ("step", "arm", "full_body", "accent", "turn", "jump")


@dataclass(frozen=True)
class MoveInfo:
    name: str
    counts: int
    category: str
    focus: str
    energy: float
    hits: tuple[float, ...]
    travels: bool
    travel_kind: str | None
    finish: bool
    mirrorable: bool
    travel_family: str | None = None  # walk | step_touch | slide | jump: how a captured move steps
    genre: str | None = None
    level: str = "standing"


def move_table(library: Library) -> dict[str, MoveInfo]:
    """The facts the planner needs about every move, read once."""
    out: dict[str, MoveInfo] = {}
    for name in library.names():
        t = library.tags_of(name)  # tags, counts and hits without decoding a stored move's frames
        out[name] = MoveInfo(
            name=name,
            counts=int(library.counts_of(name)),
            category=t.category,
            focus=t.focus,
            energy=float(t.energy),
            hits=tuple(float(h) for h in library.hits_of(name)),
            travels=bool(t.travels),
            travel_kind=t.travel_kind,
            finish=bool(t.finish),
            mirrorable=bool(t.mirrorable),
            travel_family=t.travel_family,
            genre=t.genre,
            level=t.level,
        )
    return out


def pick_near_energy(
    names: list[str],
    moves: dict[str, MoveInfo],
    energy: float,
    rng: np.random.Generator,
    top: int = 3,
    avoid: frozenset[str] = frozenset(),
) -> str | None:
    """One of the ``top`` moves nearest in energy (drawn by ``rng``), avoiding ``avoid`` if possible."""
    pool = [n for n in names if n not in avoid] or list(names)
    if not pool:
        return None
    pool.sort(key=lambda n: (abs(moves[n].energy - energy), n))
    pool = pool[: max(1, top)]
    return pool[int(rng.integers(len(pool)))]


def base_name(name: str) -> str:
    return name[: -len("_mirror")] if name.endswith("_mirror") else name


def mirror_of(name: str, moves: dict[str, MoveInfo]) -> str:
    """The other-side variant of a move if the library has one (``x`` ↔ ``x_mirror``), else the move."""
    other = base_name(name) if name.endswith("_mirror") else name + "_mirror"
    return other if other in moves else name


def accent_moves(moves: dict[str, MoveInfo], max_counts: int = 4) -> list[str]:
    """Moves that hit an accent: category accent, short, not a finishing-only pose, not travelling."""
    out = [n for n, m in moves.items() if m.category == "accent" and m.counts <= max_counts and not m.travels]
    nonfinish = [n for n in out if not moves[n].finish]
    if out:
        return sorted(nonfinish or out)
    # A library without accent moves (a user's): its most energetic short moves with a hit stand in.
    pool = [
        n
        for n, m in moves.items()
        if m.category in DANCE_CATEGORIES and not m.travels and m.counts <= max_counts and m.hits
    ]
    pool.sort(key=lambda n: (-moves[n].energy, n))
    return sorted(pool[: max(1, len(pool) // 3)])


def hit_offset(move: MoveInfo) -> int:
    """Counts from the start of the move to its first hit, so the hit lands on the accent.

    Hits lie in 0..counts; a hit on the last frame is the first count of the loop's next turn.
    """
    return _hit_offset(move.hits, move.counts)


@cache
def _hit_offset(hits: tuple[float, ...], counts: int) -> int:
    # Kept per (hits, counts): the accent placement asks it of every move for every accent (issue 16).
    if not hits:
        return 0
    return int(round(min(h % counts for h in hits))) % counts


def downbeat_moves(moves: dict[str, MoveInfo], max_counts: int = 4, min_energy: float = 0.4) -> list[str]:
    """On-the-spot moves that hit on their very first count (for accents on an arrival count)."""
    return sorted(
        n
        for n, m in moves.items()
        if m.category in DANCE_CATEGORIES
        and not m.travels
        and m.counts <= max_counts
        and m.energy >= min_energy
        and m.hits
        and hit_offset(m) == 0
    )


def finish_moves(moves: dict[str, MoveInfo]) -> list[str]:
    """Moves that end in a held pose good for the end of a song (METHOD §3.2(1): the ending accent)."""
    out = [n for n, m in moves.items() if m.finish and not m.travels]
    if not out:
        out = accent_moves(moves)
    return sorted(out)


def opening_moves(moves: dict[str, MoveInfo], max_counts: int) -> list[str]:
    """Short standing poses for the first counts of the intro."""
    return sorted(
        n for n, m in moves.items() if m.category == "idle" and m.counts <= max_counts and not m.travels
    )


def canon_moves(moves: dict[str, MoveInfo], unit_counts: int, focus: str) -> list[str]:
    """Moves to pass along the dancers: fit the unit, on the spot, arms first (they read in a line)."""
    pool = [
        n
        for n, m in moves.items()
        if m.category in ("arm", "full_body", "step", "turn")
        and not m.travels
        and 2 <= m.counts <= min(4, unit_counts)
    ]
    preferred = [n for n in pool if moves[n].focus == focus] or [n for n in pool if moves[n].focus == "upper"]
    return sorted(preferred or pool)


def tiled_hits(move: MoveInfo, unit_counts: int) -> list[float]:
    """The move's hits when it is repeated to fill one unit of the pattern."""
    reps = max(1, unit_counts // move.counts)
    hits = sorted({h % move.counts for h in move.hits})  # a hit on the last frame is the next turn's first
    return [h + k * move.counts for k in range(reps) for h in hits]


def hit_match(move: MoveInfo, pattern_hits: tuple[float, ...], unit_counts: int, tol: float) -> float:
    """How well a move's hits follow a drum pattern: F-measure of hits matched within ``tol`` counts."""
    mine = np.asarray(tiled_hits(move, unit_counts), dtype=float)
    pat = np.asarray(pattern_hits, dtype=float)
    if mine.size == 0 or pat.size == 0:
        return 0.0
    near = np.abs(mine[:, None] - pat[None, :]) <= tol
    recall = float(near.any(axis=0).mean())
    precision = float(near.any(axis=1).mean())
    return 0.0 if recall + precision == 0 else 2 * recall * precision / (recall + precision)


def hit_tolerance(pattern_hits: tuple[float, ...], tol: float) -> float:
    """The matching tolerance, kept under half the pattern's closest hits (16ths must not all match 8ths)."""
    h = sorted(set(pattern_hits))
    gaps = [b - a for a, b in zip(h[:-1], h[1:], strict=True) if b - a > 1e-9]
    return min(tol, 0.49 * min(gaps)) if gaps else tol


def drum_moves(
    moves: dict[str, MoveInfo],
    pattern_hits: tuple[float, ...],
    unit_counts: int,
    energy: float,
    tol: float,
    min_match: float,
    rng: np.random.Generator,
    keep: int = 2,
    near: float = 0.15,
) -> list[tuple[str, float]]:
    """Moves whose hits best follow the drum pattern (METHOD §4.2 song 2), best first, with their match.

    Up to ``keep`` different moves (not mirrors of each other) within ``near`` of the best match, so a
    long groove can alternate between them instead of repeating one move.
    """
    tol = hit_tolerance(pattern_hits, tol)
    scored = []
    match: dict[tuple[tuple[float, ...], int], float] = {}  # moves and their mirrors share their hits
    for n, m in moves.items():
        if m.travels or m.category not in DANCE_CATEGORIES or not m.hits or unit_counts % m.counts:
            continue
        score = match.get((m.hits, m.counts))
        if score is None:
            score = match[m.hits, m.counts] = hit_match(m, pattern_hits, unit_counts, tol)
        if score >= min_match:
            scored.append((round(score, 3), n))
    out: list[tuple[str, float]] = []
    while scored and len(out) < keep:
        best = max(sc for sc, _ in scored)
        if out and best < out[0][1] - near:
            break
        tied = sorted(n for sc, n in scored if sc >= best - 1e-9)
        name = pick_near_energy(tied, moves, energy, rng)
        assert name is not None
        out.append((name, best))
        scored = [(sc, n) for sc, n in scored if base_name(n) != base_name(name)]
    return out


def travel_moves(moves: dict[str, MoveInfo]) -> list[str]:
    out = sorted(n for n, m in moves.items() if m.travels and m.travel_kind)
    if not out:
        raise DataError(
            "the move library has no travel moves (jump_…, slide_…, walk_…); add one to the library"
        )
    return out
