"""POP909 human section labels (Dai et al. 2020) as intervals in seconds, for bench_music.py."""

from __future__ import annotations

from pathlib import Path

import mido
import numpy as np


def intervals_from_bounds(bounds: list[float]) -> np.ndarray:
    b = np.asarray(bounds, dtype=float)
    return np.column_stack([b[:-1], b[1:]])


def pop909_tokens(d: Path, label_file: str) -> list[tuple[str, int]]:
    """The labelling as (letter, bars) pairs: ``i4A4B8`` is intro 4 bars, A 4 bars, B 8 bars. Dai et
    al. write phrases with the melody in capitals and instrumental ones (intro, bridge, outro) in
    lower case."""
    tokens = []
    text = (d / label_file).read_text().strip()
    i = 0
    while i < len(text):
        letter = text[i]
        j = i + 1
        while j < len(text) and text[j].isdigit():
            j += 1
        if j > i + 1:
            tokens.append((letter, int(text[i + 1 : j])))
        i = j
    return tokens


def pop909_reference(d: Path, label_file: str) -> tuple[np.ndarray, np.ndarray] | None:
    """Human sections in seconds: label bars counted from the bar that melody.txt starts on.

    Dai et al. re-aligned bars (see SOURCE.txt); melody.txt starts on label bar 1 with rests, so bar 1
    begins (leading rests) 16ths before the MIDI's first melody note; bars then follow the MIDI beats.
    """
    tokens = pop909_tokens(d, label_file)
    if not tokens:
        return None
    mel = np.loadtxt(d / "melody.txt", ndmin=2)
    total_16 = float(mel[:, 1].sum())
    n_bars = sum(b for _, b in tokens)
    per_bar_16 = round(total_16 / n_bars) if n_bars else 16
    per_bar_16 = per_bar_16 if per_bar_16 in (12, 16) else 16
    lead = float(mel[0, 1]) if mel[0, 0] == 0 else 0.0
    beats = np.loadtxt(d / "beat_midi.txt", ndmin=2)[:, 0]
    midi = mido.MidiFile(d / f"{d.name}.mid")
    first = None
    for tr in midi.tracks:
        if tr.name.strip().upper() == "MELODY":
            tick = 0
            for msg in tr:
                tick += msg.time
                if msg.type == "note_on" and msg.velocity > 0:
                    first = mido.tick2second(tick, midi.ticks_per_beat, _tempo_at(midi, tick))
                    break
    if first is None:
        return None
    idx = np.arange(len(beats), dtype=float)
    first_beat = float(np.interp(first, beats, idx)) - lead / 4.0
    bar_beats = per_bar_16 / 4.0
    edges = np.cumsum([0] + [b for _, b in tokens]) * bar_beats + first_beat
    # Beat positions past the annotation are extrapolated at the last beat period.
    period = float(np.median(np.diff(beats)))

    def beat_time(b: np.ndarray) -> np.ndarray:
        return np.where(b <= idx[-1], np.interp(b, idx, beats), beats[-1] + (b - idx[-1]) * period)

    t = beat_time(edges)
    every8 = beat_time(np.arange(edges[0], edges[-1], 8 * bar_beats))
    return intervals_from_bounds(list(t)), intervals_from_bounds(list(every8) + [float(t[-1])])


def _tempo_at(midi: mido.MidiFile, tick: int) -> int:
    # POP909 files keep tempo in track 0; a constant-tempo approximation is what tick2second needs.
    tempo = 500000
    for msg in midi.tracks[0]:
        if msg.type == "set_tempo":
            tempo = msg.tempo
            break
    return tempo
