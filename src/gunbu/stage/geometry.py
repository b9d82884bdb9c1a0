"""Segment crossings and minimum distances between dancers moving along paths.

Crossings (METHOD §3.4: "transitions in which dancers' paths cross are not considered") are counted
between the floor paths as sets of points.  Two touching cases are not crossings: a *handover*, where
one dancer arrives exactly where another has just left, and a *train*, where dancers file along the
same line in the same direction keeping their order (both are how dancers travel along a row).
"""

from __future__ import annotations

import numpy as np

ORIENT_EPS = 1e-9  # m², below this three points count as collinear
POINT_EPS = 1e-7  # m, below this two points count as the same


def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    value: np.ndarray = (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (
        b[..., 0] - o[..., 0]
    )
    return value


def _on_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> bool:
    if abs(float(_cross(a, b, p))) > ORIENT_EPS * max(1.0, float(np.linalg.norm(b - a))):
        return False
    lo = np.minimum(a, b) - POINT_EPS
    hi = np.maximum(a, b) + POINT_EPS
    return bool(np.all(p >= lo) and np.all(p <= hi))


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.linalg.norm(a - b) <= POINT_EPS)


def _degenerate_cross(
    p1: np.ndarray,
    p2: np.ndarray,
    q1: np.ndarray,
    q2: np.ndarray,
    p1_start: bool,
    p2_end: bool,
    q1_start: bool,
    q2_end: bool,
) -> bool:
    """Exact test for touching / collinear segment pairs; a handover point is not a crossing."""
    points = []
    if _on_segment(q1, p1, p2):
        points.append(q1)
    if _on_segment(q2, p1, p2):
        points.append(q2)
    if _on_segment(p1, q1, q2):
        points.append(p1)
    if _on_segment(p2, q1, q2):
        points.append(p2)
    if not points:
        return False
    pts = np.array(points)
    spread = float(np.max(np.linalg.norm(pts - pts[0], axis=1)))
    if spread > POINT_EPS:
        return _collinear_overlap_crosses(p1, p2, q1, q2)
    x = pts[0]
    handover = (p2_end and q1_start and _same(x, p2) and _same(x, q1)) or (
        q2_end and p1_start and _same(x, q2) and _same(x, p1)
    )
    return not handover


def _collinear_overlap_crosses(p1: np.ndarray, p2: np.ndarray, q1: np.ndarray, q2: np.ndarray) -> bool:
    """Two paths along the same line: a *train* (same direction, order kept, like dancers filing
    along a row) is not a crossing; head-on, overtaking, or walking through a dancer who stands is."""
    dp, dq = p2 - p1, q2 - q1
    lp, lq = float(np.linalg.norm(dp)), float(np.linalg.norm(dq))
    if lp <= POINT_EPS or lq <= POINT_EPS or float(dp @ dq) <= 0:
        return True
    t = dp / lp
    before_start = float(t @ (q1 - p1))
    before_end = float(t @ (q2 - p2))
    return not (
        abs(before_start) > POINT_EPS
        and abs(before_end) > POINT_EPS
        and (before_start > 0) == (before_end > 0)
    )


def crossing_mask(
    p1: np.ndarray,
    p2: np.ndarray,
    q1: np.ndarray,
    q2: np.ndarray,
    p1_start: np.ndarray | None = None,
    p2_end: np.ndarray | None = None,
    q1_start: np.ndarray | None = None,
    q2_end: np.ndarray | None = None,
) -> np.ndarray:
    """Whether segment p1→p2 crosses q1→q2, for arrays of segment pairs (P, 2) each.

    The ``*_start`` / ``*_end`` flags say which segment ends are a path's start or end (all True for
    straight paths); only those may form a handover.
    """
    n = len(p1)
    ones = np.ones(n, dtype=bool)
    p1_start = ones if p1_start is None else p1_start
    p2_end = ones if p2_end is None else p2_end
    q1_start = ones if q1_start is None else q1_start
    q2_end = ones if q2_end is None else q2_end
    out = np.zeros(n, dtype=bool)
    lo_p, hi_p = np.minimum(p1, p2), np.maximum(p1, p2)
    lo_q, hi_q = np.minimum(q1, q2), np.maximum(q1, q2)
    boxes = np.all(lo_p <= hi_q + POINT_EPS, axis=1) & np.all(lo_q <= hi_p + POINT_EPS, axis=1)
    idx = np.nonzero(boxes)[0]
    if len(idx) == 0:
        return out
    a1, a2, b1, b2 = p1[idx], p2[idx], q1[idx], q2[idx]
    o1, o2 = _cross(a1, a2, b1), _cross(a1, a2, b2)
    o3, o4 = _cross(b1, b2, a1), _cross(b1, b2, a2)
    proper = (o1 * o2 < 0) & (o3 * o4 < 0)
    small = (
        (np.abs(o1) <= ORIENT_EPS)
        | (np.abs(o2) <= ORIENT_EPS)
        | (np.abs(o3) <= ORIENT_EPS)
        | (np.abs(o4) <= ORIENT_EPS)
    )
    out[idx[proper & ~small]] = True
    for k in np.nonzero(small)[0]:
        i = idx[k]
        out[i] = _degenerate_cross(p1[i], p2[i], q1[i], q2[i], p1_start[i], p2_end[i], q1_start[i], q2_end[i])
    return out


