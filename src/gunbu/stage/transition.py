"""Formation transitions: who goes where (METHOD eq. 1) and how, without touching anyone.

METHOD §3.4: among assignments whose paths do not cross, take the one with the least total travel,

    N_intersect = 0,   Σ_k |P_k^next − P_k^current| → min                              (1)

and every dancer travels in the same time (same move, same number of steps), so the speed of dancer k
is its distance over the frames of the travel.  The Euclidean assignment problem is solved with
scipy's ``linear_sum_assignment``; its optimum never has two paths properly crossing (swapping the
targets of a crossing pair shortens both by the triangle inequality), and collinear or touching
degenerate ties are untangled by swapping (:mod:`~gunbu.stage.assignment`).  Dancers are bodies, so
the minimum centre distance during the simultaneous move (:mod:`~gunbu.stage.paths`) is checked
against two body radii and, when short, fixed (:mod:`~gunbu.stage.repair`). The numbers are in
data/stage/transition.toml.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gunbu.errors import InputError
from gunbu.stage.assignment import Option, assign, uncross, variants
from gunbu.stage.audience import front_centre_place
from gunbu.stage.geometry import path_crossing_pairs
from gunbu.stage.model import Formation, Stage
from gunbu.stage.params import TRANSITION
from gunbu.stage.paths import min_clearance, path_lengths, path_points, path_progress
from gunbu.stage.repair import Repaired, fix_motion, fix_reshaped

FIXES = ("none", "candidate", "swap", "scaled", "shifted", "curved", "stagger")
SEARCH = TRANSITION.search


@dataclass(frozen=True, eq=False)
class Transition:
    """Dancer k walks from ``start[k]`` to ``end[k]`` while the progress u runs 0 → 1.

    ``window[k] = (a, b)``: dancer k moves during a ≤ u ≤ b (a short stagger; (0, 1) for everyone
    otherwise).  ``detour_m[k]``: the [dx, dz] a curved path swings out by at mid-path (0 for a
    straight path); the swing follows sin(π v) so the path leaves and arrives on the straight line.
    """

    start: np.ndarray
    end: np.ndarray
    formation: Formation
    assignment: np.ndarray
    crossings: int
    total_distance_m: float
    longest_distance_m: float
    min_clearance_m: float
    fix: str = "none"
    window: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    detour_m: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    note: str = ""

    @property
    def n(self) -> int:
        return len(self.start)

    @property
    def distances_m(self) -> np.ndarray:
        """Path length per dancer (curved paths measured along the curve)."""
        return path_lengths(self.start, self.end, self.detour_m)

    def crossing_pairs(self) -> np.ndarray:
        """Pairs of dancers whose paths cross by the one rule of planner and measures
        (:func:`~gunbu.stage.geometry.path_crossing_pairs`; curved paths as fine polylines)."""
        return transition_crossings(self.start, self.end, self.window, self.detour_m)

    def speeds_m_per_frame(self, n_frames: int) -> np.ndarray:
        """METHOD §3.4: speed = distance / frames (over each dancer's own moving window)."""
        frames = max(int(n_frames), 1) * (self.window[:, 1] - self.window[:, 0])
        value: np.ndarray = self.distances_m / np.maximum(frames, 1e-9)
        return value

    def progress(self, u: float | np.ndarray) -> np.ndarray:
        """Each dancer's own progress along its path, (N,) or (M, N)."""
        return path_progress(np.asarray(u, dtype=float), self.window)

    def position(self, u: float | np.ndarray) -> np.ndarray:
        """Where everyone is at progress ``u`` ∈ [0, 1]: (N, 2), or (M, N, 2) for an array of u."""
        v = path_progress(np.asarray(u, dtype=float), self.window)
        return path_points(self.start, self.end, self.detour_m, v)

    def facing(self, u: float | np.ndarray) -> np.ndarray:
        """Yaw (radians about +y, 0 = facing the audience, +π/2 = facing +x) at progress ``u``.

        Dancers keep their faces to the audience and turn toward the line of travel as they go, most
        at mid-path and more for longer paths; travelling upstage they back up facing front.
        """
        v = path_progress(np.asarray(u, dtype=float), self.window)
        eps = 1e-4
        before = path_points(self.start, self.end, self.detour_m, np.clip(v - eps, 0, 1))
        after = path_points(self.start, self.end, self.detour_m, np.clip(v + eps, 0, 1))
        d = after - before
        dx, dz = d[..., 0], d[..., 1]
        flip = dz < 0  # face the audience-side end of the travel line
        target = np.arctan2(np.where(flip, -dx, dx), np.where(flip, -dz, dz))
        target = np.where(np.hypot(dx, dz) > 1e-12, target, 0.0)
        weight = np.sin(np.pi * v) * np.minimum(1.0, self.distances_m / 2.0)
        return weight * target

    def to_dict(self) -> dict[str, Any]:
        return {
            "crossings": self.crossings,
            "total_distance_m": self.total_distance_m,
            "longest_distance_m": self.longest_distance_m,
            "min_clearance_m": self.min_clearance_m,
            "fix": self.fix,
            "formation": self.formation.name,
        }


def transition_crossings(
    start: np.ndarray, end: np.ndarray, window: np.ndarray, detour: np.ndarray
) -> np.ndarray:
    """:func:`~gunbu.stage.geometry.path_crossing_pairs` of straight (and sine-curved) paths walked
    during each dancer's window."""
    n = len(start)
    window = np.tile([0.0, 1.0], (n, 1)) if len(window) != n else window
    v = np.linspace(0.0, 1.0, TRANSITION.repair.curve_samples)[:, None]
    lines = [
        path_points(start[k : k + 1], end[k : k + 1], detour[k : k + 1], v)[:, 0]
        if len(detour) == n and np.any(detour[k] != 0.0)
        else np.vstack([start[k], end[k]])
        for k in range(n)
    ]
    return path_crossing_pairs(lines, window[:, 0], window[:, 1])


def _build(
    current: np.ndarray,
    opt: Option,
    fix: str,
    window: np.ndarray | None = None,
    detour: np.ndarray | None = None,
    note: str = "",
    clearance: float | None = None,
) -> Transition:
    n = len(current)
    end = opt.formation.positions[opt.assignment].copy()
    window = np.tile([0.0, 1.0], (n, 1)) if window is None else window
    detour = np.zeros((n, 2)) if detour is None else detour
    lengths = path_lengths(current, end, detour)
    return Transition(
        start=current.copy(),
        end=end,
        formation=opt.formation,
        assignment=opt.assignment.copy(),
        crossings=len(transition_crossings(current, end, window, detour)),
        total_distance_m=float(lengths.sum()),
        longest_distance_m=float(lengths.max()) if n else 0.0,
        min_clearance_m=min_clearance(current, end, window, detour) if clearance is None else clearance,
        fix=fix,
        window=window,
        detour_m=detour,
        note=note,
    )


def _validate(current: np.ndarray, candidates: list[Formation], stage: Stage) -> np.ndarray:
    cur = np.asarray(current, dtype=float)
    if cur.ndim != 2 or cur.shape[1] != 2 or len(cur) == 0:
        raise InputError(f"current positions must be an (N, 2) array of [x, z], got shape {cur.shape}")
    if not np.all(np.isfinite(cur)):
        raise InputError("current positions contain a non-finite value; give finite [x, z] metres")
    if not candidates:
        raise InputError("plan_transition needs at least one candidate formation")
    for f in candidates:
        if f.n != len(cur):
            raise InputError(
                f"formation {f.name!r} has {f.n} positions for {len(cur)} dancers; "
                f"give candidates for {len(cur)} dancers"
            )
    return cur


def plan_transition(
    current: np.ndarray,
    candidates: list[Formation],
    stage: Stage | None = None,
    shift_m: float = SEARCH.shift_m,
) -> Transition:
    """METHOD eq. (1) over the candidates (with mirrors and small shifts), then clearance fixes."""
    stage = stage or Stage()
    cur = _validate(current, candidates, stage)
    n = len(cur)
    need = stage.min_clearance_m - 1e-9
    # Each variant costs one assignment (~0.1 s at 500 dancers): crowds search mirrors only.
    shift = shift_m if n <= SEARCH.max_dancers_for_shifts else 0.0
    options = [assign(cur, f, k) for k, f in enumerate(variants(candidates, stage, shift))]
    options.sort(key=lambda o: (round(o.total_m, 9), o.order))

    free: list[Option] = []  # crossing-free options within the travel tolerance, best first
    fallback: tuple[Option, int] | None = None
    for opt in options:
        if free and opt.total_m > SEARCH.travel_tolerance * free[0].total_m + 0.5:
            break
        left = uncross(cur, opt, max_swaps=4 * n)
        if left:
            if fallback is None or left < fallback[1]:
                fallback = (opt, left)
            continue
        free.append(opt)
        end = opt.formation.positions[opt.assignment]
        clearance = min_clearance(cur, end)
        if clearance >= need:
            return _build(cur, opt, "none" if opt is free[0] else "candidate", clearance=clearance)
    if not free:
        # No crossing-free assignment at all (only possible for pathological inputs): report it.
        assert fallback is not None
        return _build(cur, fallback[0], "none", note="no crossing-free assignment found")

    # Clearance fixes, least intrusive first, each tried on the few best crossing-free options.
    # Timing and path fixes touch only the dancers involved and keep the chosen formation where it
    # is; moving the whole formation (shift, scale) comes after them.
    top = free[: SEARCH.fix_options if n <= SEARCH.max_dancers_for_shifts else 1]
    # A stagger keeps eq. (1)'s optimum exactly, so it goes first; swaps cost a little travel.
    passes: tuple[tuple[bool, bool, bool], ...] = (
        (False, True, False),
        (True, False, False),
        (True, True, False),
        (False, True, True),
        (True, True, True),
    )
    crowd = n > SEARCH.max_dancers_for_shifts
    if n > TRANSITION.repair.small_group:
        # Beyond a small group a failed stagger-only pass costs more than the swap's bit of travel.
        passes = ((True, False, False), (True, True, False), (True, True, True))
    if crowd:  # a crowd gets one combined pass: each extra pass costs seconds at 500 dancers
        passes = passes[-1:]
    for swap, stagger, curve in passes:
        for opt in top:
            fixed = fix_motion(cur, opt, stage, need, stagger, curve, swap)
            if fixed is not None:
                return _repaired(cur, fixed)
    reshaped = None if crowd else fix_reshaped(cur, top[0], stage, need)
    if reshaped is not None:
        return _repaired(cur, reshaped)
    # Any further candidate regardless of travel, before giving up.
    for opt in options if not crowd else []:
        if opt.total_m <= SEARCH.travel_tolerance * free[0].total_m + 0.5:
            continue
        if (
            uncross(cur, opt, 4 * n) == 0
            and min_clearance(cur, opt.formation.positions[opt.assignment]) >= need
        ):
            return _build(cur, opt, "candidate")
    return _build(cur, free[0], "none", note="clearance could not be fixed")


def _repaired(cur: np.ndarray, r: Repaired) -> Transition:
    return _build(cur, r.option, r.fix, window=r.window, detour=r.detour, note=r.note)


def plan_pinned(
    current: np.ndarray, formation: Formation, stage: Stage, dancer: int, at_xz: np.ndarray | None = None
) -> Transition | None:
    """The transition to ``formation`` (or its mirror) with ``dancer`` on its front-centre place (or the
    place at ``at_xz``) and eq. (1) for everybody else, when that keeps every guarantee: no crossing
    paths, clearance (short staggers or swings allowed, never a swap that would take the place away).
    None otherwise."""
    cur = _validate(current, [formation], stage)
    need = stage.min_clearance_m - 1e-9
    best: Transition | None = None
    for k, f in enumerate(variants([formation], stage, 0.0)):
        if at_xz is None:
            place = front_centre_place(f.positions, stage)
        else:
            gap = np.linalg.norm(f.positions - np.asarray(at_xz, dtype=float), axis=1)
            place = int(np.argmin(gap)) if gap.min() < 0.05 else None
        if place is None:
            continue
        opt = assign(cur, f, k, pin=(dancer, place))
        if uncross(cur, opt, 4 * len(cur), keep=dancer):
            continue
        end = f.positions[opt.assignment]
        if min_clearance(cur, end) >= need:
            tr = _build(cur, opt, "none")
        else:
            fixed = fix_motion(cur, opt, stage, need, stagger=True, curve=True, swap=False)
            if fixed is None:
                continue
            tr = _repaired(cur, fixed)
        if best is None or tr.total_distance_m < best.total_distance_m:
            best = tr
    return best
