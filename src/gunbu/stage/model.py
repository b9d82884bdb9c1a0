"""The stage and the formations dancers stand in.

Stage space (DESIGN.md): metres, origin at centre stage, +x to the audience's right, +z toward the
audience (downstage). A formation is one ``[x, z]`` floor position per dancer.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from gunbu.errors import InputError
from gunbu.stage.lattice import max_capacity

SHAPES = (
    "spread",
    "V",
    "hachi",
    "line",
    "lr_symmetric",
    "fb_symmetric",
    "diamond",
    "circle",
    "arc",
    "triangle",
    "staggered",
    "diagonal",
    "cluster",
)
# Tolerance (m) for "the same position" when testing symmetry and handovers.
SAME_POSITION_M = 1e-6


@dataclass(frozen=True)
class Stage:
    """A rectangular stage; dancers' centres stay one body radius inside its edges."""

    width_m: float = 10.0
    depth_m: float = 8.0
    min_spacing_m: float = 1.2
    body_radius_m: float = 0.3

    def __post_init__(self) -> None:
        for name in ("width_m", "depth_m", "min_spacing_m"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise InputError(f"stage {name} must be a positive number of metres, got {value!r}")
        if not (math.isfinite(self.body_radius_m) and self.body_radius_m >= 0):
            raise InputError(f"stage body_radius_m must be zero or positive, got {self.body_radius_m!r}")
        if 2 * self.body_radius_m > self.min_spacing_m:
            raise InputError(
                f"min spacing {self.min_spacing_m} m is less than two body radii "
                f"({2 * self.body_radius_m} m): dancers would overlap standing still; raise the spacing"
            )
        if self.width_m <= 2 * self.body_radius_m or self.depth_m <= 2 * self.body_radius_m:
            raise InputError(
                f"stage {self.width_m}x{self.depth_m} m is too small for a dancer of radius "
                f"{self.body_radius_m} m; give a stage of at least 1x1 m"
            )

    @property
    def half_x_m(self) -> float:
        """Half the usable width: how far from centre a dancer's centre may stand."""
        return self.width_m / 2 - self.body_radius_m

    @property
    def half_z_m(self) -> float:
        return self.depth_m / 2 - self.body_radius_m

    @property
    def min_clearance_m(self) -> float:
        """Two dancers touch when their centres are closer than two body radii."""
        return 2 * self.body_radius_m

    def contains(self, positions: np.ndarray, tol_m: float = 1e-9) -> bool:
        p = np.asarray(positions, dtype=float).reshape(-1, 2)
        return bool(
            np.all(np.abs(p[:, 0]) <= self.half_x_m + tol_m)
            and np.all(np.abs(p[:, 1]) <= self.half_z_m + tol_m)
        )

    def capacity(self, spacing: float | None = None) -> int:
        """How many dancers fit at ``spacing`` (default the minimum spacing), on the densest lattice."""
        return max_capacity(self, self.min_spacing_m if spacing is None else float(spacing))

    def check_fits(self, n: int) -> None:
        """Raise :class:`InputError` saying what would fit when ``n`` dancers do not."""
        cap = self.capacity()
        if n > cap:
            raise InputError(
                f"{n} dancers do not fit a {self.width_m:g}x{self.depth_m:g} m stage at "
                f"{self.min_spacing_m:g} m spacing: at most {cap} fit; use fewer dancers or a larger --stage"
            )


def _is_symmetric(positions: np.ndarray, axis: int) -> bool:
    """True when mirroring the coordinate ``axis`` (0: x, lr; 1: z, fb) maps the set onto itself."""
    if len(positions) == 0:
        return True
    mirrored = positions.copy()
    mirrored[:, axis] *= -1
    from scipy.spatial import cKDTree  # scipy.spatial on first use: a plan's reader needs none

    d, _ = cKDTree(positions).query(mirrored, k=1)
    return bool(np.all(d < 1e-3))


def symmetry_families(positions: np.ndarray) -> set[str]:
    out = set()
    if _is_symmetric(positions, 0):
        out.add("lr_symmetric")
    if _is_symmetric(positions, 1):
        out.add("fb_symmetric")
    return out


def pattern_name(name: str) -> str:
    """The pattern's name as a person reads it: the suffixes of a mirrored, shifted or scaled variant
    (``~mirror``, ``~shift(+0.30,+0.00)`` …) say how it was placed, not which pattern it is."""
    return name.split("~", 1)[0]


@dataclass(frozen=True, eq=False)
class Formation:
    """One floor position ``[x, z]`` per formation slot, with its shape and shape families."""

    name: str
    shape: str
    positions: np.ndarray
    families: frozenset[str] = field(default=frozenset())

    def __post_init__(self) -> None:
        p = np.array(self.positions, dtype=float).reshape(-1, 2)
        if not np.all(np.isfinite(p)):
            raise InputError(f"formation {self.name!r} has a non-finite position")
        p.setflags(write=False)
        object.__setattr__(self, "positions", p)
        # METHOD §3.3 reads families; the shape itself and measured symmetries always belong.
        fams = set(self.families) | {self.shape} | symmetry_families(p)
        object.__setattr__(self, "families", frozenset(fams))

    @property
    def n(self) -> int:
        return len(self.positions)

    @property
    def pattern(self) -> str:
        """The library pattern this formation comes from (:func:`pattern_name`)."""
        return pattern_name(self.name)

    def with_positions(self, positions: np.ndarray) -> Formation:
        """The same formation with ``positions[k]`` as place k (e.g. dancer k's place after eq. (1))."""
        return dataclasses.replace(self, positions=np.asarray(positions, dtype=float))

    def mirrored(self) -> Formation:
        """Left–right mirror (x → −x); a V stays a V."""
        p = self.positions.copy()
        p[:, 0] *= -1
        return Formation(self.name + "~mirror", self.shape, p, self.families)

    def shifted(self, dx: float, dz: float) -> Formation:
        p = self.positions + np.array([dx, dz])
        fams = {f for f in self.families if f not in ("lr_symmetric", "fb_symmetric")}
        return Formation(f"{self.name}~shift({dx:+.2f},{dz:+.2f})", self.shape, p, frozenset(fams))

    def scaled(self, factor: float) -> Formation:
        """Scaled about the formation's centre (the middle of its bounding box)."""
        centre = (self.positions.max(axis=0) + self.positions.min(axis=0)) / 2
        p = centre + (self.positions - centre) * factor
        return Formation(f"{self.name}~scale({factor:.2f})", self.shape, p, self.families)

    def min_spacing_m(self) -> float:
        from scipy.spatial.distance import pdist  # scipy on first use: a plan's reader needs none

        return float(pdist(self.positions).min()) if self.n > 1 else math.inf

    def __repr__(self) -> str:
        return f"Formation({self.name!r}, {self.shape!r}, n={self.n}, families={sorted(self.families)})"
