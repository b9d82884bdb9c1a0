"""Baking the plan into per-dancer animation at the show frame rate.

Every show frame ``f`` (at ``f / fps`` s) is read at its own song count, ``music.s_to_count``, so a
song whose tempo drifts keeps each move on its counts: the frame's position inside the slot's move
(looped when the slot is longer than the move, cut when shorter) gives a fractional source frame,
and the pose there is METHOD eq. (4) — the joint angles linearly interpolated between the two
neighbouring source frames (on quaternion components, same hemisphere, renormalised: at 30 fps
neighbours are close, where this equals the slerp to well under a hundredth of a degree).

Travel moves are first deformed to each dancer's own distance by :func:`gunbu.motion.travel`
(METHOD §3.4: same move, same counts, bigger steps for a longer way). The hips' floor position is the
dancer's place from the plan (``plan.positions``) plus the move's own sway; during a travel move it
is the transition's collision-checked path (``Transition.position(u)``) driven by the move's own
progress, so planted feet do not slide. Moves face the audience (+z) unless they turn themselves.

Joins are blended (METHOD §3.6): over the first half count of a move the pose eases from the last
pose of the move before (smoothstep, the window of :mod:`gunbu.motion.blend`). Finally a frame
whose lowest sole dips below the floor is lifted onto it (joins can dip a heel by millimetres).

Frames: ``n_frames = ceil(duration_s · fps) + 1``, so the last frame is at or just after the end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from gunbu.choreo.model import Plan, TransitionSpan
from gunbu.errors import DataError, InputError
from gunbu.motion import SKELETON, Clip, Library, Skeleton
from gunbu.motion.blend import DEFAULT_BLEND_COUNTS, angular_velocity, inertialize
from gunbu.motion.footlock import lock_feet
from gunbu.motion.ik import soles_of
from gunbu.motion.travel import TravelPlan, deform, plan_travel
from gunbu.show.spacing import keep_bodies_apart, keep_on_stage
from gunbu.stage import Transition

# Travel displacements shorter than this are danced on the spot (the projection below needs a length).
MIN_TRAVEL_M = 1e-3


@dataclass(frozen=True)
class BakedShow:
    """Every dancer's animation at ``fps``: frame ``f`` is at ``times_s[f] = f / fps``.

    ``root_pos`` (N, F, 3) is the hips position in stage space (metres), ``rotations`` (N, F, J, 4)
    the local joint rotations (xyzw) of :data:`gunbu.motion.SKELETON`, ``energy_per_count``
    (n_counts,) the mean joint speed (m/s) over dancers, joints and the frames of each count,
    ``frame_counts`` (F,) the song count of every frame (fractional).
    """

    fps: int
    times_s: np.ndarray
    root_pos: np.ndarray
    rotations: np.ndarray
    energy_per_count: np.ndarray
    frame_counts: np.ndarray | None = None
    planted: np.ndarray | None = None  # (N, F, 2) feet planted: the moves' contact labels, else sole height
    _joint_cache: dict[int, np.ndarray] = field(default_factory=dict, repr=False, compare=False)

    @property
    def n_frames(self) -> int:
        return int(self.times_s.shape[0])

    @property
    def n_dancers(self) -> int:
        return int(self.root_pos.shape[0])

    def joint_positions(self, dancer: int) -> np.ndarray:
        """Global joint positions (F, J, 3) of the 0-based ``dancer``."""
        if dancer not in self._joint_cache:
            self._joint_cache[dancer] = SKELETON.fk(self.root_pos[dancer], self.rotations[dancer])
        return self._joint_cache[dancer]


def frame_count(duration_s: float, fps: int) -> int:
    """Frames of a show: both ends included, the last at or after the end of the song."""
    return int(math.ceil(duration_s * fps - 1e-9)) + 1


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


# -- forward kinematics for the floor and the energy ------------------------------------------------


def joint_positions_and_soles(
    skeleton: Skeleton, root: np.ndarray, rot: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Global joint positions (F, J, 3) and the lowest sole height per frame (F,)."""
    pos, glob = skeleton.fk_matrices(root, rot)
    return pos, soles_of(skeleton, pos, glob)[..., 1].min(axis=(1, 2))


