"""MIDI loading through mido: notes as arrays on the seconds timeline, plus the tempo and metre map.

The tempo map is kept only as a *prior* for the count grid (real files aligned to recordings drift
from their nominal tempo), so this module converts ticks to seconds and also keeps the tick of every
note, so that the notated bar position of any time can be looked up later.
"""

from __future__ import annotations

from collections import defaultdict, deque
from dataclasses import dataclass, field
from pathlib import Path

import mido
import numpy as np
from mido.midifiles.meta import KeySignatureError

from gunbu.errors import InputError
from gunbu.limits import MAX_SONG_S, too_long

DRUM_CHANNEL = 9  # MIDI channel 10, zero-based
DEFAULT_TEMPO_US = 500_000  # MIDI default: 120 BPM
# Tempo events outside this range cannot be a song's beat; they are clamped so the timeline stays finite.
MIN_TEMPO_US = 20_000  # 3000 BPM
# A real song's MIDI file is well under a megabyte; reading one of this size already takes seconds.
MAX_MIDI_BYTES = 16 * 2**20
DRUM_TRACK_WORDS = ("drum", "drums", "percussion", "perc", "kit", "rhythm")


@dataclass(frozen=True)
class TempoMap:
    """Piecewise-constant tempo: ``ticks[i]`` starts a segment of ``us_per_beat[i]`` at ``seconds[i]``."""

    ticks_per_beat: int
    ticks: np.ndarray
    us_per_beat: np.ndarray
    seconds: np.ndarray

    def tick_to_s(self, tick: np.ndarray | float) -> np.ndarray:
        t = np.asarray(tick, dtype=float)
        i = np.clip(np.searchsorted(self.ticks, t, side="right") - 1, 0, len(self.ticks) - 1)
        value: np.ndarray = (
            self.seconds[i] + (t - self.ticks[i]) * self.us_per_beat[i] * 1e-6 / self.ticks_per_beat
        )
        return value

    def s_to_tick(self, t_s: np.ndarray | float) -> np.ndarray:
        t = np.asarray(t_s, dtype=float)
        i = np.clip(np.searchsorted(self.seconds, t, side="right") - 1, 0, len(self.seconds) - 1)
        value: np.ndarray = self.ticks[i] + (t - self.seconds[i]) * self.ticks_per_beat / (
            self.us_per_beat[i] * 1e-6
        )
        return value

    def beat_s_at(self, t_s: np.ndarray | float) -> np.ndarray:
        """Notated beat length (seconds) at a time."""
        t = np.asarray(t_s, dtype=float)
        i = np.clip(np.searchsorted(self.seconds, t, side="right") - 1, 0, len(self.seconds) - 1)
        return self.us_per_beat[i] * 1e-6


