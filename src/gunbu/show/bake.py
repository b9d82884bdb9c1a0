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
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from gunbu.choreo.model import Plan
from gunbu.errors import InputError
from gunbu.motion import SKELETON, Library, Skeleton
from gunbu.motion.blend import DEFAULT_BLEND_COUNTS, angular_velocity, inertialize, inertialize_root
from gunbu.motion.ik import soles_of
from gunbu.show.feet import SHARED_JOINTS, joint_speed_sum, lock_and_lift  # noqa: F401 - re-exported
from gunbu.show.spacing import keep_bodies_apart, keep_on_stage
from gunbu.show.timeline import (  # noqa: F401 - lerp_rotations and smoothstep re-exported
    MIN_TRAVEL_M,
    Sources,
    Timeline,
    lerp_rotations,
    pieces_of,
    smoothstep,
    source_positions,
)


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
    # (N,) the first dancer dancing each dancer's pose: their rotations are the same numbers but for
    # the legs the foot lock solves (joints outside SHARED_JOINTS); None: not known
    pose_of: np.ndarray | None = None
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
        speed += joint_speed_sum(dancer)
    return _energy_from_speed(speed, joints.shape[0] * joints.shape[2], fps, frame_counts, n_counts)


def _energy_from_speed(
    speed: np.ndarray, n_joints: int, fps: int, frame_counts: np.ndarray, n_counts: int
) -> np.ndarray:
    """:func:`energy_per_count` from the dancers' summed joint speeds (F-1,) over ``n_joints`` joints
    of all dancers."""
    if len(speed) < 1 or n_counts == 0:
        return np.zeros(n_counts)
    speed = speed * (fps / n_joints)  # (F-1,) mean over dancers and joints
    mid = 0.5 * (frame_counts[1:] + frame_counts[:-1])
    idx = np.floor(mid).astype(int)
    ok = (idx >= 0) & (idx < n_counts)
    total = np.bincount(idx[ok], weights=speed[ok], minlength=n_counts)
    hits = np.bincount(idx[ok], minlength=n_counts)
    return np.where(hits > 0, total / np.maximum(hits, 1), 0.0)


def frame_song_counts(counts_s: Sequence[float], tempo_bpm: float, times: np.ndarray) -> np.ndarray:
    """:meth:`MusicAnalysis.s_to_count` of every frame time at once (the same arithmetic)."""
    c = np.asarray(counts_s, dtype=float)
    t = np.asarray(times, dtype=float)
    if len(c) < 2:
        out: np.ndarray = (t - (c[0] if len(c) else 0.0)) * tempo_bpm / 60.0
        return out
    i = np.clip(np.searchsorted(c, t, side="right") - 1, 0, len(c) - 2)
    inside = i + (t - c[i]) / (c[i + 1] - c[i])
    before = (t - c[0]) / (c[1] - c[0])
    after = (len(c) - 1) + (t - c[-1]) / (c[-1] - c[-2])
    return np.where(t <= c[0], before, np.where(t >= c[-1], after, inside))


def plan_positions(plan: Plan, counts: np.ndarray) -> np.ndarray:
    """:meth:`Plan.positions` at every count of ``counts`` at once, (F, N, 2)."""
    out = np.empty((len(counts), plan.n_dancers, 2))
    done = np.zeros(len(counts), dtype=bool)
    for t in plan.transitions:  # the first transition holding a count wins, then the first formation
        sel = np.flatnonzero(~done & (t.start_count <= counts) & (counts < t.end_count))
        if sel.size:
            u = (counts[sel] - t.start_count) / max(1, t.end_count - t.start_count)
            out[sel] = np.asarray(t.transition.position(u), dtype=float).reshape(sel.size, -1, 2)
            done[sel] = True
    spans = plan.formations
    for f in spans:
        held = ~done & (f.start_count <= counts) & (counts < f.end_count)
        out[held] = f.positions
        done |= held
    if not spans:
        out[~done] = 0.0
    else:  # past the last count (or before the first): the nearest formation
        late = ~done & (counts >= spans[-1].end_count)
        out[late] = spans[-1].positions
        out[~done & ~late] = spans[0].positions
    return out


# Counts between the two poses that give a move's velocity at a join.
VELOCITY_COUNTS = 0.1


