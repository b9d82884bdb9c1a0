"""The ten spotlights and how they are aimed (METHOD §4.1, eq. 5).

Every spot hangs pointing straight down (initial direction V = [0, −1, 0]); a pan θ about +y and a
tilt φ about +x turn it:  V' = M_y(θ) M_x(φ) V   (5).  With V straight down this gives the beam
direction (−sin θ sin φ, −cos φ, −cos θ sin φ), so a target is reached by θ = atan2(−dx, −dz),
φ = arccos(−dy / |d|), or equally by (θ + 180°, −φ); of the two we take the pan nearer the spot's home
pan, which keeps each head working around its home (a real moving head's pan range is 540°).
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from functools import cache
from importlib import resources

import numpy as np
from scipy.spatial.transform import Rotation

from gunbu.errors import DataError, InputError

DOWN = np.array([0.0, -1.0, 0.0])
GROUPS = ("front", "side_left", "side_right", "back")


@dataclass(frozen=True, eq=False)
class Spot:
    id: int
    name: str
    group: str
    position_m: np.ndarray  # (3,) [x, y, z]
    direction: np.ndarray  # (3,) V of eq. (5): the beam at pan = tilt = 0
    beam_angle_deg: float
    home_pan_deg: float
    stage_m: tuple[
        float, float
    ]  # (width, depth) of the stage the position is for (rig.json: reference_stage_m)

    def placed(self, width_m: float, depth_m: float) -> Spot:
        """The same spot on a stage of another size (x and z scale with the stage)."""
        p = self.position_m * np.array([width_m / self.stage_m[0], 1.0, depth_m / self.stage_m[1]])
        return dataclasses.replace(self, position_m=p, stage_m=(width_m, depth_m))


def aim(pan_deg: float, tilt_deg: float, v: np.ndarray = DOWN) -> np.ndarray:
    """METHOD eq. (5): V' = M_y(θ) M_x(φ) V with θ = pan, φ = tilt (degrees)."""
    r = Rotation.from_euler("y", pan_deg, degrees=True) * Rotation.from_euler("x", tilt_deg, degrees=True)
    return r.apply(np.asarray(v, dtype=float))


def pan_tilt_to(spot: Spot, target_m: np.ndarray) -> tuple[float, float]:
    """Pan and tilt (degrees) that point ``spot`` at ``target_m`` [x, y, z] (inverse of eq. 5)."""
    # On Python floats (it runs for every cue): the same operations, in the same order, as numpy's.
    dx, dy, dz = (float(a) - float(b) for a, b in zip(target_m, spot.position_m, strict=True))
    norm = math.sqrt(dx * dx + dy * dy + dz * dz)
    if norm < 1e-9:
        return spot.home_pan_deg, 0.0
    dx, dy, dz = dx / norm, dy / norm, dz / norm
    tilt = math.degrees(math.acos(min(max(-dy, -1.0), 1.0)))
    if math.hypot(dx, dz) < 1e-9:
        return spot.home_pan_deg, 0.0  # straight down: any pan; keep home
    pan = math.degrees(math.atan2(-dx, -dz))
    # (θ, φ) and (θ + 180°, −φ) aim the same way: take the pan nearer home.
    options = [(pan, tilt), (pan + 180.0, -tilt)]
    best = min(options, key=lambda pt: abs(_wrap(pt[0] - spot.home_pan_deg)))
    return spot.home_pan_deg + _wrap(best[0] - spot.home_pan_deg), best[1]


def look_rotation(direction: np.ndarray) -> np.ndarray:
    """Quaternions (xyzw) turning a light's local −z (where glTF and three.js spot lights shine) onto
    ``direction``.

    The light's local +y stays as close to world up as it can (spots are symmetric, so the roll only
    matters for continuity); straight-down beams use world −z as the reference instead.
    """
    d = np.atleast_2d(np.asarray(direction, dtype=float))
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    back = -d  # the light's +z axis
    up = np.where(np.abs(back[:, 1:2]) > 0.999, np.array([[0.0, 0.0, -1.0]]), np.array([[0.0, 1.0, 0.0]]))
    x = np.cross(up, back)
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(back, x)
    return Rotation.from_matrix(np.stack([x, y, back], axis=2)).as_quat()


def beam_rotations(spot: Spot, pan_deg: np.ndarray, tilt_deg: np.ndarray) -> np.ndarray:
    """The whole light's rotation (xyzw) at each pan and tilt: METHOD eq. (5) turning the light, not
    only its beam.

    At rest the light's −z is turned onto the spot's V (:func:`look_rotation`); a cue turns it
    further by M_y(pan) M_x(tilt), so its −z is V' = M_y M_x V, exactly :func:`aim`, and the roll
    changes smoothly with pan and tilt (a slerp between two cues sweeps the beam the way the pan and
    tilt move).
    """
    rest = Rotation.from_quat(look_rotation(spot.direction)[0])
    angles = np.column_stack([np.asarray(pan_deg, dtype=float), np.asarray(tilt_deg, dtype=float)])
    return (Rotation.from_euler("YX", angles, degrees=True) * rest).as_quat()  # intrinsic Y then X


def _wrap(deg: float) -> float:
    return (deg + 180.0) % 360.0 - 180.0


def beam_point_at_height(spot: Spot, pan_deg: float, tilt_deg: float, height_m: float) -> np.ndarray:
    """Where the beam's axis crosses the horizontal plane y = height_m (nan when it never does)."""
    d = aim(pan_deg, tilt_deg, spot.direction)
    if abs(d[1]) < 1e-9:
        return np.full(3, np.nan)
    t = (height_m - spot.position_m[1]) / d[1]
    if t < 0:
        return np.full(3, np.nan)
    return spot.position_m + t * d


@cache
def load_rig() -> tuple[Spot, ...]:
    text = resources.files("gunbu.data").joinpath("lighting/rig.json").read_text(encoding="utf-8")
    doc = json.loads(text)
    try:
        stage_w, stage_d = (float(v) for v in doc["reference_stage_m"])
    except (KeyError, TypeError, ValueError):
        raise DataError("data/lighting/rig.json needs reference_stage_m [width, depth]") from None
    spots = []
    for i, item in enumerate(doc.get("spots", [])):
        try:
            spot = Spot(
                int(item["id"]),
                str(item["name"]),
                str(item["group"]),
                np.asarray(item["position_m"], dtype=float).reshape(3),
                np.asarray(item.get("direction", DOWN), dtype=float).reshape(3),
                float(item["beam_angle_deg"]),
                float(item.get("home_pan_deg", 0.0)),
                (stage_w, stage_d),
            )
        except (KeyError, TypeError, ValueError):
            raise DataError(
                f"data/lighting/rig.json: spot #{i} needs id, name, group, position_m [x, y, z], "
                "beam_angle_deg"
            ) from None
        if spot.group not in GROUPS:
            raise DataError(
                f"data/lighting/rig.json: spot {spot.id} has group {spot.group!r}; use one of {GROUPS}"
            )
        spots.append(spot)
    if len(spots) != 10 or sorted(s.id for s in spots) != list(range(1, 11)):
        raise DataError("data/lighting/rig.json must hold the ten spots with ids 1..10 (METHOD §4.1)")
    return tuple(sorted(spots, key=lambda s: s.id))


RIG: tuple[Spot, ...] = load_rig()


def spot_by_id(spot_id: int) -> Spot:
    """The rig's spot ``spot_id`` (1..10)."""
    for s in RIG:
        if s.id == spot_id:
            return s
    raise InputError(f"light track {spot_id} is not one of the rig's spots 1..{len(RIG)}")
