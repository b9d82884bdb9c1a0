"""The numbers of the transition planner, read once from ``gunbu/data/stage/transition.toml``."""

from __future__ import annotations

from dataclasses import dataclass

from gunbu.tables import packaged_table


@dataclass(frozen=True)
class SearchParams:
    shift_m: float
    max_dancers_for_shifts: int
    travel_tolerance: float
    fix_options: int


@dataclass(frozen=True)
class RepairParams:
    small_group: int
    max_stagger: float
    stagger_step: float
    max_cluster: int
    swap_budget_m: float
    swap_budget_share: float
    max_bulge_m: float
    bulge_step_m: float
    curve_samples: int
    shifts_m: tuple[float, ...]
    scales: tuple[float, ...]


@dataclass(frozen=True)
class TransitionParams:
    search: SearchParams
    repair: RepairParams


TRANSITION: TransitionParams = packaged_table(TransitionParams, "stage/transition.toml")


@dataclass(frozen=True)
class ViewParams:
    distance_m: float
    body_widths: float
    min_depth_gap_m: float


@dataclass(frozen=True)
class WindowParams:
    max_dancers: int
    margin_m: float


@dataclass(frozen=True)
class AudienceParams:
    view: ViewParams
    windows: WindowParams


AUDIENCE: AudienceParams = packaged_table(AudienceParams, "stage/audience.toml")
