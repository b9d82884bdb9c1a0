"""The planner's rule numbers (``gunbu/data/choreo/rules.toml``), read once into frozen typed objects.

Each table of the file is one dataclass below, each key one field; the file's comments say which
rule of METHOD §3.2–3.4 (or which of Gunbu's additions) a number belongs to. :func:`gunbu.tables.from_table`
checks every key when the file is read.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from gunbu.tables import from_table, packaged_table, read_toml

# The formation families each kind of move asks for (METHOD §3.3): the body focus of the moves, the
# split of close accents, or a canon.
SHAPE_KINDS = ("lower", "upper", "lr", "fb", "solo", "canon")


@dataclass(frozen=True)
class AccentRules:
    min_strength: float
    strong: float
    close_gap_counts: int
    splits: tuple[str, ...]
    max_dancers_for_solo: int


@dataclass(frozen=True)
class RepetitionRules:
    canon_delay_tempo_bpm: tuple[float, ...]
    canon_delays_counts: tuple[int, ...]
    max_canon_chain_counts: int
    canon_min_energy: float
    max_canon_steps: int
    max_canon_waves: int
    min_hit_match: float
    drum_unison_counts: int
    returning_sections_in_canon: bool
    returning_canon_waves: int
    hit_tolerance_counts: float
    drum_candidates: int
    drum_near_match: float
    drum_alternate_match: float


@dataclass(frozen=True)
class StructureRules:
    min_hold_counts: int
    split_long_sections_counts: int
    repeat_labels: tuple[str, ...]
    opening_pose: bool
    opening_pose_counts: int
    finish_counts: int
    max_finish_counts: int

    def __post_init__(self) -> None:
        if self.min_hold_counts < 1:
            raise ValueError("min_hold_counts must be at least 1")


@dataclass(frozen=True)
class EnergyRules:
    absolute_weight: float
    min_energy: float
    max_energy: float
    lower_body_from_rank: float


@dataclass(frozen=True)
class WideRules:
    max_dancers: int
    stage_share: float
    max_scale: float
    min_scale: float


@dataclass(frozen=True)
class AudienceRules:
    asymmetric_shapes: tuple[str, ...]
    depth: Mapping[str, float]
    featured_labels: tuple[str, ...]
    featured_step_m: float


@dataclass(frozen=True)
class TimingRules:
    designs: tuple[str, ...]
    unison_labels: tuple[str, ...]
    calm_counts: int
    lively_counts: int
    brisk_counts: int
    min_move_counts: int
    stage_extra_counts: int


@dataclass(frozen=True)
class DeviceRules:
    mirror_labels: tuple[str, ...]


@dataclass(frozen=True)
class LevelRules:
    calm: bool
    before_labels: tuple[str, ...]
    featured: bool
    row_m: float
    min_counts: int
    min_gap_counts: int
    categories: tuple[str, ...]


@dataclass(frozen=True)
class FormationRules:
    max_candidates: int
    same_places_m: float
    min_change_m_per_dancer: float
    shapes: Mapping[str, tuple[str, ...]]
    wide: WideRules
    audience: AudienceRules
    timing: TimingRules
    devices: DeviceRules
    levels: LevelRules

    def __post_init__(self) -> None:
        missing = [k for k in SHAPE_KINDS if k not in self.shapes]
        if missing:
            raise ValueError(f"[formation.shapes] needs {', '.join(missing)}")


@dataclass(frozen=True)
class TravelKind:
    tempo_bpm: tuple[float, float]
    energy: tuple[float, float]
    m_per_count: tuple[float, float]

    def __post_init__(self) -> None:
        for name in ("tempo_bpm", "energy", "m_per_count"):
            lo, hi = getattr(self, name)
            if lo > hi:
                raise ValueError(f"{name} must be a [low, high] range")


@dataclass(frozen=True)
class TravelWeights:
    tempo_bpm: float
    energy: float
    m_per_count: float


@dataclass(frozen=True)
class TravelRules:
    step_m_per_count: float
    step_tolerance: float
    min_counts: int
    max_counts: int
    early_arrival_counts: int
    weights: TravelWeights
    kinds: Mapping[str, TravelKind]


@dataclass(frozen=True)
class FillRules:
    tries: int
    max_share: float
    repeat_penalty: float


@dataclass(frozen=True)
class GenreFit:
    tempo_bpm: tuple[float, float]
    drive: tuple[float, float]


@dataclass(frozen=True)
class StyleRules:
    auto_genres: int
    auto_pool: tuple[str, ...]
    floor_genres: tuple[str, ...]
    genres: Mapping[str, GenreFit]


@dataclass(frozen=True)
class StaminaRules:
    window_counts: int
    max_jump_share: float
    hard_energy: float
    hard_run_counts: int
    breath_counts: int
    breath_energy: float


@dataclass(frozen=True)
class Rules:
    accents: AccentRules
    repetition: RepetitionRules
    structure: StructureRules
    energy: EnergyRules
    formation: FormationRules
    travel: TravelRules
    fill: FillRules
    style: StyleRules
    stamina: StaminaRules


def read_rules(path: str | Path) -> Rules:
    """A rules file of the same layout as ``gunbu/data/choreo/rules.toml``."""
    return from_table(Rules, read_toml(path), str(path))


@lru_cache(maxsize=1)
def default_rules() -> Rules:
    return packaged_table(Rules, "choreo/rules.toml")


def counts_text(counts: int) -> str:
    """Counts as dancers say them: ``16`` → "2 eights", ``8`` → "an eight", ``12`` → "12 counts"."""
    if counts % 8:
        return f"{counts} counts"
    return "an eight" if counts == 8 else f"{counts // 8} eights"