@dataclass(frozen=True)
class MeterMap:
    """Time signatures: bar starts in ticks, with the beats per bar (in notated beats) of each bar."""

    bar_ticks: np.ndarray  # tick of every notated bar line, ascending
    bar_beats: np.ndarray  # notated quarter-note beats in that bar

    def beat_in_bar(self, tick: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(bar index, position in the bar as a fraction 0..1) of ticks."""
        t = np.asarray(tick, dtype=float)
        i = np.clip(np.searchsorted(self.bar_ticks, t, side="right") - 1, 0, len(self.bar_ticks) - 1)
        start = self.bar_ticks[i]
        nxt = np.where(
            i + 1 < len(self.bar_ticks), self.bar_ticks[np.minimum(i + 1, len(self.bar_ticks) - 1)], start + 1
        )
        length = np.maximum(nxt - start, 1)
        return i, (t - start) / length


@dataclass(frozen=True)
class Score:
    """Every note of the song as parallel arrays (one entry per note)."""

    path: str
    onset_s: np.ndarray
    offset_s: np.ndarray
    pitch: np.ndarray
    velocity: np.ndarray
    track: np.ndarray
    channel: np.ndarray
    is_drum: np.ndarray
    program: np.ndarray  # GM program of the note's channel at its onset (-1 for drums)
    tempo: TempoMap
    meter: MeterMap
    track_names: tuple[str, ...]
    end_s: float
    warnings: tuple[str, ...] = field(default=())

    @property
    def n_notes(self) -> int:
        return int(len(self.onset_s))


def _read(path: Path) -> mido.MidiFile:
    if not path.is_file():
        raise InputError(f"{path}: no such file; give the path of a MIDI file (.mid)")
    size = path.stat().st_size
    if size > MAX_MIDI_BYTES:
        raise InputError(
            f"{path.name}: the file is {size / 2**20:.0f} MiB; a song's MIDI file is far smaller "
            f"(Gunbu reads up to {MAX_MIDI_BYTES // 2**20} MiB)"
        )
    try:
        # clip=True: tolerate data bytes > 127 written by sloppy sequencers instead of failing.
        return mido.MidiFile(str(path), clip=True)
    except (
        OSError,
        EOFError,
        ValueError,
        KeyError,
        IndexError,
        TypeError,
        AssertionError,
        KeySignatureError,
    ) as exc:
        raise InputError(f"{path.name}: {_read_problem(exc)}; give a Standard MIDI File (.mid)") from None


# What mido's read errors mean, in plain words (the user sees these, not the parser's wording).
_READ_PROBLEMS = (
    ("MThd not found", "not a MIDI file (no MThd header)"),
    ("no MTrk header", "a track of the MIDI file is damaged (no MTrk header)"),
    ("exceeds maximum length", "the MIDI file is damaged (a message longer than the file allows)"),
    ("undefined status byte", "the MIDI file is damaged (an unknown kind of message)"),
    ("running status", "the MIDI file is damaged (a message without a status byte)"),
    ("data byte", "the MIDI file is damaged (a value above 127)"),
    ("type 0 file", "the MIDI file is damaged (a format-0 file with more than one track)"),
)


def _read_problem(exc: BaseException) -> str:
    if isinstance(exc, KeySignatureError):  # found by bench/bench_fuzz.py
        return "the MIDI file is damaged (a key signature that does not exist)"
    if isinstance(exc, EOFError):
        return "the MIDI file is cut short (it ends in the middle of a chunk)"
    if isinstance(exc, PermissionError):
        return "the file cannot be read (no permission)"
    if isinstance(exc, IsADirectoryError):
        return "a folder, not a MIDI file"
    text = str(exc)
    for key, plain in _READ_PROBLEMS:
        if key in text:
            return plain
    return "the MIDI file is damaged and cannot be read"


def _tempo_map(
    mid: mido.MidiFile, abs_events: list[list[tuple[int, mido.Message]]]
) -> tuple[TempoMap, list[str]]:
    warnings: list[str] = []
    tpb = int(mid.ticks_per_beat) if mid.ticks_per_beat and mid.ticks_per_beat > 0 else 480
    if mid.ticks_per_beat is None or mid.ticks_per_beat <= 0:
        warnings.append("invalid ticks per beat; assumed 480")
    events: dict[int, int] = {}
    for track in abs_events if mid.type != 2 else abs_events[:1]:
        for tick, msg in track:
            if msg.type == "set_tempo":
                us = int(msg.tempo)
                if us <= 0:
                    warnings.append(f"ignored a tempo of 0 at tick {tick}")
                    continue
                if us < MIN_TEMPO_US:
                    warnings.append(f"clamped an absurd tempo of {6e7 / us:.0f} BPM at tick {tick}")
                    us = MIN_TEMPO_US
                events[tick] = us
    if 0 not in events:
        first = min(events) if events else None
        events[0] = events[first] if first is not None else DEFAULT_TEMPO_US
    ticks = np.array(sorted(events), dtype=float)
    us_per_beat = np.array([events[int(t)] for t in ticks], dtype=float)
    secs = np.zeros(len(ticks))
    if len(ticks) > 1:
        secs[1:] = np.cumsum(np.diff(ticks) * us_per_beat[:-1] * 1e-6 / tpb)
    return TempoMap(tpb, ticks, us_per_beat, secs), warnings


def _meter_map(abs_events: list[list[tuple[int, mido.Message]]], tpb: int, end_tick: int) -> MeterMap:
    sigs: dict[int, float] = {}
    for track in abs_events:
        for tick, msg in track:
            if msg.type == "time_signature" and msg.numerator > 0 and msg.denominator > 0:
                # Bar length in quarter notes; compound metres keep their notated beat here and the
                # count grid decides the dance level later.
                sigs[tick] = msg.numerator * 4.0 / msg.denominator
    if 0 not in sigs:
        sigs[0] = sigs[min(sigs)] if sigs else 4.0
    changes = sorted(sigs)
    bars: list[float] = []
    beats: list[float] = []
    for k, start in enumerate(changes):
        stop = changes[k + 1] if k + 1 < len(changes) else max(end_tick, start) + 1
        bar_len = max(sigs[start] * tpb, 1.0)
        n = int(np.ceil((stop - start) / bar_len)) if stop > start else 1
        n = min(n, 200_000)
        bars.extend(start + bar_len * np.arange(n))
        beats.extend([sigs[start]] * n)
    arr = np.array(bars)
    order = np.argsort(arr, kind="stable")
    return MeterMap(arr[order], np.array(beats)[order])


def _decoded(name: str) -> str:
    """A track name as written: mido reads text as Latin-1, which keeps its bytes; Japanese files
    write UTF-8 or Shift-JIS (cp932), so those are tried first (ASCII names stay as they are)."""
    if name.isascii():
        return name
    try:
        raw = name.encode("latin-1")
    except UnicodeEncodeError:
        return name
    for charset in ("utf-8", "cp932"):
        try:
            return raw.decode(charset)
        except UnicodeDecodeError:
            continue
    return name


def _is_drum_track(name: str) -> bool:
    low = name.lower()
    return any(w in low.replace("_", " ").split() or low.startswith(w) for w in DRUM_TRACK_WORDS)


def _track_notes(
    evs: list[tuple[int, mido.Message]], ti: int, drum_track: bool
) -> list[tuple[int, int, int, int, int, int, bool, int]]:
    """Notes of one track as (on_tick, off_tick, pitch, velocity, track, channel, is_drum, program).

    Overlapping notes of one pitch close first-in first-out; a drum re-strike closes the previous hit.
    (A tight loop: this runs once per MIDI message.)
    """
    program = [0] * 16
    open_notes: dict[int, deque[tuple[int, int, int]]] = defaultdict(deque)
    out: list[tuple[int, int, int, int, int, int, bool, int]] = []
    append = out.append
    for tick, msg in evs:
        t = msg.type
        if t == "note_on" or t == "note_off":
            ch = msg.channel
            note = msg.note
            key = ch * 128 + note
            is_d = drum_track or ch == DRUM_CHANNEL
            q = open_notes[key]
            if t == "note_on" and msg.velocity > 0:
                if is_d:
                    while q:
                        start, vel, prog = q.popleft()
                        append((start, tick, note, vel, ti, ch, True, -1))
                q.append((tick, msg.velocity, program[ch]))
            elif q:
                start, vel, prog = q.popleft()
                append((start, max(tick, start), note, vel, ti, ch, is_d, -1 if is_d else prog))
        elif t == "program_change":
            program[msg.channel] = msg.program
    last_tick = evs[-1][0] if evs else 0
    for key in sorted(open_notes):
        ch, note = divmod(key, 128)
        is_d = drum_track or ch == DRUM_CHANNEL
        for start, vel, prog in open_notes[key]:
            append((start, max(last_tick, start), note, vel, ti, ch, is_d, -1 if is_d else prog))
    return out


def load_midi(path: str | Path) -> Score:
    """Read a Standard MIDI File (format 0, 1 or 2) into a :class:`Score`.

    Raises :class:`InputError` with one line naming the file for anything that is not a usable song.
    """
    p = Path(path)
    mid = _read(p)
    # One pass per track: absolute ticks; meta events (tempo, metre, names) apart from channel events.
    abs_events: list[list[tuple[int, mido.Message]]] = []
    metas: list[list[tuple[int, mido.MetaMessage]]] = []
    names: list[str] = []
    end_tick = 0
    for track in mid.tracks:
        tick = 0
        evs: list[tuple[int, mido.Message]] = []
        meta: list[tuple[int, mido.MetaMessage]] = []
        for msg in track:
            tick += msg.time
            (meta if msg.is_meta else evs).append((tick, msg))
        end_tick = max(end_tick, int(tick))
        abs_events.append(evs)
        metas.append(meta)
        names.append(_decoded(next((str(m.name) for _, m in meta if m.type == "track_name"), "")))
    tempo, warnings = _tempo_map(mid, metas)
    # The one length limit (gunbu.limits), from the tempo map and the last event, before any work.
    last_s = float(tempo.tick_to_s(end_tick))
    if last_s > MAX_SONG_S:
        raise too_long(p.name, last_s)
    meter = _meter_map(metas, tempo.ticks_per_beat, end_tick)

    rows: list[tuple[int, int, int, int, int, int, bool, int]] = []
    for ti, evs in enumerate(abs_events):
        rows.extend(_track_notes(evs, ti, _is_drum_track(names[ti])))
    if rows:
        on_ticks, off_ticks, pitches, vels, tracks, chans, drums, progs = (
            list(c) for c in zip(*rows, strict=True)
        )
    else:
        on_ticks = []
    if not on_ticks:
        raise InputError(f"{p.name}: the MIDI file has no notes; give a song with at least one note")
    on = np.array(on_ticks, dtype=float)
    off = np.array(off_ticks, dtype=float)
    on_s = tempo.tick_to_s(on)
    off_s = tempo.tick_to_s(off)
    drum_arr = np.array(drums, dtype=bool)
    # Drum notes often have zero length; give them a nominal 50 ms so they count as sounding.
    off_s = np.where(drum_arr, np.maximum(off_s, on_s + 0.05), np.maximum(off_s, on_s + 0.01))
    order = np.lexsort((np.array(pitches), on_s))
    end_s = float(off_s.max())
    if end_s > MAX_SONG_S:  # a drum note's nominal length past the last event
        raise too_long(p.name, end_s)
    return Score(
        path=str(p),
        onset_s=on_s[order],
        offset_s=off_s[order],
        pitch=np.array(pitches, dtype=int)[order],
        velocity=np.array(vels, dtype=int)[order],
        track=np.array(tracks, dtype=int)[order],
        channel=np.array(chans, dtype=int)[order],
        is_drum=drum_arr[order],
        program=np.array(progs, dtype=int)[order],
        tempo=tempo,
        meter=meter,
        track_names=tuple(names),
        end_s=end_s,
        warnings=tuple(dict.fromkeys(warnings)),
    )


def notated_bar_position(score: Score, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(notated bar index, fraction of the bar) at times in seconds, from the file's own bar lines."""
    return score.meter.beat_in_bar(score.tempo.s_to_tick(t_s))


__all__ = ["MeterMap", "Score", "TempoMap", "load_midi", "notated_bar_position"]
