"""The numbers of the MMD export, read from ``gunbu/data/export/mmd.toml`` (every key checked)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

from gunbu.tables import packaged_table


@dataclass(frozen=True)
class KeyParams:
    lever_tolerance_m: float
    position_tolerance_m: float
    eased_curves: bool


@dataclass(frozen=True)
class CameraParams:
    sample_s: float
    tolerance_m: float


@dataclass(frozen=True)
class MmdParams:
    unit_m: float
    fps: int
    arm_a_pose_deg: float
    model_name: str
    keys: KeyParams
    camera: CameraParams


@cache
def mmd_params() -> MmdParams:
    return packaged_table(MmdParams, "export/mmd.toml")
