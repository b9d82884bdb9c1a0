"""Putting moves onto the formation's places (METHOD §3.1 step 3(b), §3.2).

Groups and chains are defined by where the dancers stand, so that they read from the audience:
left half / right half, front row / back row, one soloist at a time, and canon orders that run
left to right, front to back or along the arms of a V. Stage space: +x is the audience's right,
+z is toward the audience (front, downstage).
"""

from __future__ import annotations

import numpy as np

# Dancers closer than this to the centre line belong to neither half (the point of a V, a middle row).
CENTRE_TOL_M = 0.15


def stage_order(positions: np.ndarray) -> list[int]:
    """Dancers left to right, front before back on the same x (how the audience reads a group)."""
    p = np.asarray(positions, dtype=float)
    return sorted(range(len(p)), key=lambda k: (round(float(p[k, 0]), 3), -round(float(p[k, 1]), 3), k))


def halves(positions: np.ndarray, axis: str) -> tuple[list[int], list[int]]:
    """(left, right) for ``axis='lr'`` or (front, back) for ``'fb'``: two disjoint groups.

    Dancers on the centre line (the point of a V, a middle row) belong to neither side and sit the
    turn out, so a split reads as one side answering the other. Returns (everyone, []) when the group
    cannot be split that way.
    """
    p = np.asarray(positions, dtype=float)
    n = len(p)
    if n < 2:
        return list(range(n)), []
    if axis == "lr":
        v = p[:, 0]
        centre = (v.min() + v.max()) / 2
        a = [k for k in range(n) if v[k] < centre - CENTRE_TOL_M]
        b = [k for k in range(n) if v[k] > centre + CENTRE_TOL_M]
    else:
        v = p[:, 1]
        centre = (v.min() + v.max()) / 2
        a = [k for k in range(n) if v[k] > centre + CENTRE_TOL_M]  # front: toward the audience
        b = [k for k in range(n) if v[k] < centre - CENTRE_TOL_M]
    if not a or not b:
        return list(range(n)), []
    return sorted(a), sorted(b)


def can_split(positions: np.ndarray, axis: str) -> bool:
    return bool(halves(positions, axis)[1])


def soloist_order(positions: np.ndarray) -> list[int]:
    """Who takes the accents one at a time: the centre-front dancer first, then outward left/right."""
    p = np.asarray(positions, dtype=float)
    cx = (p[:, 0].min() + p[:, 0].max()) / 2 if len(p) else 0.0
    return sorted(
        range(len(p)), key=lambda k: (round(abs(float(p[k, 0]) - cx), 2), -float(p[k, 1]), float(p[k, 0]), k)
    )


def _has_apex(p: np.ndarray) -> bool:
    """A V or a pyramid: mirror symmetric, one dancer on the centre line standing furthest downstage."""
    on_centre = np.abs(p[:, 0]) <= CENTRE_TOL_M
    if on_centre.sum() != 1 or len(p) < 3:
        return False
    mirrored = p * np.array([-1.0, 1.0])
    d = np.linalg.norm(p[:, None, :] - mirrored[None, :, :], axis=2).min(axis=1)
    return bool(d.max() < 0.05 and p[on_centre, 1][0] >= p[:, 1].max() - 1e-6)


def canon_order(positions: np.ndarray, reverse: bool) -> tuple[list[int], str]:
    """The chain's order and its name (METHOD §3.3(4)): from the apex out along the arms of a V or a
    pyramid, else along the widest direction of the formation."""
    p = np.asarray(positions, dtype=float)
    if len(p) == 0:
        return [], "left to right"
    x_range = float(np.ptp(p[:, 0]))
    z_range = float(np.ptp(p[:, 1]))
    if _has_apex(p):
        # Gunbu: the chain runs out from the point, a mirror pair one after the other (left first).
        order = sorted(range(len(p)), key=lambda k: (round(abs(float(p[k, 0])), 2), float(p[k, 0]), k))
        name = "centre out"
        if reverse:
            return order[::-1], "outside in"
        return order, name
    if x_range >= z_range:
        order = stage_order(p)  # a line, a V or a 八 reads along x: from one arm's end to the other's
        name = "left to right"
    else:
        order = sorted(range(len(p)), key=lambda k: (-round(float(p[k, 1]), 3), round(float(p[k, 0]), 3), k))
        name = "front to back"
    if reverse:
        order = order[::-1]
        name = {"left to right": "right to left", "front to back": "back to front"}[name]
    return order, name


def canon_steps(n_dancers: int, max_steps: int) -> list[int]:
    """Step of the chain for each place in the canon order: one count apart, neighbours share a step
    when there are more dancers than ``max_steps`` (a chain of 64 single counts would not read)."""
    steps = max(1, min(n_dancers, max_steps))
    return [i * steps // max(1, n_dancers) for i in range(n_dancers)]


def canon_delay(tempo_bpm: float, tempo_steps_bpm: tuple[float, ...], delays: tuple[int, ...]) -> int:
    """The counts between a canon's dancers from the tempo (Gunbu's, beyond METHOD §3.3(4)'s one count):
    at a slow tempo one count already reads, at a quick one the chain needs 2 or 4 counts to be seen."""
    k = int(np.searchsorted(np.asarray(tempo_steps_bpm, dtype=float), float(tempo_bpm), side="right"))
    return int(delays[min(k, len(delays) - 1)])
