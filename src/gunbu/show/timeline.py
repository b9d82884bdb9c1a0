"""The moves as the baker reads them: sources, the pieces of a dancer's song, and one timeline.

Every show frame is read at its own song count: the frame's position inside the slot's move (looped
when the slot is longer than the move, cut when shorter) gives a fractional source frame, and the
pose there is METHOD eq. (4), :func:`lerp_rotations`. Travel moves are first deformed to each
dancer's own distance by :mod:`gunbu.motion.travel`. See :mod:`gunbu.show.bake` for the whole bake.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gunbu.choreo.model import Plan, TransitionSpan
from gunbu.errors import DataError, InputError
from gunbu.motion import Clip, Library
from gunbu.motion.travel import TravelPlan, deform, plan_travel
from gunbu.stage import Transition

# Travel displacements shorter than this are danced on the spot (the projection below needs a length).
MIN_TRAVEL_M = 1e-3


# -- reading poses ----------------------------------------------------------------------------------


def lerp_rotations(q0: np.ndarray, q1: np.ndarray, a: np.ndarray) -> np.ndarray:
    """METHOD eq. (4) on quaternions: (1 − a) q0 + a q1 per frame, q1 in q0's hemisphere, renormalised.

    ``q0``, ``q1`` (M, J, 4), ``a`` (M,) the weight of ``q1``. Between neighbouring frames of a move
    (a few degrees apart at 30 fps) this is the slerp to well under a hundredth of a degree (tested).
    """
    # The weight of q1 carries its sign (hemisphere), so the blend is one multiply-add per component.
    w1 = np.where(np.einsum("mjk,mjk->mj", q0, q1) < 0, -a[:, None], a[:, None])[..., None]
    q = q0 * (1.0 - a)[:, None, None]
    q += w1 * q1
    q /= np.sqrt(np.einsum("mjk,mjk->mj", q, q))[..., None]
    return q


def smoothstep(u: np.ndarray) -> np.ndarray:
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


# -- sources: the moves as the baker reads them ------------------------------------------------------


@dataclass(frozen=True)
class Source:
    """A move ready to read: root x/z as an offset from the dancer's place, one loop of ``loop_counts``."""

    rotations: np.ndarray  # (S, J, 4)
    root: np.ndarray  # (S, 3)
    loop_counts: float
    progress: np.ndarray | None = None  # travel: progress 0..1 along the displacement per frame
    contacts: np.ndarray | None = None  # (S, 2) planted feet as captured; None: not known


def _stationary_source(clip: Clip, contacts: np.ndarray | None = None) -> Source:
    """A move danced on the spot: its net x/z drift taken out, so every loop starts and ends on the spot."""
    root = clip.root_pos.copy()
    s = np.linspace(0.0, 1.0, clip.n_frames)[:, None]
    root[:, [0, 2]] -= root[0, [0, 2]] + s * (root[-1, [0, 2]] - root[0, [0, 2]])
    return Source(np.asarray(clip.rotations, dtype=float), root, float(clip.counts), contacts=contacts)


def _travel_source(clip: Clip, displacement: np.ndarray) -> Source:
    """A deformed travel move split into progress along ``displacement`` and the sideways sway."""
    d = np.asarray(displacement, dtype=float)
    rel = clip.root_pos[:, [0, 2]] - clip.root_pos[0, [0, 2]]
    progress = np.maximum.accumulate(np.clip(rel @ d / float(d @ d), 0.0, 1.0))  # never back along the path
    progress = (progress - progress[0]) / max(progress[-1] - progress[0], 1e-9)
    root = clip.root_pos.copy()
    root[:, [0, 2]] = rel - progress[:, None] * d
    # The travel deformation has placed the steps' feet itself: the foot lock leaves them be.
    no_lock = np.zeros((clip.n_frames, 2), dtype=bool)
    return Source(np.asarray(clip.rotations, dtype=float), root, float(clip.counts), progress, no_lock)


class Sources:
    """Library moves as sources, cached by name (every dancer shares them); travel sources per dancer."""

    def __init__(self, library: Library, tempo_bpm: float, fps: int) -> None:
        self.library, self.tempo_bpm, self.fps = library, float(tempo_bpm), int(fps)
        self._cache: dict[str, Source] = {}
        self._travel_cache: dict[tuple[object, ...], Source] = {}
        self._plans: dict[tuple[str, int], TravelPlan] = {}

    def clip(self, name: str) -> Clip:
        if name not in self.library:
            raise InputError(
                f"the plan uses move {name!r}, which is not in the move library; "
                "give the same --library that planned it"
            )
        return self.library.get(name)

    def stationary(self, name: str) -> Source:
        if name not in self._cache:
            self._cache[name] = _stationary_source(self.clip(name), self.library.contacts(name))
        return self._cache[name]

    def travelling(self, name: str, counts: int, displacement: np.ndarray) -> Source:
        # Dancers covering the same way (a whole line shifting) share one deformation (to the millimetre),
        # and everyone travelling with the same move for the same counts shares its looped steps:
        # deform(plan_travel(...)) is gunbu.motion.travel, planned once per move and slot length.
        key = (name, counts, *np.round(np.asarray(displacement, dtype=float), 3))
        if key not in self._travel_cache:
            if (name, counts) not in self._plans:
                self._plans[(name, counts)] = plan_travel(self.clip(name), counts, self.tempo_bpm, self.fps)
            moved = deform(self._plans[(name, counts)], displacement)
            self._travel_cache[key] = _travel_source(moved, displacement)
        return self._travel_cache[key]