def energy_per_count(joints: np.ndarray, fps: int, frame_counts: np.ndarray, n_counts: int) -> np.ndarray:
    """Mean joint speed (m/s) over dancers and joints in each count; (n_counts,)."""
    if joints.shape[1] < 2 or n_counts == 0:
        return np.zeros(n_counts)
    # One dancer at a time: the (N, F, J, 3) difference of a whole show would be a large temporary.
    speed = np.zeros(joints.shape[1] - 1)
    for dancer in joints:
        step = dancer[1:] - dancer[:-1]
        speed += np.sqrt(np.einsum("fjk,fjk->fj", step, step)).sum(axis=1)
    speed *= fps / (joints.shape[0] * joints.shape[2])  # (F-1,) mean over dancers and joints
    mid = 0.5 * (frame_counts[1:] + frame_counts[:-1])
    idx = np.floor(mid).astype(int)
    ok = (idx >= 0) & (idx < n_counts)
    total = np.bincount(idx[ok], weights=speed[ok], minlength=n_counts)
    hits = np.bincount(idx[ok], minlength=n_counts)
    return np.where(hits > 0, total / np.maximum(hits, 1), 0.0)


# -- sources: the moves as the baker reads them ------------------------------------------------------


@dataclass(frozen=True)
class _Source:
    """A move ready to read: root x/z as an offset from the dancer's place, one loop of ``loop_counts``."""

    rotations: np.ndarray  # (S, J, 4)
    root: np.ndarray  # (S, 3)
    loop_counts: float
    progress: np.ndarray | None = None  # travel: progress 0..1 along the displacement per frame
    contacts: np.ndarray | None = None  # (S, 2) planted feet as captured; None: not known


def _stationary_source(clip: Clip, contacts: np.ndarray | None = None) -> _Source:
    """A move danced on the spot: its net x/z drift taken out, so every loop starts and ends on the spot."""
    root = clip.root_pos.copy()
    s = np.linspace(0.0, 1.0, clip.n_frames)[:, None]
    root[:, [0, 2]] -= root[0, [0, 2]] + s * (root[-1, [0, 2]] - root[0, [0, 2]])
    return _Source(np.asarray(clip.rotations, dtype=float), root, float(clip.counts), contacts=contacts)


def _travel_source(clip: Clip, displacement: np.ndarray) -> _Source:
    """A deformed travel move split into progress along ``displacement`` and the sideways sway."""
    d = np.asarray(displacement, dtype=float)
    rel = clip.root_pos[:, [0, 2]] - clip.root_pos[0, [0, 2]]
    progress = np.maximum.accumulate(np.clip(rel @ d / float(d @ d), 0.0, 1.0))  # never back along the path
    progress = (progress - progress[0]) / max(progress[-1] - progress[0], 1e-9)
    root = clip.root_pos.copy()
    root[:, [0, 2]] = rel - progress[:, None] * d
    # The travel deformation has placed the steps' feet itself: the foot lock leaves them be.
    no_lock = np.zeros((clip.n_frames, 2), dtype=bool)
    return _Source(np.asarray(clip.rotations, dtype=float), root, float(clip.counts), progress, no_lock)


class _Sources:
    """Library moves as sources, cached by name (every dancer shares them); travel sources per dancer."""

    def __init__(self, library: Library, tempo_bpm: float, fps: int) -> None:
        self.library, self.tempo_bpm, self.fps = library, float(tempo_bpm), int(fps)
        self._cache: dict[str, _Source] = {}
        self._travel_cache: dict[tuple[object, ...], _Source] = {}
        self._plans: dict[tuple[str, int], TravelPlan] = {}

    def clip(self, name: str) -> Clip:
        if name not in self.library:
            raise InputError(
                f"the plan uses move {name!r}, which is not in the move library; "
                "give the same --library that planned it"
            )
        return self.library.get(name)

    def stationary(self, name: str) -> _Source:
        if name not in self._cache:
            self._cache[name] = _stationary_source(self.clip(name), self.library.contacts(name))
        return self._cache[name]

    def travelling(self, name: str, counts: int, displacement: np.ndarray) -> _Source:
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
class _Piece:
    start_count: int
    end_count: int
    source: _Source
    travel: tuple[Transition, float, float] | None = None  # (transition, u_start, u_end)


def _transition_for(plan: Plan, start: int, end: int) -> TransitionSpan | None:
    for t in plan.transitions:
        if t.start_count <= start and end <= t.end_count and t.end_count > t.start_count:
            return t
    return None


