"""Formations as the audience sees them: who is hidden, and back rows opened into windows.

Gunbu's (beyond METHOD §3.3): a choreographer checks every formation from the house. Seen from the
front-centre seat (``data/stage/audience.toml``), dancer j is **hidden** when a dancer i nearer the
audience stands within a body width of the line of sight to j, measured at j's depth. Back rows then
stand **in windows**: each back-row dancer in a gap of the rows in front.

:func:`open_windows` moves dancers sideways only (their depth, and so the rows, stay), as little as
possible in the least-squares sense, until nobody is hidden and everybody keeps the minimum spacing:
a small quadratic programme with the left-to-right order of every pair fixed, solved by scipy's SLSQP.
The order of dancers who stand exactly in line is broken outward from the centre line (mirror
pairs move mirror ways), so a symmetric formation stays symmetric wherever its centre line allows.
"""

from __future__ import annotations

import numpy as np

from gunbu.stage.model import Formation, Stage
from gunbu.stage.params import AUDIENCE

VIEW = AUDIENCE.view
WINDOWS = AUDIENCE.windows


def eye_z_m(stage: Stage) -> float:
    """The depth (z) of the front-centre seat's eye, in front of the stage (+z is downstage)."""
    return stage.depth_m / 2 + VIEW.distance_m


def body_width_m(stage: Stage) -> float:
    return VIEW.body_widths * 2 * stage.body_radius_m