@dataclass(frozen=True)
class Piece:
    start_count: int
    end_count: int
    source: Source
    travel: tuple[Transition, float, float] | None = None  # (transition, u_start, u_end)


def _transition_for(plan: Plan, start: int, end: int) -> TransitionSpan | None:
    for t in plan.transitions:
        if t.start_count <= start and end <= t.end_count and t.end_count > t.start_count:
            return t
    return None


def pieces_of(plan: Plan, dancer: int, sources: Sources) -> list[Piece]:
    slots = plan.slots_for(dancer)
    if not slots:
        raise DataError(f"the plan has no moves for dancer {dancer + 1}")
    pieces: list[Piece] = []
    expected = 0
    for s in slots:
        if s.start_count != expected or s.end_count <= s.start_count:
            raise DataError(
                f"dancer {dancer + 1}'s moves do not tile the song: {s.move} covers counts "
                f"{s.start_count}-{s.end_count} after count {expected}"
            )
        expected = s.end_count
        tags = sources.clip(s.move).tags
        trans = (
            _transition_for(plan, s.start_count, s.end_count)
            if (tags.travels or s.role == "travel")
            else None
        )
        if trans is not None:
            span = float(trans.end_count - trans.start_count)
            u0 = (s.start_count - trans.start_count) / span
            u1 = (s.end_count - trans.start_count) / span
            ends = np.asarray(trans.transition.position(np.array([u0, u1])), dtype=float)[:, dancer]
            disp = ends[1] - ends[0]
            if np.linalg.norm(disp) >= MIN_TRAVEL_M:
                src = sources.travelling(s.move, int(s.end_count - s.start_count), disp)
                pieces.append(Piece(s.start_count, s.end_count, src, (trans.transition, u0, u1)))
                continue
        pieces.append(Piece(s.start_count, s.end_count, sources.stationary(s.move)))
    return pieces


def source_positions(pieces: list[Piece], piece: np.ndarray, local: np.ndarray) -> np.ndarray:
    """Fractional source frame of each (piece, local count): looped for moves shorter than their slot."""
    loop = np.array([p.source.loop_counts for p in pieces])[piece]
    frames = np.array([p.source.rotations.shape[0] - 1 for p in pieces], dtype=float)[piece]
    lp = np.mod(local, loop)
    # The end of a slot that holds whole loops is the end of the move, not its start again.
    at_end = (lp < 1e-9) & (local > 1e-9)
    lp = np.where(at_end, loop, lp)
    return lp * frames / loop


class Timeline:
    """All of a dancer's sources end to end, so every frame is read in one vectorised step."""

    def __init__(self, pieces: list[Piece]) -> None:
        self.pieces = pieces
        uniq: dict[int, int] = {}
        blocks_rot: list[np.ndarray] = []
        blocks_root: list[np.ndarray] = []
        offsets: list[int] = []
        sizes: list[int] = []
        total = 0
        self.block = np.empty(len(pieces), dtype=int)
        for i, p in enumerate(pieces):
            key = id(p.source)
            if key not in uniq:
                uniq[key] = len(offsets)
                blocks_rot.append(p.source.rotations)
                blocks_root.append(p.source.root)
                offsets.append(total)
                sizes.append(p.source.rotations.shape[0])
                total += p.source.rotations.shape[0]
            self.block[i] = uniq[key]
        self.rotations = np.concatenate(blocks_rot)
        self.root = np.concatenate(blocks_root)
        first: dict[int, Source] = {}
        for p in pieces:
            first.setdefault(id(p.source), p.source)
        sources = list(first.values())
        self.contacts = np.concatenate(
            [s.contacts if s.contacts is not None else np.zeros((len(s.root), 2), bool) for s in sources]
        )
        self.known = np.concatenate([np.full(len(s.root), s.contacts is not None) for s in sources])
        self.offset = np.array(offsets)[self.block]
        self.size = np.array(sizes)[self.block]

    def read(self, piece: np.ndarray, local: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rotations (M, J, 4) and roots (M, 3) at each (piece, local count), eq. (4) per frame."""
        a, g, g1 = self._frames(piece, local)
        q = lerp_rotations(self.rotations[g], self.rotations[g1], a)
        root = (1.0 - a[:, None]) * self.root[g] + a[:, None] * self.root[g1]
        return q, root

    def read_root(self, piece: np.ndarray, local: np.ndarray) -> np.ndarray:
        """The roots of :meth:`read` alone (the same numbers, without the rotations' work)."""
        a, g, g1 = self._frames(piece, local)
        root: np.ndarray = (1.0 - a[:, None]) * self.root[g] + a[:, None] * self.root[g1]
        return root

    def _frames(self, piece: np.ndarray, local: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The weight of the later source frame and the two frames each (piece, local count) reads."""
        src = source_positions(self.pieces, piece, local)
        size = self.size[piece]
        p = np.clip(src, 0.0, size - 1)
        j = np.minimum(np.floor(p).astype(int), np.maximum(size - 2, 0))
        a = p - j
        g = self.offset[piece] + j
        g1 = np.where(size > 1, g + 1, g)
        return a, g, g1

    def planted(self, piece: np.ndarray, local: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The captured contact labels at the nearest source frame (M, 2), and where they are known (M,)."""
        src = source_positions(self.pieces, piece, local)
        g = self.offset[piece] + np.clip(np.rint(src).astype(int), 0, self.size[piece] - 1)
        return self.contacts[g], self.known[g]
