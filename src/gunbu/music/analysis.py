"""From a MIDI file to the ``gunbu.music/1`` :class:`MusicAnalysis` (METHOD §2, §3.2)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gunbu.formats import is_audio
from gunbu.music.accents import find_accents
from gunbu.music.bounds import eight_starts, sections_from_bounds
from gunbu.music.drive import midi_drive
from gunbu.music.features import (
    CountFeatures,
    MelodyNotes,
    count_features,
    melody_character,
    melody_notes,
    pool,
    unit_matrix,
)
from gunbu.music.grid import Grid, build_grid
from gunbu.music.intensity import intensity
from gunbu.music.load import Score, load_midi
from gunbu.music.model import Eight, MusicAnalysis
from gunbu.music.params import PARAMS
from gunbu.music.repetition import figure_edges, find_repetitions, melody_track
from gunbu.music.structure import segment


def phrase_cue(sounding: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """Per unit: the melody rests just before the unit and sings from its start (a phrase begins).

    Sections start where a sung phrase starts; ``sounding`` is the melody's presence per count.
    """
    n = len(sounding)
    cs = np.concatenate([[0.0], np.cumsum(sounding)])

    def mean(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        a, b = np.clip(a, 0, n), np.clip(b, 0, n)
        return np.where(b > a, (cs[b] - cs[a]) / np.maximum(b - a, 1), 0.0)

    rest = 1.0 - mean(starts - 3, starts - 1)
    sings = mean(starts, starts + 4)
    value: np.ndarray = rest * sings
    return value


def lead_per_unit(mel: MelodyNotes, sounding: np.ndarray, units: np.ndarray, n: int) -> np.ndarray:
    """Per unit: the share of its counts in which the melody sounds, and the melody's mean pitch."""
    ends = np.append(units[1:], n)
    out = np.zeros((len(units), 2))
    out[:, 1] = np.nan
    cs = np.concatenate([[0.0], np.cumsum(sounding > 0)])
    lo = np.searchsorted(mel.on, units - 0.25)
    hi = np.searchsorted(mel.on, ends - 0.25)
    for u, (a, b) in enumerate(zip(units, ends, strict=True)):
        out[u, 0] = (cs[b] - cs[a]) / max(b - a, 1)
        if hi[u] > lo[u]:
            out[u, 1] = float(np.mean(mel.pitch[lo[u] : hi[u]]))
    return out


def _sections(
    score_bars: np.ndarray,
    counts_per_bar: int,
    n: int,
    f: CountFeatures,
    energy_count: np.ndarray,
    melody: np.ndarray | None = None,
    mel: MelodyNotes | None = None,
) -> tuple[list[int], list[str]]:
    """Section bounds in counts (on bar starts) and labels."""
    min_counts = int(PARAMS.structure.min_counts)
    bars = score_bars
    if n < 2 * min_counts or len(bars) < 2:
        return [0, n], ["A"]
    # METHOD §3.2(3): a formation lasts at least 2 eights, so does a section.
    min_bars = max(int(PARAMS.structure.min_bars), int(np.ceil(min_counts / max(counts_per_bar, 1))))
    # Very long files: group bars into larger units so the self-similarity stays small (the cost is
    # quadratic in units); a 2-hour file still finishes in seconds.
    # A final fragment shorter than half a bar (the last hit) belongs to the bar before it.
    if len(bars) > 1 and n - bars[-1] < counts_per_bar / 2:
        bars = bars[:-1]
    group = max(1, int(np.ceil(len(bars) / int(PARAMS.structure.max_units))))
    units = bars[::group]
    blocks = unit_matrix(f, units, n)
    energy = pool(energy_count, units, n)
    if mel is not None and len(mel.on) >= 8:
        blocks["melody"] = melody_character(mel, units, n)
    cue = (
        float(PARAMS.structure.w_cue) * phrase_cue(melody, units)
        if melody is not None
        else np.zeros(len(units))
    )
    if mel is not None and group == 1:
        cue = cue + float(PARAMS.structure.segment_cost) * figure_edges(
            mel.on, mel.pitch, units, counts_per_bar, min_counts
        )
    lead = lead_per_unit(mel, melody, units, n) if mel is not None and melody is not None else None
    st = segment(
        blocks, energy, max(1, int(np.ceil(min_bars / group))), cue=cue, change_only=("melody",), lead=lead
    )
    bounds = [0] + [int(units[b]) for b in st.bounds[1:-1]] + [n]
    return _merge_short(bounds, list(st.labels), min_counts)