def _pieces(plan: Plan, dancer: int, sources: _Sources) -> list[_Piece]:
    slots = plan.slots_for(dancer)
    if not slots:
        raise DataError(f"the plan has no moves for dancer {dancer + 1}")
    pieces: list[_Piece] = []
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
                pieces.append(_Piece(s.start_count, s.end_count, src, (trans.transition, u0, u1)))
                continue
        pieces.append(_Piece(s.start_count, s.end_count, sources.stationary(s.move)))
    return pieces


def _source_positions(pieces: list[_Piece], piece: np.ndarray, local: np.ndarray) -> np.ndarray:
    """Fractional source frame of each (piece, local count): looped for moves shorter than their slot."""
    loop = np.array([p.source.loop_counts for p in pieces])[piece]
    frames = np.array([p.source.rotations.shape[0] - 1 for p in pieces], dtype=float)[piece]
    lp = np.mod(local, loop)
    # The end of a slot that holds whole loops is the end of the move, not its start again.
    at_end = (lp < 1e-9) & (local > 1e-9)
    lp = np.where(at_end, loop, lp)
    return lp * frames / loop


class _Timeline:
    """All of a dancer's sources end to end, so every frame is read in one vectorised step."""

    def __init__(self, pieces: list[_Piece]) -> None:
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
        first: dict[int, _Source] = {}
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
        src = _source_positions(self.pieces, piece, local)
        size = self.size[piece]
        p = np.clip(src, 0.0, size - 1)
        j = np.minimum(np.floor(p).astype(int), np.maximum(size - 2, 0))
        a = p - j
        g = self.offset[piece] + j
        g1 = np.where(size > 1, g + 1, g)
        q = lerp_rotations(self.rotations[g], self.rotations[g1], a)
        root = (1.0 - a[:, None]) * self.root[g] + a[:, None] * self.root[g1]
        return q, root

    def planted(self, piece: np.ndarray, local: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The captured contact labels at the nearest source frame (M, 2), and where they are known (M,)."""
        src = _source_positions(self.pieces, piece, local)
        g = self.offset[piece] + np.clip(np.rint(src).astype(int), 0, self.size[piece] - 1)
        return self.contacts[g], self.known[g]


# Counts between the two poses that give a move's velocity at a join.
VELOCITY_COUNTS = 0.1


def _inertialized(
    timeline: _Timeline,
    piece: np.ndarray,
    local: np.ndarray,
    window: np.ndarray,
    starts: np.ndarray,
    ends: np.ndarray,
    rot: np.ndarray,
    root: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The join frames of ``piece`` eased out of the piece before by :func:`inertialize`."""
    joins, at = np.unique(piece, return_inverse=True)
    prev = joins - 1
    d = np.minimum(VELOCITY_COUNTS, 0.5 * (ends - starts))
    span = ends[prev] - starts[prev]
    q1, r1 = timeline.read(prev, span)
    q0, r0 = timeline.read(prev, span - d[prev])
    n0, s0 = timeline.read(joins, np.zeros(len(joins)))
    n1, s1 = timeline.read(joins, d[joins])
    dp, dn = d[prev][:, None], d[joins][:, None]
    before = (q1, angular_velocity(q1, q0, 1.0) / dp[..., None], r1, (r1 - r0) / dp)
    after = (n0, angular_velocity(n1, n0, 1.0) / dn[..., None], s0, (s1 - s0) / dn)
    win = np.minimum(DEFAULT_BLEND_COUNTS, 0.5 * (ends - starts))[joins]
    return inertialize(rot, root, local / window, at.ravel(), win, before, after)


def _bake_dancer(
    plan: Plan, dancer: int, sources: _Sources, frame_counts: np.ndarray, base_xz: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray]]:
    pieces = _pieces(plan, dancer, sources)
    starts = np.array([p.start_count for p in pieces], dtype=float)
    ends = np.array([p.end_count for p in pieces], dtype=float)
    piece = np.clip(np.searchsorted(starts, frame_counts, side="right") - 1, 0, len(pieces) - 1)
    # Before the first count hold the first pose, after the last count the last one.
    local = np.clip(frame_counts - starts[piece], 0.0, ends[piece] - starts[piece])
    timeline = _Timeline(pieces)
    rot, root = timeline.read(piece, local)
    planted = timeline.planted(piece, local)

    # Blend each join over the next move's first half count: inertialization (gunbu.motion.blend).
    window = np.minimum(DEFAULT_BLEND_COUNTS, 0.5 * (ends - starts))
    join = (piece > 0) & (local < window[piece])
    if join.any():
        rot[join], root[join] = _inertialized(
            timeline, piece[join], local[join], window[piece[join]], starts, ends, rot[join], root[join]
        )

    xz = base_xz[:, dancer].copy()
    for i, p in enumerate(pieces):
        if p.travel is None:
            continue
        frames = np.nonzero(piece == i)[0]
        if frames.size == 0:
            continue
        transition, u0, u1 = p.travel
        progress = p.source.progress
        assert progress is not None  # a travel piece's source is a travel source
        src = _source_positions(pieces, piece[frames], local[frames])
        prog = np.interp(src, np.arange(float(len(progress))), progress)
        u = u0 + (u1 - u0) * prog
        xz[frames] = np.asarray(transition.position(u), dtype=float).reshape(len(frames), -1, 2)[:, dancer]
    root[:, 0] += xz[:, 0]
    root[:, 2] += xz[:, 1]
    return root, rot, xz, planted


