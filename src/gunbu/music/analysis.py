"""From a MIDI file to the ``gunbu.music/1`` :class:`MusicAnalysis` (METHOD §2, §3.2)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gunbu.formats import is_audio
from gunbu.music.accents import find_accents
from gunbu.music.bounds import eight_starts, sections_from_bounds
from gunbu.music.features import CountFeatures, count_features, pool, unit_matrix
from gunbu.music.grid import build_grid
from gunbu.music.intensity import intensity
from gunbu.music.load import load_midi
from gunbu.music.model import Eight, MusicAnalysis
from gunbu.music.params import PARAMS
from gunbu.music.repetition import find_repetitions, melody_track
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


def _sections(
    score_bars: np.ndarray,
    counts_per_bar: int,
    n: int,
    f: CountFeatures,
    energy_count: np.ndarray,
    melody: np.ndarray | None = None,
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
    cue = phrase_cue(melody, units) if melody is not None else None
    st = segment(blocks, energy, max(1, int(np.ceil(min_bars / group))), cue=cue)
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


def analyze(path: str | Path) -> MusicAnalysis:
    """Analyse a MIDI song: count grid, eights, sections, accents, repetitions and intensity."""
    p = Path(path)
    if is_audio(p):
        from gunbu.music.audio import analyze_audio  # a MIDI song does not load the audio front end

        return analyze_audio(p)  # issue 10: the audio front end
    score = load_midi(p)
    first_s = float(score.onset_s.min())
    end_s = float(score.end_s)
    grid = build_grid(score, first_s, end_s)
    counts_s = grid.counts_s
    n = len(counts_s)
    f = count_features(score, counts_s)
    energy = intensity(f)
    bars = grid.downbeat_idx
    cpb = int(np.bincount(grid.counts_per_bar).argmax()) if len(grid.counts_per_bar) else 4
    mt = melody_track(score)
    melody = f.tracks[:, mt] if mt is not None and mt < f.tracks.shape[1] else None
    bounds, labels = _sections(bars, cpb, n, f, energy, melody)
    eights = eight_starts(bounds, int(bars[0]) if len(bars) else 0, n)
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
        extra={"warnings": list(score.warnings), "beats_per_count": grid.level},
    )


def analyze_with_midi(audio_path: str | Path, midi_path: str | Path) -> MusicAnalysis:
    """An audio recording with the MIDI of the same song: MIDI features on the recording's clock."""
    from gunbu.music.audio import analyze_audio_with_midi

    return analyze_audio_with_midi(audio_path, analyze(midi_path))