def _merge_short(bounds: list[int], labels: list[str], min_counts: int) -> tuple[list[int], list[str]]:
    """Enforce the 2-eight minimum in counts (a 2/4 bar can make a 4-bar section 14 counts long):
    a short section joins its shorter neighbour, which keeps its label."""
    bounds, labels = list(bounds), list(labels)
    while len(labels) > 1:
        lengths = np.diff(bounds)
        short = [i for i in range(len(labels)) if lengths[i] < min_counts]
        if not short:
            break
        i = short[0]
        if i == 0:
            j = 1
        elif i == len(labels) - 1:
            j = i - 1
        else:
            j = i - 1 if lengths[i - 1] <= lengths[i + 1] else i + 1
        del bounds[max(i, j)]
        del labels[i]
    return bounds, labels


def song_title(track_names: tuple[str, ...], path: Path) -> str:
    """The Standard MIDI File convention: the first track's name is the sequence's title."""
    first = track_names[0].strip() if track_names else ""
    return first if first and first.isprintable() else path.stem


@dataclass(frozen=True)
class Prepared:
    """What the structure step reads of a MIDI song: the score on its count grid (computed once, so
    bench/bench_music.py can re-run only the structure step under other parameters)."""

    path: Path
    score: Score
    grid: Grid
    f: CountFeatures
    energy: np.ndarray
    counts_per_bar: int
    melody: np.ndarray | None
    mel: MelodyNotes | None


def prepare(path: Path) -> Prepared:
    score = load_midi(path)
    grid = build_grid(score, float(score.onset_s.min()), float(score.end_s))
    f = count_features(score, grid.counts_s)
    cpb = int(np.bincount(grid.counts_per_bar).argmax()) if len(grid.counts_per_bar) else 4
    mt = melody_track(score)
    melody = f.tracks[:, mt] if mt is not None and mt < f.tracks.shape[1] else None
    mel = melody_notes(score, grid.counts_s, mt)
    return Prepared(path, score, grid, f, intensity(f), cpb, melody, mel)


def song_sections(prep: Prepared) -> tuple[list[int], list[str]]:
    """Section bounds in counts and their labels (the structure step alone)."""
    n = len(prep.grid.counts_s)
    return _sections(
        prep.grid.downbeat_idx, prep.counts_per_bar, n, prep.f, prep.energy, prep.melody, prep.mel
    )


def analyze(path: str | Path) -> MusicAnalysis:
    """Analyse a MIDI song: count grid, eights, sections, accents, repetitions and intensity."""
    p = Path(path)
    if is_audio(p):
        from gunbu.music.audio import analyze_audio  # a MIDI song does not load the audio front end

        return analyze_audio(p)  # issue 10: the audio front end
    prep = prepare(p)
    score, grid, f, energy = prep.score, prep.grid, prep.f, prep.energy
    counts_s = grid.counts_s
    n = len(counts_s)
    bars = grid.downbeat_idx
    bounds, labels = song_sections(prep)
    eights = eight_starts(bounds, int(bars[0]) if len(bars) else 0, n)
    end_s = float(score.end_s)
    duration_s = max(end_s, float(counts_s[-1])) if n else end_s

    sections = sections_from_bounds(labels, bounds, counts_s, duration_s)
    accents = find_accents(score, f, counts_s, bars)
    reps = find_repetitions(score, f.onset_count, np.array(eights), n)
    return MusicAnalysis(
        duration_s=float(duration_s),
        tempo_bpm=float(grid.tempo_bpm),
        counts_s=tuple(float(t) for t in counts_s),
        downbeats_s=tuple(float(counts_s[i]) for i in bars),
        eights=tuple(Eight(int(c), float(counts_s[c])) for c in eights),
        sections=sections,
        accents=tuple(accents),
        repetitions=tuple(reps),
        intensity=tuple(float(x) for x in energy),
        title=song_title(score.track_names, p),
        source=p.name,
        drive=midi_drive(f),
        extra={"warnings": list(score.warnings), "beats_per_count": grid.level},
    )


def analyze_with_midi(audio_path: str | Path, midi_path: str | Path) -> MusicAnalysis:
    """An audio recording with the MIDI of the same song: MIDI features on the recording's clock."""
    from gunbu.music.audio import analyze_audio_with_midi  # the audio front end: librosa, ~1 s

    return analyze_audio_with_midi(audio_path, analyze(midi_path))
