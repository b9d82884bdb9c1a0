"""The plan: every dancer's timeline of moves, the formation timeline, the transitions and the reasons.

Counts are the unit throughout (``end_count`` exclusive). A dancer stands in the formation of the
:class:`FormationSpan` covering a count and moves along the :class:`TransitionSpan`'s paths between
them (METHOD §3.4: everybody travels in the same counts).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from gunbu.choreo.explain import explain_plan
from gunbu.music.model import MusicAnalysis
from gunbu.stage import Formation, Stage, Transition

ROLES = ("unison", "individual", "group", "canon", "travel", "fill", "accent")
# Roles that mean "not everybody does the same thing here" (METHOD §3.2: individuals, groups, canon).
SPLIT_ROLES = frozenset({"individual", "group", "canon"})
# Roles of key motions, the moves decided from the music features (METHOD §3.1 step 2).
KEY_ROLES = frozenset({"accent", "individual", "group", "canon", "unison"})
# Where a slot came from: the planner's steps, a returning hook's copy of its first time
# (gunbu.choreo.hooks) or a user's pin (gunbu.choreo.pins). Internal to the plan (not in show.json).
Origin = Literal["plan", "hook", "pin"]


@dataclass(frozen=True)
class MoveSlot:
    dancer: int  # 0-based
    move: str
    start_count: int
    end_count: int  # exclusive
    role: str
    reason: str = ""
    origin: Origin = "plan"
    level: str = "standing"  # the move's level (standing | low | floor), set when the plan is done

    @property
    def n_counts(self) -> int:
        return self.end_count - self.start_count


@dataclass(frozen=True)
class FormationSpan:
    """The dancers stand in ``formation`` during [start, end); ``formation.positions[k]`` is dancer k's place."""

    start_count: int
    end_count: int
    formation: Formation
    reason: str = ""
    featured: tuple[int, ...] = ()  # dancers (0-based) stepping out of the group, which frames them

    @property
    def positions(self) -> np.ndarray:
        return np.asarray(self.formation.positions, dtype=float)

    @property
    def n_counts(self) -> int:
        return self.end_count - self.start_count


@dataclass(frozen=True)
class TransitionSpan:
    """The dancers travel during [start, end) and stand in the next formation at ``end``."""

    start_count: int
    end_count: int
    travel_move: str
    transition: Transition
    reason: str = ""
    # How they travel: the travel move's stepping family (walk, step_touch, slide, jump; issue 19)
    # or, for an authored move, its travel kind. Empty: read from the move's name (jump_…, walk_…).
    travel_kind: str = ""

    @property
    def kind(self) -> str:
        return self.travel_kind or self.travel_move.split("_", 1)[0]

    @property
    def n_counts(self) -> int:
        return self.end_count - self.start_count


@dataclass(frozen=True)
class Decision:
    """Why something is in the plan: the rule, the music feature behind it, the dancers concerned."""

    start_count: int
    end_count: int
    rule: str  # e.g. accent_unison, accent_split, canon, drum_pattern, formation, travel, finish, hook
    reason: str
    dancers: tuple[int, ...] = ()


@dataclass(frozen=True)
class PinNote:
    """What one pin of the user's edits (``gunbu.edits/1``) decided: ``ref`` names the pin
    (``formations[1]``), ``formations`` the starts of the formations it placed, ``moves`` the
    (dancer, start) of the moves it put (dancers 0-based)."""

    ref: str
    kind: str  # formation | move | featured | unison | section
    start_count: int
    end_count: int
    dancers: tuple[int, ...]
    what: str
    formations: tuple[int, ...] = ()
    moves: tuple[tuple[int, int], ...] = ()


@dataclass
class Plan:
    n_dancers: int
    music: MusicAnalysis
    stage: Stage
    seed: int
    slots: list[MoveSlot]
    formations: list[FormationSpan]
    transitions: list[TransitionSpan]
    decisions: list[Decision] = field(default_factory=list)
    style: tuple[str, ...] = ()  # the genres of the captured library danced (issue 19); () for authored moves
    pins: list[PinNote] = field(default_factory=list)  # empty without edits
    names: dict[int, str] = field(default_factory=dict)  # dancer (0-based) -> the user's name for them
    _by_dancer: dict[int, list[MoveSlot]] = field(default_factory=dict, init=False, repr=False, compare=False)
    _starts: dict[int, list[int]] = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def n_counts(self) -> int:
        return self.music.n_counts

    def slots_for(self, dancer: int) -> list[MoveSlot]:
        """Dancer ``dancer``'s slots in time order (they tile counts 0 .. n_counts)."""
        if not self._by_dancer:
            by: dict[int, list[MoveSlot]] = {k: [] for k in range(self.n_dancers)}
            for s in self.slots:
                by.setdefault(s.dancer, []).append(s)
            for lst in by.values():
                lst.sort(key=lambda s: s.start_count)
            self._by_dancer = by
            self._starts = {k: [s.start_count for s in lst] for k, lst in by.items()}
        return list(self._by_dancer.get(dancer, []))

    def slot_at(self, dancer: int, count: int) -> MoveSlot | None:
        if not self._by_dancer:
            self.slots_for(dancer)
        slots = self._by_dancer.get(dancer, [])
        i = bisect.bisect_right(self._starts.get(dancer, []), count) - 1
        if 0 <= i < len(slots) and slots[i].start_count <= count < slots[i].end_count:
            return slots[i]
        return None

    def positions(self, count: float) -> np.ndarray:
        """Every dancer's floor position ``(N, 2)`` [x, z] at a (fractional) count."""
        for t in self.transitions:
            if t.start_count <= count < t.end_count:
                u = (float(count) - t.start_count) / max(1, t.end_count - t.start_count)
                return np.asarray(t.transition.position(u), dtype=float)
        spans = self.formations
        for f in spans:
            if f.start_count <= count < f.end_count:
                return f.positions.copy()
        if not spans:
            return np.zeros((self.n_dancers, 2))
        # Past the last count (or before the first): the nearest formation.
        if count >= spans[-1].end_count:
            return spans[-1].positions.copy()
        return spans[0].positions.copy()

    def position(self, dancer: int, count: float) -> tuple[float, float]:
        p = self.positions(count)[dancer]
        return float(p[0]), float(p[1])

    def formation_at(self, count: float) -> FormationSpan | None:
        for f in self.formations:
            if f.start_count <= count < f.end_count:
                return f
        return None

    def explain(self) -> str:
        """The ``--explain`` timeline (:func:`gunbu.choreo.explain.explain_plan`)."""
        return explain_plan(self)

    def summary(self) -> dict[str, Any]:
        """A few numbers about the plan (for benchmarks and the CLI)."""
        roles: dict[str, int] = {}
        for s in self.slots:
            roles[s.role] = roles.get(s.role, 0) + s.n_counts
        return {
            "n_dancers": self.n_dancers,
            "n_counts": self.n_counts,
            "formations": len(self.formations),
            "transitions": len(self.transitions),
            "role_counts": dict(sorted(roles.items())),
        }
