"""Formation patterns for any number of dancers (the paper's future work, METHOD §5).

Curve shapes (line, V, 八, arc, circle, diagonal, staggered rows) place dancers evenly along the
curve; when they would be closer than the minimum spacing the curve thickens into parallel layers
chosen from a hexagonal lattice.  Region shapes (diamond, triangle, cluster, split groups) fill their
outline on the lattice.  Parameters per shape live in ``data/stage/shapes.json``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from functools import lru_cache
from importlib import resources
from typing import Any

import numpy as np

from gunbu.errors import DataError, InputError
from gunbu.stage.lattice import SYMMETRIC_VARIANTS, all_variants, choose_sites, lattice_sites
from gunbu.stage.model import SHAPES, Formation, Stage

# Where a shape wants its dancers: lower scores are better sites (N, 2) -> (N,).
Score = Callable[[np.ndarray], np.ndarray]
MAX_GENERATED = 4096  # far beyond any stage; a guard against a runaway loop, not a design limit


@lru_cache(maxsize=1)
def shape_params() -> dict[str, dict[str, Any]]:
    text = resources.files("gunbu.data").joinpath("stage/shapes.json").read_text(encoding="utf-8")
    doc = json.loads(text)
    shapes = doc.get("shapes", {})
    missing = [s for s in SHAPES if s not in shapes]
    if missing:
        raise DataError(f"data/stage/shapes.json lacks the shapes {missing}; add an entry for each")
    value: dict[str, dict[str, Any]] = shapes
    return value


# ---------------------------------------------------------------- curve shapes, unit spacing
def _line(n: int, p: dict[str, Any]) -> np.ndarray:
    return np.column_stack([np.arange(n) - (n - 1) / 2, np.zeros(n)])


def _diagonal(n: int, p: dict[str, Any]) -> np.ndarray:
    # upstage-left to downstage-right: x grows with z (z is downstage)
    b = math.radians(p.get("angle_deg", 32))
    t = np.arange(n) - (n - 1) / 2
    return np.column_stack([t * math.cos(b), t * math.sin(b)])


def _v(n: int, p: dict[str, Any], apex_downstage: bool = True) -> np.ndarray:
    # V: apex downstage (nearest the audience), arms opening upstage.  八: the reverse.
    a = math.radians(p.get("arm_angle_deg", 35))
    pts = []
    if n % 2:
        pts.append((0.0, 0.0))
        ks = range(1, (n - 1) // 2 + 1)
        x0 = 0.0
    else:
        ks = range(0, n // 2)
        x0 = 0.5
    for k in ks:
        x = x0 + k * math.cos(a)
        z = -k * math.sin(a)
        pts += [(-x, z), (x, z)]
    out = np.array(pts, dtype=float)
    if not apex_downstage:
        out[:, 1] *= -1
    return out


def _arc(n: int, p: dict[str, Any]) -> np.ndarray:
    # An arc opening toward the audience: the middle dancer furthest upstage, the ends come forward.
    if n == 1:
        return np.zeros((1, 2))
    span = math.radians(p.get("span_deg", 140))
    step = span / (n - 1)
    r = 1.0 / (2 * math.sin(step / 2))
    ang = -span / 2 + step * np.arange(n)
    return np.column_stack([r * np.sin(ang), -r * np.cos(ang)])


def _circle(n: int, p: dict[str, Any]) -> np.ndarray:
    if n == 1:
        return np.zeros((1, 2))
    r = 1.0 / (2 * math.sin(math.pi / n))
    # odd n: one dancer at the front; even n: pairs straddle both axes (lr and fb symmetric)
    offset = 0.0 if n % 2 else math.pi / n
    ang = offset + 2 * math.pi * np.arange(n) / n
    return np.column_stack([r * np.sin(ang), r * np.cos(ang)])


def _staggered(n: int, p: dict[str, Any]) -> np.ndarray:
    # Window rows: the front row stands in the gaps of the back row so everyone is seen.
    if n < 3:
        return _line(n, p)
    back = (n + 1) // 2 if n % 2 else n // 2 + 1
    front = n - back
    gap = p.get("row_gap", 1.2)
    xb = np.arange(back) - (back - 1) / 2
    xf = np.arange(front) - (front - 1) / 2
    return np.vstack(
        [np.column_stack([xb, np.full(back, -gap / 2)]), np.column_stack([xf, np.full(front, gap / 2)])]
    )


def _parallel_lines(n: int, stage: Stage, p: dict[str, Any]) -> np.ndarray | None:
    """A line too long for the stage becomes parallel lines, one behind the other, dancers one
    behind another (a choreographer's 'two lines'); it keeps both mirror symmetries when it can."""
    for rows in range(2, 6):
        per_row = -(-n // rows)
        pts = []
        for r in range(rows):
            k = min(per_row, n - r * per_row)
            x = (np.arange(k) - (k - 1) / 2) * 1.0
            pts.append(np.column_stack([x, np.full(k, (r - (rows - 1) / 2) * float(p.get("row_gap", 1.3)))]))
        fitted = _fit_curve(np.vstack(pts), stage, p)
        if fitted is not None:
            return fitted
    return None


CURVES = {
    "line": _line,
    "diagonal": _diagonal,
    "V": lambda n, p: _v(n, p, True),
    "hachi": lambda n, p: _v(n, p, False),
    "arc": _arc,
    "circle": _circle,
    "staggered": _staggered,
}


def _fit_curve(unit: np.ndarray, stage: Stage, p: dict[str, Any]) -> np.ndarray | None:
    """Scale a unit-spaced curve onto the stage; None when it cannot keep the minimum spacing."""
    pts = unit - (unit.max(axis=0) + unit.min(axis=0)) / 2
    if len(pts) == 1:
        value: np.ndarray | None = pts
        return value
    from scipy.spatial.distance import pdist  # scipy on first use (issue 16)

    dmin = float(pdist(pts).min())
    ext = np.abs(pts).max(axis=0)
    lim = np.array([stage.half_x_m, stage.half_z_m])
    with np.errstate(divide="ignore"):
        s_max = float(np.min(np.where(ext > 1e-12, lim / np.maximum(ext, 1e-12), np.inf)))
    s_min = stage.min_spacing_m / dmin
    if s_min > s_max * (1 + 1e-9):
        return None
    s = min(p.get("preferred_spacing_m", 1.7) / dmin, p.get("fill", 0.95) * s_max)
    s = min(max(s, s_min), s_max)
    value = pts * s
    return value


def _curve_polyline(shape: str, stage: Stage, p: dict[str, Any]) -> np.ndarray:
    """The shape's curve drawn across the stage, for the layered (lattice) version."""
    hx, hz = stage.half_x_m * 0.9, stage.half_z_m * 0.8
    t = np.linspace(-1, 1, 201)
    if shape == "line":
        return np.column_stack([t * hx, 0 * t])
    if shape == "diagonal":
        return np.column_stack([t * hx, t * hz])
    if shape in ("V", "hachi"):
        z = hz - 2 * hz * np.abs(t)
        return np.column_stack([t * hx, z if shape == "V" else -z])
    if shape == "arc":
        ang = t * math.radians(p.get("span_deg", 140)) / 2
        r = min(hx / max(math.sin(abs(ang[0])), 1e-6), 2 * hz)
        return np.column_stack([r * np.sin(ang), -r * np.cos(ang) + r * (1 + math.cos(ang[0])) / 2])
    if shape == "circle":
        ang = math.pi * (t + 1)
        r = 0.75 * min(hx, hz)
        return np.column_stack([r * np.sin(ang), r * np.cos(ang)])
    # staggered: two rows
    return np.vstack(
        [
            np.column_stack([t * hx, np.full_like(t, -0.35 * hz)]),
            np.column_stack([t * hx, np.full_like(t, 0.35 * hz)]),
        ]
    )


def _polyline_score(curve: np.ndarray) -> Score:
    def score(sites: np.ndarray) -> np.ndarray:
        d = np.linalg.norm(sites[:, None, :] - curve[None, :, :], axis=2).min(axis=1)
        # a little pull toward centre stage keeps the layers compact
        value: np.ndarray = d + 0.02 * np.linalg.norm(sites, axis=1)
        return value

    return score


# ---------------------------------------------------------------- region shapes
def _gauge_score(outline: np.ndarray, stage: Stage, fill: float) -> Score:
    """Score = the polygon gauge: ≤ 1 inside the outline scaled to ``fill`` of the stage."""
    poly = outline * np.array([stage.half_x_m, stage.half_z_m]) * fill
    centre = poly.mean(axis=0)
    edges = []
    for i in range(len(poly)):
        a, b = poly[i], poly[(i + 1) % len(poly)]
        normal = np.array([b[1] - a[1], -(b[0] - a[0])])
        if normal @ (a - centre) < 0:
            normal = -normal
        edges.append((normal, float(normal @ (a - centre))))

    def score(sites: np.ndarray) -> np.ndarray:
        rel = sites - centre
        g = np.max(np.stack([rel @ nrm / off for nrm, off in edges]), axis=0)
        value: np.ndarray = g + 1e-3 * np.linalg.norm(rel, axis=1)
        return value

    return score


def _region_score(shape: str, stage: Stage, p: dict[str, Any]) -> Score:
    outline = p["outline"]
    fill = p.get("fill", 0.8)
    hx, hz = stage.half_x_m, stage.half_z_m
    if outline == "disc":
        return lambda s: np.hypot(s[:, 0], s[:, 1] * 1.15)
    if outline in ("two_groups_lr", "two_groups_fb"):
        if outline == "two_groups_lr":
            centres = np.array([[-0.55 * hx, 0.0], [0.55 * hx, 0.0]])
        else:
            centres = np.array([[0.0, -0.5 * hz], [0.0, 0.5 * hz]])
        return lambda s: np.linalg.norm(s[:, None, :] - centres[None], axis=2).min(axis=1)
    return _gauge_score(np.asarray(outline, dtype=float), stage, fill)


def _lattice_choice(
    n: int,
    stage: Stage,
    spacing_m: float,
    score: Score,
    symmetry: list[str],
    allow_asymmetric: bool = True,
    outlier_tol: float = np.inf,
) -> np.ndarray | None:
    """Best n sites over the lattice variants, keeping as much of ``symmetry`` as the count allows."""
    wants = [("lr" in symmetry, "fb" in symmetry), ("lr" in symmetry, False), (False, False)]
    tried: set[tuple[bool, bool]] = set()
    for lr, fb in wants:
        if (lr, fb) in tried:
            continue
        tried.add((lr, fb))
        best, best_cost = None, math.inf
        variants = (
            [
                (f"sym{rp}/{cp}", lattice_sites(stage.half_x_m, stage.half_z_m, spacing_m, rp, cp))
                for rp, cp in SYMMETRIC_VARIANTS
            ]
            if (lr or fb)
            else all_variants(stage.half_x_m, stage.half_z_m, spacing_m)
        )
        for _, sites in variants:
            chosen = choose_sites(sites, n, score, lr, fb, outlier_tol)
            if chosen is None:
                continue
            cost = float(np.sum(score(chosen)))
            if cost < best_cost - 1e-9:
                best, best_cost = chosen, cost
        if best is not None:
            return best
        if not allow_asymmetric:
            return None
    return None


def _region(n: int, shape: str, stage: Stage, p: dict[str, Any]) -> np.ndarray | None:
    score = _region_score(shape, stage, p)
    sym = p.get("symmetry", [])
    if shape == "cluster":
        sp = stage.min_spacing_m * p.get("spacing_factor", 1.05)
        got = _lattice_choice(n, stage, sp, score, sym)
        return got if got is not None else _lattice_choice(n, stage, stage.min_spacing_m, score, sym)
    # The widest spacing whose lattice still holds n dancers inside the outline.
    sp = max(stage.min_spacing_m, 2.2)
    while sp >= stage.min_spacing_m - 1e-9:
        counts = [
            int(np.sum(score(s) <= 1.0 + 1e-9)) for _, s in all_variants(stage.half_x_m, stage.half_z_m, sp)
        ]
        if max(counts) >= n:
            got = _lattice_choice(n, stage, sp, score, sym)
            if got is not None and np.max(score(got)) <= 1.0 + 1e-6:
                return got
        sp *= 0.95
    return _lattice_choice(n, stage, stage.min_spacing_m, score, sym)


def _spread(n: int, stage: Stage, p: dict[str, Any]) -> np.ndarray | None:
    """Rows × columns over the whole stage, the grid that keeps dancers furthest apart."""
    fx, fz = stage.half_x_m * p.get("fill", 0.85), stage.half_z_m * p.get("fill", 0.85)
    best = None
    for rows in range(1, n + 1):
        cols = math.ceil(n / rows)
        if (rows - 1) * cols >= n:
            continue
        dx = 2 * fx / (cols - 1) if cols > 1 else math.inf
        dz = 2 * fz / (rows - 1) if rows > 1 else math.inf
        spacing = min(dx, dz)
        if best is None or spacing > best[0] + 1e-9:
            best = (spacing, rows, cols)
    assert best is not None
    spacing, rows, cols = best
    if spacing < stage.min_spacing_m - 1e-9:
        return None
    zs = np.linspace(-fz, fz, rows) if rows > 1 else np.zeros(1)
    pts = []
    left = n
    for r in range(rows - 1, -1, -1):  # fill from the front; a partial row stands at the back
        k = min(cols, left)
        if k == cols:
            xs = np.linspace(-fx, fx, k) if k > 1 else np.zeros(1)
        else:  # a partial back row keeps the column spacing, centred (it stands in the gaps when it can)
            xs = (np.arange(k) - (k - 1) / 2) * (2 * fx / (cols - 1))
        pts += [(float(x), float(zs[r])) for x in xs]
        left -= k
        if left == 0:
            break
    return np.array(pts)


def generate(n: int, shape: str, stage: Stage | None = None) -> Formation:
    """A formation of ``n`` dancers in ``shape``, scaled to ``stage`` with its minimum spacing."""
    stage = stage or Stage()
    if not isinstance(n, int | np.integer) or isinstance(n, bool) or n < 1:
        raise InputError(f"the number of dancers must be a whole number ≥ 1, got {n!r}")
    n = int(n)
    if n > MAX_GENERATED:
        raise InputError(f"{n} dancers is more than the generator handles ({MAX_GENERATED})")
    if shape not in SHAPES:
        raise InputError(f"unknown formation shape {shape!r}; choose one of {', '.join(SHAPES)}")
    stage.check_fits(n)
    p = shape_params()[shape]
    pts: np.ndarray | None = None
    kind = p.get("kind")
    if n == 1:
        pts = np.zeros((1, 2))
    elif kind == "curve":
        pts = _fit_curve(CURVES[shape](n, p), stage, p)
        if pts is None and shape == "line":
            pts = _parallel_lines(n, stage, p)
        if pts is None:
            # a curve's layers may lose a symmetry rather than put a stray dancer far off the curve
            pts = _lattice_choice(
                n,
                stage,
                stage.min_spacing_m,
                _polyline_score(_curve_polyline(shape, stage, p)),
                p.get("symmetry", []),
                outlier_tol=0.6 * stage.min_spacing_m,
            )
    elif kind == "grid":
        pts = _spread(n, stage, p)
        if pts is None:

            def spread_score(s: np.ndarray) -> np.ndarray:
                value: np.ndarray = np.maximum(
                    np.abs(s[:, 0]) / stage.half_x_m, np.abs(s[:, 1]) / stage.half_z_m
                )
                return value

            pts = _lattice_choice(n, stage, stage.min_spacing_m, spread_score, p.get("symmetry", []))
    else:
        pts = _region(n, shape, stage, p)
    if pts is None:  # cannot happen below capacity; keep the one-line error promise anyway
        raise InputError(
            f"cannot draw {n} dancers as {shape!r} on this stage; try another shape or a larger --stage"
        )
    pts = _order_slots(np.asarray(pts, dtype=float))
    return Formation(f"{shape}-{n}", shape, pts)


def _order_slots(pts: np.ndarray) -> np.ndarray:
    """Number formation slots the way a sheet reads: upstage to downstage, then left to right."""
    order = np.lexsort((np.round(pts[:, 0], 6), np.round(pts[:, 1], 6)))
    return pts[order]