def bake(plan: Plan, library: Library, fps: int = 30) -> BakedShow:
    """Bake ``plan`` (moves from ``library``) into every dancer's animation at ``fps``."""
    if not (isinstance(fps, int | np.integer) and 1 <= int(fps) <= 240):
        raise InputError(f"--fps must be a whole number of frames per second between 1 and 240, got {fps!r}")
    fps = int(fps)
    music = plan.music
    if not (music.duration_s > 0 and music.n_counts > 0):
        raise InputError("the song has no counts to dance to; is it empty?")
    n_frames = frame_count(music.duration_s, fps)
    times = np.arange(n_frames) / fps
    frame_counts = np.array([music.s_to_count(float(t)) for t in times])
    base_xz = np.stack([np.asarray(plan.positions(float(c)), dtype=float) for c in frame_counts])  # (F, N, 2)
    sources = _Sources(library, music.tempo_bpm, fps)
    roots, marks, contacts = [], [], []
    rots: np.ndarray | None = None  # (N, F, J, 4), filled dancer by dancer: no second copy (issue 16)
    for k in range(plan.n_dancers):
        root, rot, mark, planted = _bake_dancer(plan, k, sources, frame_counts, base_xz)
        if rots is None:
            rots = np.empty((plan.n_dancers, *rot.shape), dtype=rot.dtype)
        rots[k] = rot
        del rot
        roots.append(root)
        marks.append(mark)
        contacts.append(planted)
    assert rots is not None  # a plan has at least one dancer
    root_all = np.stack(roots)
    stage = plan.stage
    radius = float(stage.body_radius_m)
    # 2 × body radius plus a hand's breadth: the metric's collision distance with a margin.
    half_count = round(0.5 * 60.0 * fps / max(music.tempo_bpm, 1.0))
    mark_all = np.stack(marks)
    keep_on_stage(root_all, mark_all, stage.width_m / 2, stage.depth_m / 2, radius, half_count)
    keep_bodies_apart(root_all, mark_all, 2.0 * radius + 0.1, smooth_frames=half_count)
    roots = []
    joints_all: np.ndarray | None = None  # (N, F, J, 3), filled in place like the rotations
    for k in range(plan.n_dancers):
        # Planted feet stay planted through the joins and the spacing (gunbu.motion.footlock).
        labels, known = contacts[k]
        root, rot, used = lock_feet(SKELETON, root_all[k], rots[k], labels, known)
        contacts[k] = (used, known)
        rots[k] = rot
        pos, lowest = joint_positions_and_soles(SKELETON, root, rot)
        lift = np.maximum(0.0, -lowest)
        root[:, 1] += lift
        pos[..., 1] += lift[:, None]
        roots.append(root)
        if joints_all is None:
            joints_all = np.empty((plan.n_dancers, *pos.shape), dtype=pos.dtype)
        joints_all[k] = pos
        del pos
    assert joints_all is not None
    energy = energy_per_count(joints_all, fps, frame_counts, music.n_counts)
    baked = BakedShow(
        fps=fps,
        times_s=times,
        root_pos=np.stack(roots),
        rotations=rots,
        energy_per_count=energy,
        frame_counts=frame_counts,
        planted=np.stack([c[0] for c in contacts]),
    )
    baked._joint_cache.update({k: joints_all[k] for k in range(plan.n_dancers)})
    return baked