def crossing_pairs(start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Pairs (K, 2) of dancers whose straight paths start→end cross."""
    n = len(start)
    if n < 2:
        return np.zeros((0, 2), dtype=int)
    i, j = np.triu_indices(n, 1)
    mask = crossing_mask(start[i], end[i], start[j], end[j])
    return np.column_stack([i[mask], j[mask]])


def polyline_crossing_pairs(paths: np.ndarray, dancers: np.ndarray | None = None) -> np.ndarray:
    """Pairs of dancers whose polyline paths (N, K, 2) cross; only pairs involving ``dancers`` if given."""
    n, k, _ = paths.shape
    if n < 2:
        return np.zeros((0, 2), dtype=int)
    if dancers is None:
        i, j = np.triu_indices(n, 1)
    else:
        sel = np.unique(np.asarray(dancers, dtype=int))
        grid_ii, grid_jj = np.meshgrid(sel, np.arange(n), indexing="ij")
        ii, jj = grid_ii.ravel(), grid_jj.ravel()
        keep = ii != jj
        a, b = np.minimum(ii[keep], jj[keep]), np.maximum(ii[keep], jj[keep])
        pairs = np.unique(np.column_stack([a, b]), axis=0)
        i, j = pairs[:, 0], pairs[:, 1]
    # quick reject on the paths' bounding boxes
    lo, hi = paths.min(axis=1), paths.max(axis=1)
    near = np.all(lo[i] <= hi[j] + POINT_EPS, axis=1) & np.all(lo[j] <= hi[i] + POINT_EPS, axis=1)
    i, j = i[near], j[near]
    if len(i) == 0:
        return np.zeros((0, 2), dtype=int)
    s = k - 1
    grid_si, grid_sj = np.meshgrid(np.arange(s), np.arange(s), indexing="ij")
    si, sj = grid_si.ravel(), grid_sj.ravel()
    pi = np.repeat(i, len(si))
    pj = np.repeat(j, len(si))
    ti = np.tile(si, len(i))
    tj = np.tile(sj, len(i))
    hit = crossing_mask(
        paths[pi, ti],
        paths[pi, ti + 1],
        paths[pj, tj],
        paths[pj, tj + 1],
        ti == 0,
        ti == s - 1,
        tj == 0,
        tj == s - 1,
    )
    pairs = np.unique(np.column_stack([pi[hit], pj[hit]]), axis=0)
    return pairs.reshape(-1, 2)


def piecewise_min_distance(a0: np.ndarray, a1: np.ndarray) -> np.ndarray:
    """Minimum of |a0 + t (a1 − a0)| over t ∈ [0, 1], elementwise over the leading axes (…, 2)."""
    d = a1 - a0
    dd = np.einsum("...i,...i->...", d, d)
    t = np.where(dd > 1e-18, -np.einsum("...i,...i->...", a0, d) / np.maximum(dd, 1e-18), 0.0)
    t = np.clip(t, 0.0, 1.0)
    closest = a0 + t[..., None] * d
    value: np.ndarray = np.linalg.norm(closest, axis=-1)
    return value


def path_crossing_pairs(
    paths: list[np.ndarray], depart: np.ndarray | None = None, arrive: np.ndarray | None = None
) -> np.ndarray:
    """Pairs (K, 2), i < j, of dancers whose floor paths of one transition cross: **the** crossing rule
    of the planner and of the measures (docs/STAGE.md "What counts as a crossing").

    ``paths[k]`` is the polyline (K_k, 2) dancer k walks (waits left out), ``depart[k]`` / ``arrive[k]``
    when it leaves its start and reaches its end, as a share of the transition (default 0 and 1). Two
    paths cross when they meet anywhere (a proper crossing, a touch, a path through a standing dancer,
    a head-on or overtaking overlap), except a **handover** — one arrives on the very spot where the
    other's path starts, after the other has left it — and a **train** (:func:`crossing_mask`). A dancer
    who stays is on its spot the whole time, so arriving on it or leaving from it is never a handover.
    """
    n = len(paths)
    if n < 2:
        return np.zeros((0, 2), dtype=int)
    lines = [np.asarray(p, dtype=float).reshape(-1, 2) for p in paths]
    lines = [np.vstack([p, p]) if len(p) == 1 else p for p in lines]
    dep = np.zeros(n) if depart is None else np.asarray(depart, dtype=float).copy()
    arr = np.ones(n) if arrive is None else np.asarray(arrive, dtype=float).copy()
    still = np.array([float(np.abs(p - p[0]).max()) <= POINT_EPS for p in lines])
    dep[still], arr[still] = 1.0, 0.0
    lo = np.array([p.min(axis=0) for p in lines])
    hi = np.array([p.max(axis=0) for p in lines])
    i, j = np.triu_indices(n, 1)
    near = np.all(lo[i] <= hi[j] + POINT_EPS, axis=1) & np.all(lo[j] <= hi[i] + POINT_EPS, axis=1)
    parts: list[list[np.ndarray]] = [[] for _ in range(8)]
    owner: list[np.ndarray] = []
    for a, b in zip(i[near], j[near], strict=True):
        s, t = len(lines[a]) - 1, len(lines[b]) - 1
        si, tj = (g.ravel() for g in np.meshgrid(np.arange(s), np.arange(t), indexing="ij"))
        cols = (
            lines[a][si],
            lines[a][si + 1],
            lines[b][tj],
            lines[b][tj + 1],
            si == 0,
            (si == s - 1) & (arr[a] > dep[b]),  # a arrives on b's start only after b has left it
            tj == 0,
            (tj == t - 1) & (arr[b] > dep[a]),
        )
        for part, col in zip(parts, cols, strict=True):
            part.append(col)
        owner.append(np.full(len(si), len(owner)))
    if not owner:
        return np.zeros((0, 2), dtype=int)
    hit = crossing_mask(*(np.concatenate(part) for part in parts))
    pairs = np.column_stack([i[near], j[near]])
    value: np.ndarray = pairs[np.unique(np.concatenate(owner)[hit])].reshape(-1, 2)
    return value


def timed_paths(
    samples: list[np.ndarray], tol_m: float = 1e-3
) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
    """The floor paths and departure / arrival times (shares of the transition) of paths sampled
    evenly in time (show.json ``transitions[].paths``: a dancer who waits shows as repeated points),
    for :func:`path_crossing_pairs`. A path whose samples all lie within ``tol_m`` of its straight line
    (the file's rounding) is that straight line."""
    out, dep, arr = [], [], []
    for p in samples:
        p = np.asarray(p, dtype=float).reshape(-1, 2)
        m = len(p) - 1
        if m < 1:
            out.append(p)
            dep.append(0.0)
            arr.append(1.0)
            continue
        at_start = np.linalg.norm(p - p[0], axis=1) <= tol_m
        at_end = np.linalg.norm(p - p[-1], axis=1) <= tol_m
        a = _run_length(at_start) - 1  # the last sample of the wait at the start
        b = m + 1 - _run_length(at_end[::-1])  # the first sample of the wait at the end
        line = np.vstack([p[0], p[a + 1 : b], p[-1]]) if b > a else p[[0, -1]]
        chord = line[-1] - line[0]
        size = float(np.linalg.norm(chord))
        if size > 0:
            off = np.abs(chord[0] * (line[:, 1] - line[0, 1]) - chord[1] * (line[:, 0] - line[0, 0])) / size
            if float(off.max()) <= tol_m:
                line = line[[0, -1]]
        out.append(line)
        dep.append(a / m)
        arr.append(b / m)
    return out, np.array(dep), np.array(arr)


def _run_length(flags: np.ndarray) -> int:
    """How many leading entries of ``flags`` are True."""
    return int(np.argmin(flags)) if not flags.all() else len(flags)
