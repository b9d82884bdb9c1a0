"""Clearance repairs of a transition: dancers are bodies, so no two may come closer than two body radii.

When eq. (1)'s crossing-free assignment brings two dancers too close during the simultaneous move,
:func:`fix_motion` repairs the closest pairs one at a time — swapping destinations where that costs
almost no travel, a short stagger of start or arrival, a curved swing away from the other dancer —
and :func:`fix_reshaped` tries the formation shifted or scaled. Numbers: data/stage/transition.toml.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from gunbu.stage.assignment import Option, assign, uncross
from gunbu.stage.model import Formation, Stage
from gunbu.stage.params import TRANSITION
from gunbu.stage.paths import (
    candidate_pairs,
    crosses_any,
    min_clearance,
    pair_closest,
    pair_min_distances,
    pairs_with,
    path_points,
)

P = TRANSITION.repair


@dataclass(frozen=True)
class Repaired:
    """A repaired option: its fix (FIXES), the dancers' windows and swings, a note on combined fixes."""

    option: Option
    fix: str
    window: np.ndarray | None = None
    detour: np.ndarray | None = None
    note: str = ""


def fix_reshaped(cur: np.ndarray, best: Option, stage: Stage, need: float) -> Repaired | None:
    """Shifted or scaled copies of the best formation, by the same eq. (1) measure."""
    f = best.formation
    tries: list[tuple[str, Formation]] = []
    for s in P.shifts_m:
        for ang in np.arange(8) * (np.pi / 4):
            g = f.shifted(round(s * math.cos(ang), 6), round(s * math.sin(ang), 6))
            if stage.contains(g.positions):
                tries.append(("shifted", g))
    for factor in P.scales:
        g = f.scaled(factor)
        if stage.contains(g.positions) and g.min_spacing_m() >= stage.min_spacing_m - 1e-9:
            tries.append(("scaled", g))
    found: list[tuple[float, int, str, Option]] = []
    for k, (kind, g) in enumerate(tries):
        opt = assign(cur, g, k)
        if uncross(cur, opt, 4 * len(cur)):
            continue
        if min_clearance(cur, g.positions[opt.assignment]) >= need:
            found.append((opt.total_m, k, kind, opt))
    if not found:
        return None
    found.sort(key=lambda t: (round(t[0], 9), t[1]))
    _, _, kind, opt = found[0]
    return Repaired(opt, kind)


def _shortfall(d: np.ndarray, target: float) -> float:
    return float(np.sum(np.maximum(0.0, target - d)))


def _touching_cluster(a: int, i: np.ndarray, j: np.ndarray, limit: int) -> np.ndarray:
    """Dancers linked to ``a`` through touching pairs (breadth first, at most ``limit``)."""
    members = [a]
    seen = {a}
    q = 0
    while q < len(members) and len(members) < limit:
        k = members[q]
        q += 1
        for other in np.concatenate([j[i == k], i[j == k]]):
            o = int(other)
            if o not in seen and len(members) < limit:
                seen.add(o)
                members.append(o)
    return np.array(sorted(members))


def fix_motion(
    cur: np.ndarray, best: Option, stage: Stage, need: float, stagger: bool, curve: bool, swap: bool = True
) -> Repaired | None:
    """Greedy local repair of the closest pairs: swaps, short staggers and/or curved swings.

    Each step takes the closest pair and tries: swapping the two dancers' destinations (when that
    costs almost no extra travel, so eq. (1) stays nearly optimal: near-ties between a train and an
    overtake are common on rows); one of the two starting a little later or arriving a little
    earlier; one of the two swinging a little further away from the other at their closest moment (a
    dancer standing still then steps aside and back).  The step that most reduces the total shortfall
    of clearance is kept; nothing that would cross another path or leave the stage is.
    """
    return _MotionRepair(cur, best, stage, need, stagger, curve, swap).run()