def _front_back_pairs(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(i, j) index arrays of every pair where i stands nearer the audience than j."""
    i, j = np.nonzero(z[:, None] > z[None, :] + VIEW.min_depth_gap_m)
    return i, j


def _sight_factor(z: np.ndarray, i: np.ndarray, j: np.ndarray, eye: float) -> np.ndarray:
    """Dancer i's x seen projected back to dancer j's depth is ``factor * x_i`` (eye on x = 0)."""
    factor: np.ndarray = (eye - z[j]) / (eye - z[i])
    return factor


def sight_offsets_m(positions: np.ndarray, stage: Stage) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(i, j, offset): for every pair with i in front of j, how far i stands from j's line of sight,
    measured at j's depth."""
    p = np.asarray(positions, dtype=float).reshape(-1, 2)
    i, j = _front_back_pairs(p[:, 1])
    k = _sight_factor(p[:, 1], i, j, eye_z_m(stage))
    return i, j, np.abs(k * p[i, 0] - p[j, 0])


def hidden_mask(positions: np.ndarray, stage: Stage | None = None) -> np.ndarray:
    """(N,) bool: True for every dancer someone in front hides from the front-centre seat."""
    stage = stage or Stage()
    p = np.asarray(positions, dtype=float).reshape(-1, 2)
    out = np.zeros(len(p), dtype=bool)
    i, j, off = sight_offsets_m(p, stage)
    out[j[off < body_width_m(stage) - 1e-9]] = True
    return out


def hidden_by(positions: np.ndarray, stage: Stage | None = None) -> list[tuple[int, int]]:
    """(front, hidden) pairs, for the explanation of a formation."""
    stage = stage or Stage()
    i, j, off = sight_offsets_m(positions, stage)
    sel = off < body_width_m(stage) - 1e-9
    return sorted(zip(i[sel].tolist(), j[sel].tolist(), strict=True))


def _tie_broken_x(p: np.ndarray) -> np.ndarray:
    """x with dancers in one line of sight told apart: outward from the centre line, further for the
    dancers further upstage; on the centre line the front dancer stays and the others go alternately
    to the audience's right and left."""
    rank = np.argsort(np.argsort(-p[:, 1], kind="stable"), kind="stable").astype(float)
    side = np.sign(np.round(p[:, 0], 9))
    centre = np.flatnonzero(side == 0)
    centre = centre[np.argsort(-p[centre, 1], kind="stable")]
    for m, c in enumerate(centre[1:]):
        side[c] = 1.0 if m % 2 == 0 else -1.0
    out: np.ndarray = p[:, 0] + 1e-4 * side * (1 + rank)
    return out


def open_windows(f: Formation, stage: Stage | None = None) -> Formation | None:
    """``f`` with nobody hidden (sideways moves only, the least in total), or None when the stage is too
    narrow for it. A formation nobody hides in is returned as it is."""
    from scipy.optimize import minimize  # scipy on first use (issue 16)

    stage = stage or Stage()
    p = np.asarray(f.positions, dtype=float)
    if not hidden_mask(p, stage).any():
        return f
    n, z = len(p), p[:, 1]
    w = body_width_m(stage) + WINDOWS.margin_m
    tie = _tie_broken_x(p)
    rows, bounds = [], []
    # Sight lines: sign * (k x_i - x_j) >= w for every front/back pair.
    i, j = _front_back_pairs(z)
    k = _sight_factor(z, i, j, eye_z_m(stage))
    for a, b, kk in zip(i, j, k, strict=True):
        s = 1.0 if kk * tie[a] - tie[b] >= 0 else -1.0
        row = np.zeros(n)
        row[a], row[b] = s * kk, -s
        rows.append(row)
        bounds.append(w)
    # Spacing: dancers of nearly one depth keep the minimum spacing sideways.
    sp = stage.min_spacing_m + WINDOWS.margin_m
    for a in range(n):
        for b in range(a + 1, n):
            dz = abs(z[a] - z[b])
            if dz < sp:
                s = 1.0 if tie[a] >= tie[b] else -1.0
                row = np.zeros(n)
                row[a], row[b] = s, -s
                rows.append(row)
                bounds.append(float(np.sqrt(sp**2 - dz**2)))
    a_mat, lo = np.array(rows), np.array(bounds)
    x0 = p[:, 0]
    res = minimize(
        lambda x: float(((x - x0) ** 2).sum()),
        tie,
        jac=lambda x: 2 * (x - x0),
        method="SLSQP",
        bounds=[(-stage.half_x_m, stage.half_x_m)] * n,
        constraints=[{"type": "ineq", "fun": lambda x: a_mat @ x - lo, "jac": lambda x: a_mat}],
        options={"maxiter": 200, "ftol": 1e-10},
    )
    x = np.clip(np.round(res.x, 4), -stage.half_x_m, stage.half_x_m)
    out = np.column_stack([x, z])
    if hidden_mask(out, stage).any() or Formation(f.name, f.shape, out).min_spacing_m() < stage.min_spacing_m:
        return None
    # The symmetry families are measured again on the new places (a claimed one may be gone).
    fams = frozenset(f.families - {"lr_symmetric", "fb_symmetric"})
    return Formation(f.name, f.shape, out, fams)


# Opened patterns by (name, places, families, stage): every plan of a group size asks for the same ones.
_OPENED: dict[tuple[str, bytes, frozenset[str], Stage], Formation | None] = {}


def seen_whole(n: int) -> bool:
    """Whether a group of ``n`` must have nobody hidden (up to ``[windows] max_dancers``); a crowd
    beyond it stands as drawn (its window solve takes minutes and a crowd hides anyway)."""
    return n <= WINDOWS.max_dancers


def windows_opened(f: Formation, stage: Stage) -> Formation | None:
    """:func:`open_windows` of ``f``, kept (every plan of a group size asks for the same ones); a crowd
    beyond ``[windows] max_dancers`` as drawn (its solve takes minutes and a crowd hides anyway)."""
    if not seen_whole(f.n):
        return f
    key = (f.name, np.asarray(f.positions, dtype=float).tobytes(), f.families, stage)
    if key not in _OPENED:
        _OPENED[key] = open_windows(f, stage)
    return _OPENED[key]


def audience_ready(pool: list[Formation], stage: Stage) -> list[Formation]:
    """The pool with every formation opened into windows (those the stage is too narrow for are
    dropped); crowds beyond ``[windows] max_dancers`` are left as drawn."""
    if not pool or not seen_whole(pool[0].n):
        return pool
    out = [g for g in (windows_opened(f, stage) for f in pool) if g is not None]
    return out or pool


def front_centre_place(positions: np.ndarray, stage: Stage | None = None) -> int | None:
    """The place nearest the audience on the centre line (within a body width of x = 0): the front
    centre a choreographer gives to the featured dancer. None when the formation has no centre place."""
    stage = stage or Stage()
    p = np.asarray(positions, dtype=float).reshape(-1, 2)
    on_centre = np.flatnonzero(np.abs(p[:, 0]) < body_width_m(stage) - 1e-9)
    if len(on_centre) == 0:
        return None
    return int(on_centre[np.argmax(p[on_centre, 1])])


def front_pair_places(positions: np.ndarray, stage: Stage | None = None) -> tuple[int, int] | None:
    """(left, right): the mirror pair standing front centre of a formation without a centre place (an
    even group), the featured duo's places; None when the front row near the centre is no mirror pair."""
    stage = stage or Stage()
    p = np.asarray(positions, dtype=float).reshape(-1, 2)
    near = np.flatnonzero(np.abs(p[:, 0]) <= stage.min_spacing_m * 1.5)
    if len(near) < 2:
        return None
    front = near[p[near, 1] >= p[near, 1].max() - 0.3]
    left = [int(k) for k in front if p[k, 0] < 0]
    right = [int(k) for k in front if p[k, 0] > 0]
    if not left or not right:
        return None
    a = max(left, key=lambda k: (p[k, 0], k))
    b = min(right, key=lambda k: (p[k, 0], k))
    mirror = abs(p[a, 0] + p[b, 0]) < 0.05 and abs(p[a, 1] - p[b, 1]) < 0.05
    return (a, b) if mirror else None


def front_centre_places(positions: np.ndarray, stage: Stage | None = None) -> tuple[int, ...]:
    """Who stands front centre: the centre place (:func:`front_centre_place`) or, in a formation without
    one, the mirror pair either side of the centre line at the front (:func:`front_pair_places`; a
    mirror-symmetric formation of an even group where nobody is hidden never has a centre place: its
    centre line holds an even number of dancers, and one of two there hides the other); () when neither."""
    one = front_centre_place(positions, stage)
    if one is not None:
        return (one,)
    pair = front_pair_places(positions, stage)
    return tuple(pair) if pair is not None else ()
