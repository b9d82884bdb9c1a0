"""Formations the user pinned (``gunbu.edits/1`` ``formations`` and ``featured``), Gunbu's addition.

A formation pin starts a formation at its count: the group stands in the pinned shape, with the
pinned dancers on their places and the others on the rest of the pattern's places, chosen by eq. (1)
(METHOD §3.4) with the pinned dancers' destinations fixed. The travel into it keeps every guarantee
of a planned change — no crossing paths, the clearance of two body radii, a walkable step — and
takes the counts it needs out of the formation before it (a pinned formation may stand less than two
eights; the planner's own changes still stand two). Where the pins cannot all hold, one
:class:`InputError` names them and says why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.spatial.distance import cdist, pdist

import gunbu.choreo.allocation as alloc
from gunbu.errors import InputError
from gunbu.stage import SHAPES, Formation, Stage, Transition, generate, plan_transition
from gunbu.stage.assignment import Option
from gunbu.stage.geometry import crossing_mask, crossing_pairs, polyline_crossing_pairs
from gunbu.stage.paths import min_clearance, path_lengths, path_points
from gunbu.stage.repair import fix_motion

# Unpinned dancers keep this much room from a pinned place (two body radii and a hand's breadth).
ROOM_M = 0.8
FEATURED_SPACING_M = 1.5
CROSSING_PRICE_M = 1000.0  # eq. (1) never pays this to cross a pinned path when it can go round
FEATURED_FROM_FRONT_M = 0.9
SWINGS_M = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0)  # how far a path may swing out to go round a pinned one
SWING_SAMPLES = 33


@dataclass(frozen=True)
class Pinned:
    """One formation pin as the planner reads it: its places by dancer (0-based) and who asked."""

    ref: str
    start_count: int
    shape: str | None
    places: dict[int, tuple[float, float]]
    featured_until: int | None = None  # a featured span's end: the planner may change formation there


def featured_places(dancers: tuple[int, ...], stage: Stage) -> dict[int, tuple[float, float]]:
    """Featured dancers front and centre, side by side (the audience's left first)."""
    m = len(dancers)
    spacing = FEATURED_SPACING_M if m < 2 else min(FEATURED_SPACING_M, 2 * stage.half_x_m / (m - 1))
    z = stage.half_z_m - FEATURED_FROM_FRONT_M
    return {k: ((i - (m - 1) / 2) * spacing, z) for i, k in enumerate(dancers)}


def check_places(pin: Pinned, n: int, stage: Stage) -> None:
    """Pinned places must name this group's dancers, lie on the stage and leave bodies apart."""
    for k, (x, z) in pin.places.items():
        if k >= n:
            raise InputError(f"{pin.ref}: dancer {k + 1} is pinned but the show has {n} dancers")
        if not stage.contains(np.array([x, z])):
            raise InputError(
                f"{pin.ref}: dancer {k + 1} at ({x:.2f}, {z:.2f}) m is off the {stage.width_m:g} x "
                f"{stage.depth_m:g} m stage (centres stay {stage.body_radius_m:g} m inside its edges)"
            )
    ks = sorted(pin.places)
    for i, a in enumerate(ks):
        for b in ks[i + 1 :]:
            d = math.dist(pin.places[a], pin.places[b])
            if d < stage.min_clearance_m - 1e-9:
                raise InputError(
                    f"{pin.ref}: dancers {a + 1} and {b + 1} are pinned {d:.2f} m apart at count "
                    f"{pin.start_count}; bodies need {stage.min_clearance_m:.2f} m between centres"
                )


def shape_candidates(
    pool: list[Formation], shape: str | None, n: int, stage: Stage, ref: str
) -> list[Formation]:
    """The patterns a pin's ``shape`` names: a pattern name, else a shape family (METHOD §3.3)."""
    if shape is None:
        return pool
    named = [f for f in pool if f.pattern == shape or f.name == shape]
    if named:
        return named
    by_shape = [f for f in pool if f.shape == shape] or [f for f in pool if shape in f.families]
    if by_shape:
        return by_shape
    if shape in SHAPES:
        return [generate(n, shape, stage)]
    raise InputError(
        f"{ref}: unknown shape {shape!r}; give one of {', '.join(SHAPES)} or a pattern name "
        f"('gunbu formations --dancers {n} --sheet f.png' draws them)"
    )


def merged_places(f: Formation, places: dict[int, tuple[float, float]], stage: Stage) -> np.ndarray | None:
    """``f``'s places with the pinned dancers' places put in for the nearest ones, the free places
    within :data:`ROOM_M` of a pinned one stepped back to that distance; None when that leaves two
    places closer than :data:`ROOM_M` or one off the stage. Row k of the result is dancer k's place
    for pinned dancers; the other rows hold the free places in ``f``'s order."""
    n = f.n
    pinned = sorted(places)
    q = np.array([places[k] for k in pinned], dtype=float).reshape(-1, 2)
    p = np.asarray(f.positions, dtype=float)
    _rows, cols = linear_sum_assignment(cdist(q, p))
    free = [j for j in range(n) if j not in set(cols.tolist())]
    rest = p[free].copy()
    if len(rest) and len(q):
        # A dragged dancer pushes a neighbour aside a little rather than the whole pattern away.
        for _ in range(3):
            d = cdist(rest, q)
            near = np.argwhere(d < ROOM_M - 1e-9)
            if len(near) == 0:
                break
            for i, j in near:
                away = rest[i] - q[j]
                length = float(np.linalg.norm(away))
                unit = away / length if length > 1e-9 else np.array([1.0, 0.0])
                rest[i] = q[j] + unit * ROOM_M
        if float(cdist(rest, q).min()) < ROOM_M - 1e-6:
            return None
        if len(rest) > 1 and float(pdist(rest).min()) < ROOM_M - 1e-6:
            return None
    if not stage.contains(rest):
        return None
    out = np.zeros((n, 2))
    others = [k for k in range(n) if k not in places]
    out[pinned] = q
    out[others] = rest
    return out


def pinned_transition(
    here: np.ndarray, target: np.ndarray, fixed: list[int], f: Formation, stage: Stage
) -> Transition | None:
    """Eq. (1) with the pinned dancers' destinations fixed (``target[k]`` for k in ``fixed``): the free
    dancers take the free places by the least total travel; crossings are untangled among free dancers
    by swaps, a crossing with a pinned dancer's path by swinging one of the two round the other
    (:func:`_go_round`); short clearance is fixed by staggers and curves. None when a crossing or
    contact remains."""
    n = len(here)
    free = [k for k in range(n) if k not in set(fixed)]
    assignment = np.arange(n)
    if free:
        rows, cols = linear_sum_assignment(_free_costs(here, target, free, fixed))
        assignment[np.array(free)[rows]] = np.array(free)[cols]
    for _ in range(4 * n):
        pairs = [(int(i), int(j)) for i, j in crossing_pairs(here, target[assignment])]
        if not pairs:
            break
        swappable = [(i, j) for i, j in pairs if i in free and j in free]
        if not swappable:
            break
        i, j = swappable[0]
        assignment[[i, j]] = assignment[[j, i]]
    else:
        return None
    end = target[assignment]
    formation = f.with_positions(target)
    need = stage.min_clearance_m - 1e-9
    window, detour = np.tile([0.0, 1.0], (n, 1)), np.zeros((n, 2))
    fix = "none"
    if len(crossing_pairs(here, end)):
        # Only crossings with a pinned dancer's path are left: its place is fixed, not its path.
        swung = _go_round(here, end, stage, need)
        if swung is None:
            return None
        detour, fix = swung, "curved"
    clearance = min_clearance(here, end, window, detour)
    if clearance < need and fix == "none":
        opt = Option(formation, assignment.copy(), float(np.linalg.norm(end - here, axis=1).sum()), 0)
        repaired = fix_motion(here, opt, stage, need, stagger=True, curve=True, swap=False)
        if repaired is None:
            return None
        window = repaired.window if repaired.window is not None else window
        detour = repaired.detour if repaired.detour is not None else detour
        clearance, fix = min_clearance(here, end, window, detour), repaired.fix
    lengths = path_lengths(here, end, detour)
    return Transition(
        start=here.copy(),
        end=end,
        formation=formation,
        assignment=assignment,
        crossings=0,
        total_distance_m=float(lengths.sum()),
        longest_distance_m=float(lengths.max()) if n else 0.0,
        min_clearance_m=float(clearance),
        fix=fix,
        window=window,
        detour_m=detour,
    )


def _go_round(here: np.ndarray, end: np.ndarray, stage: Stage, need: float) -> np.ndarray | None:
    """Sine-shaped swings (METHOD §3.4's curved paths) that take the paths crossing a pinned dancer's
    round it instead: one at a time, the smallest swing of either dancer of a crossing pair that leaves
    fewer crossing pairs (paths tested as polylines), stays on the stage and keeps ``need`` apart."""
    n = len(here)
    detour = np.zeros((n, 2))
    vs = np.linspace(0.0, 1.0, SWING_SAMPLES)[:, None] * np.ones(n)

    def crossings(d: np.ndarray) -> np.ndarray:
        return polyline_crossing_pairs(np.transpose(path_points(here, end, d, vs), (1, 0, 2)))

    pairs = crossings(detour)
    while len(pairs):
        best: np.ndarray | None = None
        for k, size, side in ((k, m, s) for m in SWINGS_M for k in pairs[0] for s in (1.0, -1.0)):
            way = end[k] - here[k]
            length = float(np.linalg.norm(way))
            if length < 1e-9:
                continue
            trial = detour.copy()
            trial[k] = side * size * np.array([-way[1], way[0]]) / length
            if not stage.contains(path_points(here, end, trial, vs).reshape(-1, 2)):
                continue
            left = crossings(trial)
            if len(left) < len(pairs) and min_clearance(here, end, None, trial) >= need:
                best, pairs = trial, left
                break
        if best is None:
            return None
        detour = best
    return detour


def _free_costs(here: np.ndarray, target: np.ndarray, free: list[int], fixed: list[int]) -> np.ndarray:
    """Eq. (1)'s distances for the free dancers to the free places, with a path that would cross a
    pinned dancer's (fixed) path priced out: the free dancers go round the pinned ones."""
    cost = cdist(here[free], target[free])
    if not fixed:
        return cost
    u, v, k = np.meshgrid(np.arange(len(free)), np.arange(len(free)), np.arange(len(fixed)), indexing="ij")
    fr, fx = np.array(free), np.array(fixed)
    crosses = crossing_mask(
        here[fr[u.ravel()]], target[fr[v.ravel()]], here[fx[k.ravel()]], target[fx[k.ravel()]]
    ).reshape(u.shape)
    return cost + CROSSING_PRICE_M * crosses.sum(axis=2)


def pinned_change(here: np.ndarray, pin: Pinned, pool: list[Formation], n: int, stage: Stage) -> Transition:
    """The transition from ``here`` into the formation ``pin`` asks for (see the module docstring)."""
    check_places(pin, n, stage)
    cands = shape_candidates(pool, pin.shape, n, stage, pin.ref)
    if not pin.places:
        tr = plan_transition(here, cands, stage)
        if tr.crossings or tr.min_clearance_m < stage.min_clearance_m - 1e-9:
            raise InputError(
                f"{pin.ref}: no {pin.shape} formation at count {pin.start_count} is reachable without "
                "crossing paths or touching; pin another shape or some dancers' places"
            )
        return tr
    best: Transition | None = None
    tried = 0
    if len(pin.places) == n:
        tiers = [[Formation("custom", pin.shape or "custom", np.array([pin.places[k] for k in range(n)]))]]
    else:
        # The pin's own patterns first; when no way into them holds, the same shape family, then any
        # pattern: the pinned places are what the choreographer asked for, the rest is the planner's.
        family = {f.shape for f in cands}
        tiers = [
            cands,
            [f for f in pool if f.shape in family and all(f is not c for c in cands)],
            [f for f in pool if f.shape not in family],
        ]
    for tier in tiers:
        bases = [
            g
            for f in tier
            for g in ([f] if "lr_symmetric" in f.families or f.name == "custom" else [f, f.mirrored()])
        ]
        targets = _targets(bases, pin, n, stage)
        for f, target in targets:
            tried += 1
            got = pinned_transition(here, target, sorted(pin.places), f, stage)
            if got is not None and (best is None or got.total_distance_m < best.total_distance_m - 1e-9):
                best = got
        if best is not None:
            break
    if best is None:
        why = (
            f"every pattern's other places are within {ROOM_M:g} m of a pinned dancer"
            if not tried
            else "every way there crosses a pinned dancer's path or touches"
        )
        raise InputError(
            f"{pin.ref}: the formation at count {pin.start_count} cannot hold: {why}; pin more or "
            "fewer dancers, or another shape"
        )
    return best


def _targets(bases: list[Formation], pin: Pinned, n: int, stage: Stage) -> list[tuple[Formation, np.ndarray]]:
    """The bases with the pinned places put in (those that leave room), featured ones preferred behind."""
    targets = [(f, t) for f in bases if (t := merged_places(f, pin.places, stage)) is not None]
    if pin.featured_until is not None:
        # The accompanying dancers stand behind the featured ones when a pattern allows it.
        front = min(z for _x, z in pin.places.values())
        free = [k for k in range(n) if k not in pin.places]
        behind = [(f, t) for f, t in targets if float(t[free, 1].max()) < front - ROOM_M / 2]
        targets = behind or targets
    return targets


def opening_formation(pin: Pinned, pool: list[Formation], n: int, stage: Stage) -> Formation:
    """The opening formation (count 0) a pin asks for; dancer 1 on the audience's left among the free."""
    check_places(pin, n, stage)
    cands = shape_candidates(pool, pin.shape, n, stage, pin.ref)
    if len(pin.places) == n:
        return Formation("custom", pin.shape or "custom", np.array([pin.places[k] for k in range(n)]))
    for f in (g for c in cands for g in (c, c.mirrored())):
        target = merged_places(f, pin.places, stage)
        if target is None:
            continue
        free = [k for k in range(n) if k not in pin.places]
        order = alloc.stage_order(target[free])
        target[free] = target[free][order]
        return f.with_positions(target)
    raise InputError(
        f"{pin.ref}: the opening formation cannot hold: every pattern's other places are within "
        f"{ROOM_M:g} m of a pinned dancer; pin more or fewer dancers, or another shape"
    )
