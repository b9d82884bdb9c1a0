"""Group measures: crossings, collisions, clearance and travel against the optimum.

- **Path crossings per transition** — METHOD §3.4, eq. (1) demands N_intersect = 0: the number of
  dancer pairs whose floor paths (polylines) cross during one transition, by the one rule the planner
  keeps (docs/STAGE.md "What counts as a crossing": a handover and a train are not crossings).
- **Collision frame rate** — the share of frames in which any two dancers' centres are closer than
  2 × body radius. Learned group-dance models report trajectory-intersection frequencies of
  0.10–0.36 (GCD, Le et al. CVPR 2023; TCDiff, Dai et al. AAAI 2025, as quoted in the issue).
- **Minimum body gap** — the smallest gap between two dancers' bodies over the show,
  min centre distance − 2 × body radius (negative means bodies overlap).
- **Travel against the optimum** — per transition, the total (and longest) distance travelled
  against the minimum-total assignment of the same dancers to the same target positions
  (``scipy.optimize.linear_sum_assignment``). With straight paths a minimum-total Euclidean
  assignment never crosses, so this optimum also meets eq. (1)'s N_intersect = 0.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.spatial.distance import pdist

from gunbu.stage.geometry import path_crossing_pairs, timed_paths


def min_pair_distance_m(positions_m: np.ndarray) -> np.ndarray:
    """Per frame, the smallest distance between two dancers: (F, N, 2) -> (F,). Inf for one dancer."""
    pos = np.asarray(positions_m, dtype=float)
    if pos.ndim != 3 or pos.shape[2] != 2:
        raise ValueError(f"positions must be (F, N, 2), got {pos.shape}")
    n_frames, n = pos.shape[:2]
    if n < 2:
        return np.full(n_frames, np.inf)
    i, j = np.triu_indices(n, k=1)
    out = np.empty(n_frames)
    step = max(1, 2_000_000 // len(i))  # frames per block: keeps memory bounded for 64 dancers
    for s in range(0, n_frames, step):
        block = pos[s : s + step]
        out[s : s + step] = np.linalg.norm(block[:, i] - block[:, j], axis=2).min(axis=1)
    return out


def collision_frame_rate(positions_m: np.ndarray, body_radius_m: float) -> float:
    """Share of frames in which any two dancers are closer than 2 × ``body_radius_m``."""
    d = min_pair_distance_m(positions_m)
    return float(np.mean(d < 2.0 * body_radius_m)) if d.size else 0.0


def min_body_gap_m(positions_m: np.ndarray, body_radius_m: float) -> float:
    """Smallest body-to-body gap over all frames: min centre distance − 2 × body radius."""
    d = min_pair_distance_m(positions_m)
    return float(d.min() - 2.0 * body_radius_m) if d.size else float("inf")


def off_stage_frame_rate(
    positions_m: np.ndarray, width_m: float, depth_m: float, body_radius_m: float
) -> float:
    """Share of frames in which some dancer's body reaches past the stage edge (centre origin)."""
    pos = np.asarray(positions_m, dtype=float)
    if pos.size == 0:
        return 0.0
    out = (np.abs(pos[..., 0]) > width_m / 2 - body_radius_m + 1e-6) | (
        np.abs(pos[..., 1]) > depth_m / 2 - body_radius_m + 1e-6
    )
    return float(np.mean(out.any(axis=1)))


def path_crossings(paths_m: list[np.ndarray] | np.ndarray) -> int:
    """Number of dancer pairs whose paths of one transition cross (METHOD eq. (1) N_intersect), by the
    planner's own rule (:func:`gunbu.stage.geometry.path_crossing_pairs`): paths sampled evenly in time
    (show.json), so a handover (one arrives where another has already left) and a train are told apart
    from a touch by when each dancer leaves and arrives."""
    paths, depart, arrive = timed_paths([np.asarray(p, dtype=float).reshape(-1, 2) for p in paths_m])
    return len(path_crossing_pairs(paths, depart, arrive))


def path_length_m(path_m: np.ndarray) -> float:
    p = np.asarray(path_m, dtype=float).reshape(-1, 2)
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) if len(p) > 1 else 0.0


def travel_against_optimum(
    start_m: np.ndarray, end_m: np.ndarray, paths_m: list[np.ndarray] | None = None
) -> dict[str, float]:
    """Total and longest travel of one transition against the minimum-total assignment.

    ``start_m[k]`` and ``end_m[k]`` are dancer k's places before and after; the travelled distance is
    the path length when ``paths_m`` is given, else the straight distance. The optimum assigns the
    same dancers to the same set of target places with ``linear_sum_assignment`` on straight distances.
    """
    start = np.asarray(start_m, dtype=float).reshape(-1, 2)
    end = np.asarray(end_m, dtype=float).reshape(-1, 2)
    if paths_m is not None:
        dist = np.array([path_length_m(p) for p in paths_m])
    else:
        dist = np.linalg.norm(end - start, axis=1)
    cost = np.linalg.norm(start[:, None] - end[None], axis=2)
    rows, cols = linear_sum_assignment(cost)
    opt = cost[rows, cols]
    return {
        "total_m": float(dist.sum()),
        "longest_m": float(dist.max()) if dist.size else 0.0,
        "optimum_total_m": float(opt.sum()),
        "optimum_longest_m": float(opt.max()) if opt.size else 0.0,
    }


def formation_spacing_m(positions_m: np.ndarray) -> float:
    """Smallest distance between two places of one formation (N, 2)."""
    p = np.asarray(positions_m, dtype=float).reshape(-1, 2)
    return float(pdist(p).min()) if len(p) > 1 else float("inf")
