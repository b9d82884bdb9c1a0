"""How the dancers travel between formations (METHOD §3.4): the counts and the travel move.

Everybody travels in the same counts with the same move (the same number of steps); the counts
come from the longest path, and the kind of travel (jump, slide, walk) from the tempo, the energy
of the section being entered and the ground to cover per count — the rule is in rules.toml.
"""

from __future__ import annotations

import math

import numpy as np

from gunbu.choreo.keymotions import MoveInfo, base_name, pick_near_energy, travel_moves
from gunbu.choreo.rules import Rules


def travel_counts(longest_m: float, rules: Rules) -> int:
    """Counts for the travel: the longest path at a comfortable step, even, within [min, max]."""
    tr = rules.travel
    need = math.ceil(max(0.0, float(longest_m)) / tr.step_m_per_count)
    need += need % 2  # dancers count travels in pairs of counts (a step and its close)
    return int(min(tr.max_counts, max(tr.min_counts, need)))


def _range_fit(value: float, lo_hi: tuple[float, float]) -> tuple[int, float]:
    lo, hi = float(lo_hi[0]), float(lo_hi[1])
    if lo <= value <= hi:
        return 1, 0.0
    width = max(hi - lo, 1e-6)
    return 0, (lo - value if value < lo else value - hi) / width


def rank_travel_kinds(
    tempo_bpm: float, energy: float, m_per_count: float, rules: Rules, calm: bool = False
) -> list[str]:
    """Travel kinds best first: the weighted number of fitting ranges (tempo, energy, ground per count),
    then the nearest misses. The tempo weighs most: a jump per count hangs in the air at a slow tempo,
    where a slide fills the count. Into a ``calm`` part (quieter than the song's median, issue 18
    item 4) nobody jumps: the jump is left out."""
    w = rules.travel.weights
    scored = []
    for kind, spec in sorted(rules.travel.kinds.items()):
        if calm and kind == "jump":
            continue
        score, miss = 0.0, 0.0
        for weight, value, fits in (
            (w.tempo_bpm, tempo_bpm, spec.tempo_bpm),
            (w.energy, energy, spec.energy),
            (w.m_per_count, m_per_count, spec.m_per_count),
        ):
            fit, d = _range_fit(value, fits)
            score += weight * fit
            miss += weight * d
        scored.append((-score, miss, kind))
    return [k for _, _, k in sorted(scored)]


# The stepping families of captured travel moves (found by root speed and foot contacts) that dance
# each travel kind, best first: a walk may be a step-touch, a slide only a slide, a jump only a jump.
FAMILIES = {"walk": ("walk", "step_touch"), "slide": ("slide",), "jump": ("jump",)}
# A travel is drawn among this many different moves (not mirrors of each other) nearest in energy.
TRAVEL_CHOICES = 4


def choose_travel_move(
    moves: dict[str, MoveInfo], kinds: list[str], energy: float, rng: np.random.Generator
) -> tuple[str, str]:
    """(move, kind): a travel move of the best-ranked kind the library has, near in energy. The kind
    is the move's stepping family where it has one (walk, step_touch, slide, jump), else its kind."""
    names = travel_moves(moves)
    for kind in kinds:
        for family in FAMILIES.get(kind, (kind,)):
            pool = [n for n in names if moves[n].travel_family == family]
            if not pool and family == kind:
                pool = [n for n in names if moves[n].travel_kind == kind and moves[n].travel_family is None]
            if pool:
                return _draw(pool, moves, energy, rng), family
    name = names[0]
    return name, str(moves[name].travel_family or moves[name].travel_kind)


def _draw(pool: list[str], moves: dict[str, MoveInfo], energy: float, rng: np.random.Generator) -> str:
    """One of the few moves nearest in energy, a move and its mirror counting as one choice."""
    if not any(moves[n].travel_family for n in pool):
        name = pick_near_energy(pool, moves, energy, rng, top=2)  # the authored library: as before
        assert name is not None
        return name
    ranked = sorted(pool, key=lambda n: (abs(moves[n].energy - energy), n))
    bases: list[str] = []
    for n in ranked:
        if base_name(n) not in bases:
            bases.append(base_name(n))
        if len(bases) == TRAVEL_CHOICES:
            break
    base = bases[int(rng.integers(len(bases)))]
    sides = [n for n in pool if base_name(n) == base]
    return sides[int(rng.integers(len(sides)))]


def local_tempo_bpm(counts_s: tuple[float, ...], count: int, fallback_bpm: float) -> float:
    """Tempo around ``count`` from the count grid (the song's tempo may change)."""
    lo, hi = max(0, count - 4), min(len(counts_s) - 1, count + 4)
    if hi - lo < 1:
        return float(fallback_bpm)
    dt = (counts_s[hi] - counts_s[lo]) / (hi - lo)
    return float(60.0 / dt) if dt > 0 else float(fallback_bpm)
