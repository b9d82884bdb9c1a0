"""What each section of the music asks of the dancers (METHOD §3.2): accents, repetitions, intensity.

This is the planner's reading of the :class:`MusicAnalysis`, before any move or dancer is chosen:
which accents are close together (and so go to individuals or groups), which repetition becomes a
canon chain or a drum-linked move, how energetic the moves should be and whether the legs or the
arms carry the section (which decides the formation shapes, METHOD §3.3).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gunbu.choreo.rules import Rules
from gunbu.music.model import Accent, MusicAnalysis, Repetition, Section


@dataclass(frozen=True)
class SectionTexture:
    index: int
    section: Section
    start_count: int  # the part of the section this texture covers (a long section is split in two)
    end_count: int
    intensity: float  # mean intensity of the counts, 0..1
    energy: float  # the energy the moves should have, 0..1
    focus: str  # lower | upper: METHOD §3.3(1)/(2)
    far_accents: tuple[Accent, ...]  # METHOD §3.2(1): (almost) everyone gets the same move
    close_accents: tuple[Accent, ...]  # every 2 or 4 counts: individuals or groups
    canon: Repetition | None  # METHOD §3.2(2): the repeated phrase passed along the dancers
    canon_starts: tuple[int, ...]
    drum: Repetition | None  # METHOD §4.2 song 2: moves whose hits follow the drum pattern
    drum_starts: tuple[int, ...]
    ending: Accent | None  # METHOD §3.2(1): the end of the song is an accent (finishing pose)
    # Gunbu (issue 18 item 4, mood): a part quieter than the song's median count is calm: no jumps
    # travel into it.
    calm: bool = False

    @property
    def label(self) -> str:
        return self.section.label

    @property
    def n_counts(self) -> int:
        return self.end_count - self.start_count


def key_accents(music: MusicAnalysis, min_strength: float) -> list[Accent]:
    """Accents strong enough for a key motion, one per count (the strongest), in time order."""
    best: dict[int, Accent] = {}
    for a in music.accents:
        if a.strength < min_strength or not 0 <= a.count < music.n_counts:
            continue
        if a.count not in best or a.strength > best[a.count].strength:
            best[a.count] = a
    return [best[c] for c in sorted(best)]


def close_accent_counts(accents: list[Accent], close_gap_counts: int) -> set[int]:
    """Counts of the accents that have a neighbour within ``close_gap_counts`` (METHOD §3.2(1))."""
    counts = [a.count for a in accents]
    close: set[int] = set()
    for i, c in enumerate(counts):
        prev_gap = c - counts[i - 1] if i > 0 else None
        next_gap = counts[i + 1] - c if i + 1 < len(counts) else None
        if (prev_gap is not None and prev_gap <= close_gap_counts) or (
            next_gap is not None and next_gap <= close_gap_counts
        ):
            close.add(c)
    return close


def intensity_rank(intensity: np.ndarray, level: float) -> float:
    """Where ``level`` sits among the song's counts, 0..1 (mid-rank: ties count half)."""
    if intensity.size == 0:
        return 0.5
    same = np.isclose(intensity, level, atol=1e-6)
    return float(((intensity < level) & ~same).mean() + 0.5 * same.mean())


def section_energy(intensity: np.ndarray, start: int, end: int, rules: Rules) -> tuple[float, float]:
    """(mean intensity, move energy) of counts [start, end): the absolute level blended with its rank."""
    if intensity.size == 0:
        return 0.5, 0.5
    seg = intensity[start:end] if end > start else intensity[start : start + 1]
    mean = float(seg.mean()) if seg.size else float(intensity.mean())
    rank = intensity_rank(intensity, mean)
    w = rules.energy.absolute_weight
    energy = w * mean + (1.0 - w) * rank
    return mean, float(np.clip(energy, rules.energy.min_energy, rules.energy.max_energy))


def _starts_inside(rep: Repetition, start: int, end: int) -> tuple[int, ...]:
    return tuple(o for o in rep.occurrences if start <= o and o + rep.unit_counts <= end)


def _pick_repetitions(
    music: MusicAnalysis, start: int, end: int, focus: str
) -> tuple[Repetition | None, tuple[int, ...], Repetition | None, tuple[int, ...]]:
    """The one repetition the section shows: a canon (melody) or a drum-linked move (rhythm with hits)."""
    drum: tuple[Repetition, tuple[int, ...]] | None = None
    canon: tuple[Repetition, tuple[int, ...]] | None = None
    for rep in music.repetitions:
        starts = _starts_inside(rep, start, end)
        # METHOD §3.2(2): a repetition is a unit heard again; inside the section it must come twice.
        if len(starts) < 2:
            continue
        if rep.part == "rhythm" and len(rep.hits) >= 2:
            if drum is None or len(starts) > len(drum[1]):
                drum = (rep, starts)
        elif canon is None or len(starts) > len(canon[1]):
            canon = (rep, starts)
    if drum and canon:
        # One texture per section: the one heard more often; on a tie the legs take the drums.
        if len(drum[1]) > len(canon[1]) or (len(drum[1]) == len(canon[1]) and focus == "lower"):
            canon = None
        else:
            drum = None
    return (
        canon[0] if canon else None,
        canon[1] if canon else (),
        drum[0] if drum else None,
        drum[1] if drum else (),
    )


