"""The ``gunbu.music/1`` analysis: the one object every later stage reads.

Counts are the unit of choreography; :meth:`MusicAnalysis.count_to_s` is the one place where counts
become seconds (STYLE: one place that converts counts to seconds).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from typing import Any

from gunbu.errors import DataError

FORMAT = "gunbu.music/1"
SECTION_LABELS = ("intro", "A", "B", "C", "chorus", "bridge", "interlude", "outro")
ACCENT_KINDS = ("cymbal", "velocity", "pitch_high", "pitch_low", "density_up", "density_down", "ending")


@dataclass(frozen=True)
class Eight:
    start_count: int
    start_s: float


@dataclass(frozen=True)
class Section:
    label: str
    start_s: float
    end_s: float
    start_count: int
    end_count: int  # exclusive

    @property
    def n_counts(self) -> int:
        return self.end_count - self.start_count


@dataclass(frozen=True)
class Accent:
    t_s: float
    count: int
    kinds: tuple[str, ...]
    strength: float


@dataclass(frozen=True)
class Repetition:
    unit_counts: int  # 4 or 8
    part: str  # rhythm | melody
    occurrences: tuple[int, ...]  # start counts of each repeat
    hits: tuple[float, ...] = ()  # onset offsets (counts) inside one unit


@dataclass(frozen=True)
class MusicAnalysis:
    duration_s: float
    tempo_bpm: float
    counts_s: tuple[float, ...]
    downbeats_s: tuple[float, ...]
    eights: tuple[Eight, ...]
    sections: tuple[Section, ...]
    accents: tuple[Accent, ...]
    repetitions: tuple[Repetition, ...]
    intensity: tuple[float, ...]
    title: str = ""
    source: str = ""
    # The song's drive, 0..1, comparable across songs (gunbu.music.drive): the share of counts a drum
    # kit plays; None where it is not known (shows written before it existed). ``intensity`` is relative
    # to the song's own loudest moment, so it cannot tell a piano ballad from a dance track.
    drive: float | None = None
    extra: dict[str, Any] = field(default_factory=dict, compare=False, hash=False)

    @property
    def n_counts(self) -> int:
        return len(self.counts_s)

    def count_to_s(self, count: float) -> float:
        """Seconds of a (fractional) count; interpolated inside the grid, extrapolated outside."""
        c = self.counts_s
        n = len(c)
        if n == 0:
            return float(count) * 60.0 / self.tempo_bpm
        if n == 1:
            return c[0] + float(count) * 60.0 / self.tempo_bpm
        i = int(count // 1)
        if i < 0:
            return c[0] + (c[1] - c[0]) * float(count)
        if i >= n - 1:
            return c[-1] + (c[-1] - c[-2]) * (float(count) - (n - 1))
        frac = float(count) - i
        return c[i] + (c[i + 1] - c[i]) * frac

    def s_to_count(self, t_s: float) -> float:
        """Fractional count of a time in seconds (inverse of :meth:`count_to_s`)."""
        c = self.counts_s
        n = len(c)
        if n < 2:
            return (t_s - (c[0] if n else 0.0)) * self.tempo_bpm / 60.0
        if t_s <= c[0]:
            return (t_s - c[0]) / (c[1] - c[0])
        if t_s >= c[-1]:
            return (n - 1) + (t_s - c[-1]) / (c[-1] - c[-2])
        i = bisect.bisect_right(c, t_s) - 1
        return i + (t_s - c[i]) / (c[i + 1] - c[i])

    def section_at(self, count: float) -> Section:
        for s in self.sections:
            if s.start_count <= count < s.end_count:
                return s
        return self.sections[-1]

    def to_dict(self) -> dict[str, Any]:
        """The ``gunbu.music/1`` document (floats unrounded; writers round)."""
        return {
            "format": FORMAT,
            "title": self.title,
            "source": self.source,
            "duration_s": self.duration_s,
            "tempo_bpm": self.tempo_bpm,
            "counts_s": list(self.counts_s),
            "downbeats_s": list(self.downbeats_s),
            "eights": [{"start_count": e.start_count, "start_s": e.start_s} for e in self.eights],
            "sections": [
                {
                    "label": s.label,
                    "start_s": s.start_s,
                    "end_s": s.end_s,
                    "start_count": s.start_count,
                    "end_count": s.end_count,
                }
                for s in self.sections
            ],
            "accents": [
                {"t_s": a.t_s, "count": a.count, "kinds": list(a.kinds), "strength": a.strength}
                for a in self.accents
            ],
            "repetitions": [
                {
                    "unit_counts": r.unit_counts,
                    "part": r.part,
                    "occurrences": list(r.occurrences),
                    "hits": list(r.hits),
                }
                for r in self.repetitions
            ],
            "intensity": list(self.intensity),
            **({} if self.drive is None else {"drive": self.drive}),
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> MusicAnalysis:
        if d.get("format") != FORMAT:
            raise DataError(f"not a {FORMAT} document (format is {d.get('format')!r})")
        return cls(
            duration_s=float(d["duration_s"]),
            tempo_bpm=float(d["tempo_bpm"]),
            counts_s=tuple(float(x) for x in d["counts_s"]),
            downbeats_s=tuple(float(x) for x in d["downbeats_s"]),
            eights=tuple(Eight(int(e["start_count"]), float(e["start_s"])) for e in d["eights"]),
            sections=tuple(
                Section(
                    s["label"],
                    float(s["start_s"]),
                    float(s["end_s"]),
                    int(s["start_count"]),
                    int(s["end_count"]),
                )
                for s in d["sections"]
            ),
            accents=tuple(
                Accent(float(a["t_s"]), int(a["count"]), tuple(a["kinds"]), float(a["strength"]))
                for a in d["accents"]
            ),
            repetitions=tuple(
                Repetition(
                    int(r["unit_counts"]),
                    r["part"],
                    tuple(int(o) for o in r["occurrences"]),
                    tuple(float(h) for h in r.get("hits", ())),
                )
                for r in d["repetitions"]
            ),
            intensity=tuple(float(x) for x in d["intensity"]),
            title=d.get("title", ""),
            source=d.get("source", ""),
            drive=None if d.get("drive") is None else float(d["drive"]),
        )
