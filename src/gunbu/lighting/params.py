"""The numbers of the light design, read once from ``gunbu/data/lighting/design.toml``."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from gunbu.tables import packaged_table


@dataclass(frozen=True)
class KeyParams:
    accent_min_strength: float
    flash_spots: tuple[int, ...]
    max_solo_counts: int
    fan_opening_ratio: float
    fan_counts: int
    priority: Mapping[str, int]


@dataclass(frozen=True)
class FillParams:
    max_piece_counts: int
    mismatch_weight: float
    short_piece_cost: float
    boundary_changes: float
    rates: tuple[float, ...]


@dataclass(frozen=True)
class RenderParams:
    aim_height_m: float
    follow_tolerance_m: float
    follow_check_fps: int
    follow_end_s: float


@dataclass(frozen=True)
class LightingParams:
    keys: KeyParams
    fill: FillParams
    render: RenderParams


LIGHTING: LightingParams = packaged_table(LightingParams, "lighting/design.toml")