def split_points(section: Section, music: MusicAnalysis, long_counts: int) -> list[int]:
    """Where a section is cut into formation parts: its start, and the middle eight of a long one."""
    points = [section.start_count]
    if long_counts > 0 and section.n_counts >= long_counts:
        mid = section.start_count + section.n_counts // 2
        eights = [
            e.start_count for e in music.eights if section.start_count < e.start_count < section.end_count
        ]
        if eights:
            mid = min(eights, key=lambda c: (abs(c - mid), c))
        points.append(mid)
    return points


def section_calm(intensity: np.ndarray, section: Section) -> bool:
    """A section quieter than the song's median count (issue 18 item 4: no jumps travel into it)."""
    seg = intensity[section.start_count : section.end_count]
    return bool(seg.size) and float(seg.mean()) < float(np.median(intensity))


def calm_between(intensity: np.ndarray, sections: Sequence[Section], a: int, b: int) -> bool:
    """Whether a section quieter than the song's median count overlaps counts [a, b] (its end too)."""
    return any(section_calm(intensity, s) for s in sections if s.start_count <= b and s.end_count > a)


def read_textures(music: MusicAnalysis, rules: Rules) -> list[SectionTexture]:
    """One texture per section (two for a long section), covering counts 0..n_counts in order."""
    intensity = np.asarray(music.intensity, dtype=float)
    accents = key_accents(music, rules.accents.min_strength)
    close = close_accent_counts(accents, rules.accents.close_gap_counts)
    long_counts = rules.structure.split_long_sections_counts
    repeat_canon = rules.repetition.returning_sections_in_canon
    hooks = set(rules.structure.repeat_labels)
    heard: set[str] = set()
    previous = None
    out: list[SectionTexture] = []
    for section in music.sections:
        # A section heard again is a repetition (METHOD §3.2(2)). The hook (chorus) returning after other
        # music keeps its choreography; a chorus straight after a chorus is the music repeating itself.
        again = section.label == previous or section.label not in hooks
        returning = section.label in heard and again and section.label not in ("intro", "outro")
        heard.add(section.label)
        previous = section.label
        pts = split_points(section, music, long_counts)
        bounds = [*pts, section.end_count]
        for start, end in zip(bounds[:-1], bounds[1:], strict=True):
            mean, energy = section_energy(intensity, start, end, rules)
            rank = intensity_rank(intensity, mean)
            focus = "lower" if rank >= rules.energy.lower_body_from_rank else "upper"
            inside = [a for a in accents if start <= a.count < end]
            ending = next((a for a in inside if "ending" in a.kinds), None)
            # The finishing pose takes the song's last counts; an "ending" accent heard earlier (the last
            # crash before a fade) is met like any other accent.
            plain = [
                a
                for a in inside
                if "ending" not in a.kinds or a.count < music.n_counts - rules.structure.finish_counts
            ]
            canon, canon_starts, drum, drum_starts = _pick_repetitions(music, start, end, focus)
            if repeat_canon and returning and canon is None:
                # Gunbu, after METHOD §3.2(2): a section heard again is a repetition too; pass its
                # eights along the dancers so the audience sees the music return (the chorus hook
                # keeps its own choreography instead). A drum groove in it keeps its own counts.
                taken = {o + i for o in drum_starts for i in range(drum.unit_counts)} if drum else set()
                eights = tuple(
                    e.start_count
                    for e in music.eights
                    if start <= e.start_count <= end - 8
                    and not taken & set(range(e.start_count, e.start_count + 8))
                )
                if len(eights) >= 2:
                    canon, canon_starts = Repetition(8, "section", eights, ()), eights
            out.append(
                SectionTexture(
                    index=len(out),
                    section=section,
                    start_count=start,
                    end_count=end,
                    intensity=mean,
                    energy=energy,
                    focus=focus,
                    far_accents=tuple(a for a in plain if a.count not in close),
                    close_accents=tuple(a for a in plain if a.count in close),
                    canon=canon,
                    canon_starts=canon_starts,
                    drum=drum,
                    drum_starts=drum_starts,
                    ending=ending,
                    calm=section_calm(intensity, section),
                )
            )
    return out