# A trial: (kind, …): ("swap", new ends, extra travel, members, their new slots) or
# (stagger | curved, windows, swings, pair indices involved, their distances, their vectors).
_Trial = tuple[Any, ...]


class _MotionRepair:
    """The state of one :func:`fix_motion`: destinations, windows, swings and the pairs' distances."""

    def __init__(
        self, cur: np.ndarray, best: Option, stage: Stage, need: float, stagger: bool, curve: bool, swap: bool
    ) -> None:
        n = len(cur)
        self.cur, self.best, self.stage, self.n = cur, best, stage, n
        self.stagger, self.curve, self.swap = stagger, curve, swap
        self.targets = best.formation.positions
        self.assign = best.assignment.copy()
        self.end = self.targets[self.assign]
        self.window = np.tile([0.0, 1.0], (n, 1))
        self.detour = np.zeros((n, 2))
        margin = 0.01 if curve else 0.0  # curved clearance is sampled; keep a little in hand
        self.target = need + margin
        self.reach = need + 0.6 + (P.max_bulge_m if curve else 0.0)
        self.swap_budget = P.swap_budget_m + P.swap_budget_share * best.total_m
        self.swap_used = 0.0
        self.used = {"swap": False, "stagger": False, "curved": False}
        self.vs = np.linspace(0, 1, P.curve_samples)[:, None] * np.ones(n)
        self.everyone = np.arange(n)
        i, j = candidate_pairs(cur, self.end, self.detour, self.reach)
        self.d, self.rel = pair_closest(cur, self.end, self.window, self.detour, i, j)
        self.i_all, self.j_all = i, j

    def run(self) -> Repaired | None:
        steps = 8 * self.n if self.n <= TRANSITION.search.max_dancers_for_shifts else 2 * self.n
        for _ in range(steps):
            d = self.d
            if len(d) == 0 or d.min() >= self.target:
                return self.result()
            worst = int(np.argmin(d))
            a, b = int(self.i_all[worst]), int(self.j_all[worst])
            away = self.rel[worst] / max(float(np.linalg.norm(self.rel[worst])), 1e-9)  # from b toward a
            trial: _Trial | None = None
            score = _shortfall(d, self.target)
            if self.swap:
                trial, score = self.swap_trial(a, b, trial, score)
            trial, score = self.step_trials(a, b, away, trial, score)
            if trial is None:
                return None
            self.apply(trial)
        return None

    def result(self) -> Repaired:
        used = self.used
        fix = "curved" if used["curved"] else "stagger" if used["stagger"] else "swap"
        kinds = [k for k, v in used.items() if v]
        note = " + ".join(kinds) if len(kinds) > 1 else ""
        total = float(np.linalg.norm(self.end - self.cur, axis=1).sum())
        opt = Option(self.best.formation, self.assign, total, self.best.order)
        return Repaired(opt, fix, self.window, self.detour, note)

    def swap_trial(
        self, a: int, b: int, trial: _Trial | None, best_score: float
    ) -> tuple[_Trial | None, float]:
        """Re-assign destinations: swap the pair, or re-sort the touching cluster around it by squared
        distance (CAPT, Turpin et al. 2014: in-step straight moves between positions ≥ 2√2 r apart
        never touch), when that costs little extra travel."""
        cur, end, d, n = self.cur, self.end, self.d, self.n
        touching = d < self.target
        cluster = _touching_cluster(a, self.i_all[touching], self.j_all[touching], P.max_cluster)
        tries = [np.array([a, b])]
        if len(cluster) > 2:
            tries.append(cluster)
        for k_try, members in enumerate(tries):
            slots = self.assign[members]
            if k_try == 0:
                perm = np.array([1, 0])
            else:
                from scipy.optimize import linear_sum_assignment  # scipy on first use (issue 16)
                from scipy.spatial.distance import cdist

                _, perm = linear_sum_assignment(cdist(cur[members], self.targets[slots]) ** 2)
            if np.array_equal(perm, np.arange(len(members))):
                continue
            new_end = end.copy()
            new_end[members] = self.targets[slots[perm]]
            extra = float(
                np.linalg.norm(new_end[members] - cur[members], axis=1).sum()
                - np.linalg.norm(end[members] - cur[members], axis=1).sum()
            )
            if self.swap_used + max(extra, 0.0) > self.swap_budget:
                continue
            inside = np.isin(self.everyone, members)
            firsts = np.repeat(members, n)
            seconds = np.tile(self.everyone, len(members))
            keep = (firsts != seconds) & ~(inside[seconds] & (seconds < firsts))
            dk = pair_min_distances(cur, new_end, self.window, self.detour, firsts[keep], seconds[keep])
            untouched = ~(inside[self.i_all] | inside[self.j_all])
            score = _shortfall(d[untouched], self.target) + _shortfall(dk, self.target)
            if score < best_score - 1e-12 and not any(
                crosses_any(cur, new_end, self.detour, int(m), self.vs) for m in members
            ):
                trial, best_score = ("swap", new_end, max(extra, 0.0), members, slots[perm]), score
        return trial, best_score

    def step_trials(
        self, a: int, b: int, away: np.ndarray, trial: _Trial | None, best_score: float
    ) -> tuple[_Trial | None, float]:
        """Staggers and swings of either dancer of the closest pair."""
        cur, end = self.cur, self.end
        for k, sign in ((a, 1.0), (b, -1.0)):
            trials: list[tuple[str, np.ndarray, np.ndarray]] = []
            if self.stagger:
                for col, step in ((0, P.stagger_step), (1, -P.stagger_step)):
                    w = self.window.copy()
                    w[k, col] += step
                    if w[k, 0] <= P.max_stagger + 1e-9 and w[k, 1] >= 1 - P.max_stagger - 1e-9:
                        trials.append(("stagger", w, self.detour))
            if self.curve:
                dt = self.detour.copy()
                dt[k] += sign * P.bulge_step_m * away
                if np.linalg.norm(dt[k]) <= P.max_bulge_m + 1e-9:
                    path_k = path_points(cur[k : k + 1], end[k : k + 1], dt[k : k + 1], self.vs[:, :1])
                    if self.stage.contains(path_k[:, 0]):
                        trials.append(("curved", self.window, dt))
            involved = np.nonzero((self.i_all == k) | (self.j_all == k))[0]
            for kind, w, dt in trials:
                dk, rk = pair_closest(cur, end, w, dt, self.i_all[involved], self.j_all[involved])
                dd = self.d.copy()
                dd[involved] = dk
                score = _shortfall(dd, self.target)
                if score < best_score - 1e-12:
                    if kind == "curved" and crosses_any(cur, end, dt, k, self.vs):
                        continue
                    trial, best_score = (kind, w, dt, involved, dk, rk), score
        return trial, best_score

    def apply(self, trial: _Trial) -> None:
        kind = trial[0]
        self.used[kind] = True
        if kind == "swap":
            _, self.end, extra, members, new_slots = trial
            self.assign[members] = new_slots
            self.swap_used += extra
            # re-pair the re-assigned dancers only (everyone else's paths are unchanged)
            stay = ~(np.isin(self.i_all, members) | np.isin(self.j_all, members))
            mi, mj = pairs_with(self.cur, self.end, self.detour, members, self.reach)
            d_new, rel_new = pair_closest(self.cur, self.end, self.window, self.detour, mi, mj)
            self.i_all = np.concatenate([self.i_all[stay], mi])
            self.j_all = np.concatenate([self.j_all[stay], mj])
            self.d = np.concatenate([self.d[stay], d_new])
            self.rel = np.concatenate([self.rel[stay], rel_new])
        else:
            _, self.window, self.detour, involved, dk, rk = trial
            self.d = self.d.copy()
            self.rel = self.rel.copy()
            self.d[involved], self.rel[involved] = dk, rk