def _joins(
    piece: np.ndarray, starts: np.ndarray, ends: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The pieces that start a join in ``piece``, each frame's join index, the pieces before them, the
    counts between the two poses that give a velocity, and the length of each piece before."""
    joins, at = np.unique(piece, return_inverse=True)
    prev = joins - 1
    d = np.minimum(VELOCITY_COUNTS, 0.5 * (ends - starts))
    return joins, at, prev, d, ends[prev] - starts[prev]


def _inertialized(
    timeline: Timeline,
    piece: np.ndarray,
    local: np.ndarray,
    window: np.ndarray,
    starts: np.ndarray,
    ends: np.ndarray,
    rot: np.ndarray,
    root: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The join frames of ``piece`` eased out of the piece before by :func:`inertialize`."""
    joins, at, prev, d, span = _joins(piece, starts, ends)
    q1, r1 = timeline.read(prev, span)
    q0, r0 = timeline.read(prev, span - d[prev])
    n0, s0 = timeline.read(joins, np.zeros(len(joins)))
    n1, s1 = timeline.read(joins, d[joins])
    dp, dn = d[prev][:, None], d[joins][:, None]
    before = (q1, angular_velocity(q1, q0, 1.0) / dp[..., None], r1, (r1 - r0) / dp)
    after = (n0, angular_velocity(n1, n0, 1.0) / dn[..., None], s0, (s1 - s0) / dn)
    win = np.minimum(DEFAULT_BLEND_COUNTS, 0.5 * (ends - starts))[joins]
    return inertialize(rot, root, local / window, at.ravel(), win, before, after)


def _inertialized_root(
    timeline: Timeline,
    piece: np.ndarray,
    local: np.ndarray,
    window: np.ndarray,
    starts: np.ndarray,
    ends: np.ndarray,
    root: np.ndarray,
) -> np.ndarray:
    """The roots of :func:`_inertialized` alone (the same numbers)."""
    joins, at, prev, d, span = _joins(piece, starts, ends)
    r1 = timeline.read_root(prev, span)
    r0 = timeline.read_root(prev, span - d[prev])
    s0 = timeline.read_root(joins, np.zeros(len(joins)))
    s1 = timeline.read_root(joins, d[joins])
    dp, dn = d[prev][:, None], d[joins][:, None]
    win = np.minimum(DEFAULT_BLEND_COUNTS, 0.5 * (ends - starts))[joins]
    return inertialize_root(root, local / window, at.ravel(), win, (r1, (r1 - r0) / dp), (s0, (s1 - s0) / dn))


@dataclass(frozen=True)
class _Reading:
    """One dancer's moves laid on the show's frames: which piece and count each frame reads."""

    timeline: Timeline
    piece: np.ndarray  # (F,) the piece of every frame
    local: np.ndarray  # (F,) counts into that piece
    starts: np.ndarray  # (P,) first count of every piece
    ends: np.ndarray

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Rotations (F, J, 4) and roots (F, 3) before the dancer's place: eq. (4) and the joins."""
        piece, local, starts, ends = self.piece, self.local, self.starts, self.ends
        rot, root = self.timeline.read(piece, local)
        # Blend each join over the next move's first half count: inertialization (gunbu.motion.blend).
        window = np.minimum(DEFAULT_BLEND_COUNTS, 0.5 * (ends - starts))
        join = (piece > 0) & (local < window[piece])
        if join.any():
            rot[join], root[join] = _inertialized(
                self.timeline,
                piece[join],
                local[join],
                window[piece[join]],
                starts,
                ends,
                rot[join],
                root[join],
            )
        return rot, root

    def roots(self) -> np.ndarray:
        """The roots of :meth:`pose` alone: the first pass of a long show, which keeps no rotations,
        needs only them (issue 17: the rotations are read once, in the second pass)."""
        piece, local, starts, ends = self.piece, self.local, self.starts, self.ends
        root = self.timeline.read_root(piece, local)
        window = np.minimum(DEFAULT_BLEND_COUNTS, 0.5 * (ends - starts))
        join = (piece > 0) & (local < window[piece])
        if join.any():
            root[join] = _inertialized_root(
                self.timeline, piece[join], local[join], window[piece[join]], starts, ends, root[join]
            )
        return root


def _reading(
    plan: Plan,
    dancer: int,
    sources: Sources,
    frame_counts: np.ndarray,
    timelines: dict[tuple[tuple[int, int, int], ...], Timeline] | None = None,
) -> _Reading:
    """Dancer ``dancer``'s moves on the frames; ``timelines``: the timelines of the dancers read so
    far, by their pieces, so dancers of one pose share one (their sources laid end to end once)."""
    pieces = pieces_of(plan, dancer, sources)
    key = tuple((p.start_count, p.end_count, id(p.source)) for p in pieces)
    timeline = timelines.get(key) if timelines is not None else None
    if timeline is None:
        timeline = Timeline(pieces)
        if timelines is not None:
            timelines[key] = timeline
    starts = np.array([p.start_count for p in pieces], dtype=float)
    ends = np.array([p.end_count for p in pieces], dtype=float)
    piece = np.clip(np.searchsorted(starts, frame_counts, side="right") - 1, 0, len(pieces) - 1)
    # Before the first count hold the first pose, after the last count the last one.
    local = np.clip(frame_counts - starts[piece], 0.0, ends[piece] - starts[piece])
    return _Reading(timeline, piece, local, starts, ends)


def _marks(plan: Plan, dancer: int, reading: _Reading, base_xz: np.ndarray) -> np.ndarray:
    """The dancer's floor place (F, 2): the plan's mark, along the transition's path while travelling."""
    pieces, piece, local = reading.timeline.pieces, reading.piece, reading.local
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
        src = source_positions(pieces, piece[frames], local[frames])
        prog = np.interp(src, np.arange(float(len(progress))), progress)
        u = u0 + (u1 - u0) * prog
        xz[frames] = np.asarray(transition.position(u), dtype=float).reshape(len(frames), -1, 2)[:, dancer]
    return xz


def _pose_key(reading: _Reading) -> tuple[tuple[int, int, int], ...]:
    """Dancers whose pieces are the same sources on the same counts dance the same pose (unison
    and its fills): read once, their orientations composed once (issue 17: 64 dancers in unison)."""
    return tuple((p.start_count, p.end_count, id(p.source)) for p in reading.timeline.pieces)


def bake(plan: Plan, library: Library, fps: int = 30) -> BakedShow:
    """Bake ``plan`` (moves from ``library``) into every dancer's animation at ``fps``.

    Two passes over the dancers: the first reads every move's roots and places every dancer (the
    spacing needs them all), the second reads the rotations, locks the feet and lifts the soles
    dancer by dancer (no pose's rotations are held between the passes: issue 17). Dancers dancing
    the same pose (the same sources on the same counts) read it, and compose its orientations, once.
    The rotations are kept as float32 (the writers' precision is far coarser); the joint speeds
    behind the energy come from the float64 pose.
    """
    if not (isinstance(fps, int | np.integer) and 1 <= int(fps) <= 240):
        raise InputError(f"--fps must be a whole number of frames per second between 1 and 240, got {fps!r}")
    fps = int(fps)
    music = plan.music
    if not (music.duration_s > 0 and music.n_counts > 0):
        raise InputError("the song has no counts to dance to; is it empty?")
    n_frames = frame_count(music.duration_s, fps)
    times = np.arange(n_frames) / fps
    frame_counts = frame_song_counts(music.counts_s, music.tempo_bpm, times)
    base_xz = plan_positions(plan, frame_counts)  # (F, N, 2)
    sources = Sources(library, music.tempo_bpm, fps)
    n = plan.n_dancers
    timelines: dict[tuple[tuple[int, int, int], ...], Timeline] = {}
    readings = [_reading(plan, k, sources, frame_counts, timelines) for k in range(n)]
    groups: dict[tuple[tuple[int, int, int], ...], list[int]] = {}
    for k, reading in enumerate(readings):
        groups.setdefault(_pose_key(reading), []).append(k)
    roots, marks, contacts = [np.empty(0)] * n, [np.empty(0)] * n, [(np.empty(0), np.empty(0))] * n
    for members in groups.values():
        first = readings[members[0]]
        root = first.roots()  # the first pass needs no rotations: they are read in the second
        planted = first.timeline.planted(first.piece, first.local)
        for k in members:
            xz = _marks(plan, k, readings[k], base_xz)
            roots[k] = root.copy()
            roots[k][:, 0] += xz[:, 0]
            roots[k][:, 2] += xz[:, 1]
            marks[k] = xz
            contacts[k] = planted
    root_all = np.stack(roots)
    del roots
    stage = plan.stage
    radius = float(stage.body_radius_m)
    # 2 × body radius plus a hand's breadth: the metric's collision distance with a margin.
    half_count = round(0.5 * 60.0 * fps / max(music.tempo_bpm, 1.0))
    mark_all = np.stack(marks)
    keep_on_stage(root_all, mark_all, stage.width_m / 2, stage.depth_m / 2, radius, half_count)
    # Apart from the plan's places (linear progress along the paths, whose clearance the staging
    # guarantees): a travel step's own progress runs ahead or behind that, and two dancers' steps can
    # bring them closer than their paths are; that deviation is damped like the moves' sway.
    plan_xz = np.transpose(base_xz, (1, 0, 2))
    keep_bodies_apart(root_all, plan_xz, 2.0 * radius + 0.1, smooth_frames=half_count)
    # The second pass, pose by pose, in two processes for a long show (gunbu.show.feet, issue 17).
    root_all, rots, used, speeds = lock_and_lift(
        list(groups.values()), lambda first: readings[first].pose()[0], root_all, contacts
    )
    speed = np.zeros(max(n_frames - 1, 0))
    for k in range(n):  # summed in dancer order, as always
        speed += speeds[k]
    return BakedShow(
        fps=fps,
        times_s=times,
        root_pos=root_all,
        rotations=rots,
        energy_per_count=_energy_from_speed(speed, n * SKELETON.n_joints, fps, frame_counts, music.n_counts),
        frame_counts=frame_counts,
        planted=used,
        pose_of=np.array([next(m[0] for m in groups.values() if k in m) for k in range(n)]),
    )
