"""The analysis parameters, read once from ``gunbu/data/music/params.toml`` into frozen typed objects.

Each table of the file is one dataclass below, each key one field (the file says what each number
does); :func:`gunbu.tables.from_table` checks every key when the file is read.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from gunbu.tables import packaged_table


@dataclass(frozen=True)
class GridParams:
    hop_s: float
    long_song_s: float
    smooth_s: float
    dance_bpm: tuple[float, float]
    period_search: float
    ratio_steps_per_count: int
    period_prior_sigma: float
    tightness: int
    notated_prior: float
    bar_jump_cost: float
    meter_change_jump_cost: float
    changing_meter_share: float
    shift_margin: float
    crash_notes: tuple[int, ...]
    min_bar_beats: float
    pitched_weight: float
    bass_weight: float
    bass_below: int
    drum_weight: float
    hat_weight: float
    kick_snare_weight: float
    drum_share: float
    kick_notes: tuple[int, ...]
    snare_notes: tuple[int, ...]
    hat_notes: tuple[int, ...]


@dataclass(frozen=True)
class AccentParams:
    cymbal_notes: tuple[int, ...]
    velocity_rise: int
    velocity_neighbours: int
    regular_window_counts: int
    regular_min_hits: int
    pitch_extreme_semitones: int
    pitch_extreme_max: int
    pitch_context_counts: int
    pitch_prominence: int
    density_ratio: float
    density_window_bars: int
    density_min_onsets: int
    min_strength: float
    max_per_bar: float
    kind_strength: Mapping[str, float]
    cymbal_strength: Mapping[str, float]


@dataclass(frozen=True)
class StructureParams:
    embed_units: int
    kernel_half_units: int
    lag_smooth_units: float
    knn_share: float
    w_checker: float
    w_structure: float
    w_energy: float
    w_cue: float
    segment_cost: float
    max_len_units: int
    cluster_similarity: float
    cluster_band: tuple[float, float]
    cluster_min_gap: float
    chorus_two_phrases: bool
    chorus_follow_sung: float
    chorus_follow_register: float
    chorus_follow_energy: float
    min_counts: int
    min_bars: int
    max_units: int
    weights: Mapping[str, float]
    length_bonus: Mapping[str, float]


@dataclass(frozen=True)
class RepetitionParams:
    min_onsets: int
    min_repeats: int
    quantum_counts: float
    similarity: float


@dataclass(frozen=True)
class IntensityParams:
    w_loudness: float
    w_density: float
    w_drums: float
    w_register: float
    smooth_counts: float


@dataclass(frozen=True)
class MusicParams:
    grid: GridParams
    accents: AccentParams
    structure: StructureParams
    repetition: RepetitionParams
    intensity: IntensityParams


PARAMS: MusicParams = packaged_table(MusicParams, "music/params.toml")
