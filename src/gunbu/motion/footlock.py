"""Planted feet stay planted through a whole show: the foot lock after baking (issue 19, joins).

Captured moves are cut from takes, put on the dancer's mark and joined to other moves; each join
eases one pose into the next, and the mark holds the dancer where the formation wants them. Both
would slide a planted foot. The lock is the standard clean-up of animation practice (Kovar, Schreiner
and Gleicher, "Footskate cleanup for motion capture editing", SCA 2002): every stretch of frames in
which a foot is planted keeps that foot where it was put down; where the move (a join, the mark
holding the dancer) carries it more than 8 cm from there, the foot steps to its new place (lifted a
few centimetres) instead of sliding; the hips come down where a leg could not reach (the leg keeps soft knees),
and the legs are solved again by two-bone IK with the knees turned as captured. When the foot lifts,
it eases from where it stood back into the move's own path over a few frames, so nothing pops.

Which frames are planted comes from the moves: a captured move's own contact labels (computed when
the library was built from foot height and speed), and for an authored move the sole's height.
"""

from __future__ import annotations

import numpy as np

from gunbu.motion import quat
from gunbu.motion.ik import LEGS, limit_hips_height, soles_of, solve_leg
from gunbu.motion.skeleton import Skeleton

# A sole this close to the floor is planted when a move carries no contact labels.
PLANTED_SOLE_M = 0.02
# Stretches shorter than this many frames are not locked (a touch of the floor in passing).
MIN_FRAMES = 3
# Frames over which a lifted foot eases from its planted place back into the move's own path.
RELEASE_FRAMES = 6
# A planted stretch whose foot moves further than this from its place (m) is a slide or a step along
# the floor, danced as captured rather than held.
MAX_SLIDE_M = 0.08
# Frames :func:`segments` looks ahead before it looks at the whole rest of a stretch.
SCAN_FRAMES = 32
# How much of the toes' direction the knee's bend direction takes (enough to bend a straight leg).
POLE_TOES = 0.05


def planted_from_height(skeleton: Skeleton, pos: np.ndarray, glob: np.ndarray) -> np.ndarray:
    """(T, 2) planted feet where the lowest sole point is within PLANTED_SOLE_M of the floor."""
    soles = soles_of(skeleton, pos, glob)[..., 1].min(axis=2)
    planted: np.ndarray = soles < PLANTED_SOLE_M
    return planted


def runs(mask: np.ndarray, min_frames: int = MIN_FRAMES) -> list[tuple[int, int]]:
    """[start, end) of every run of True at least ``min_frames`` long."""
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    edges = np.flatnonzero(m[1:] != m[:-1])
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True) if b - a >= min_frames]


_EASES: dict[int, np.ndarray] = {}  # every release and step is one of a few lengths


def _ease(n: int) -> np.ndarray:
    if n in _EASES:
        return _EASES[n]
    u = np.arange(1, n + 1) / (n + 1)
    out: np.ndarray = u * u * (3.0 - 2.0 * u)
    return out


_EASES.update({n: _ease(n) for n in range(1, RELEASE_FRAMES + 1)})
# _EASE_TABLE[r, i]: the i-th weight of the ease over r frames (rows for r = 1 .. RELEASE_FRAMES).
_EASE_TABLE = np.zeros((RELEASE_FRAMES + 1, RELEASE_FRAMES))
for _r in range(1, RELEASE_FRAMES + 1):
    _EASE_TABLE[_r, :_r] = _EASES[_r]


def segments(free: np.ndarray, radius: float) -> list[int]:
    """Where a planted stretch's foot (free path (T, 2)) must be put down anew: the first frame, and
    every frame whose foot has moved more than ``radius`` from where it was last put down."""
    starts = [0]
    while True:
        # The first later frame out of reach of the last place, found over the whole rest at once.
        a = starts[-1]
        # A foot carried off its place leaves it within a few frames: look there first.
        for end in (a + 1 + SCAN_FRAMES, len(free)):
            d = free[a + 1 : end] - free[a]
            out = np.flatnonzero(np.hypot(d[:, 0], d[:, 1]) > radius)
            if out.size:
                break
        if out.size == 0:
            return starts
        starts.append(a + 1 + int(out[0]))


def places(floor: np.ndarray, a: np.ndarray, b: np.ndarray, radius: float) -> list[list[int]]:
    """:func:`segments` of every stretch [a, b) of the floor path ``floor`` (T, 2) at once: the frames
    (absolute) where each stretch's foot is put down. All stretches step together, one place a round,
    looking ``SCAN_FRAMES`` ahead in one array operation (the same distances as :func:`segments`);
    a stretch whose foot stays longer in reach looks at the rest of it alone (issue 17: 44,000
    stretches in a 20-minute 64-dancer show)."""
    out: list[list[int]] = [[int(x)] for x in a.tolist()]
    active = np.arange(len(a))
    anchor = np.asarray(a, dtype=int).copy()
    ahead = np.arange(1, SCAN_FRAMES + 1)
    last = len(floor) - 1
    while active.size:
        at, end = anchor[active], b[active]
        idx = at[:, None] + ahead
        d = floor[np.minimum(idx, last)] - floor[at][:, None]
        far = (np.hypot(d[..., 0], d[..., 1]) > radius) & (idx < end[:, None])
        found = far.any(axis=1)
        nxt = np.where(found, at + 1 + far.argmax(axis=1), -1)
        for i in np.flatnonzero(~found & (at + 1 + SCAN_FRAMES < end)).tolist():
            m, x = int(active[i]), int(at[i])  # in reach all the window long: the rest of the stretch
            rest = floor[x + 1 : int(b[m])] - floor[x]
            beyond = np.flatnonzero(np.hypot(rest[:, 0], rest[:, 1]) > radius)
            nxt[i] = x + 1 + int(beyond[0]) if beyond.size else -1
        moving = nxt >= 0
        for m, x in zip(active[moving].tolist(), nxt[moving].tolist(), strict=True):
            out[m].append(x)
        anchor[active[moving]] = nxt[moving]
        active = active[moving]
    return out


def _targets(ankle: np.ndarray, planted: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Ankle targets (T, 3) for one foot, the weight (T,) of the lock in them, and the frames (T,)
    where the foot steps from one planted place to the next (lifted, so not planted).

    Every planted stretch is worked out in order, each released into the frames after it (which
    the next stretch, when it starts within them, takes over). The stretches whose foot stays
    within reach of where it was put down (nearly all) are done all at once.
    """
    n = len(ankle)
    target = ankle.copy()
    weight = np.zeros(n)
    stepping = np.zeros(n, dtype=bool)
    spans = runs(planted)
    if not spans:
        return target, weight, stepping
    floor = np.ascontiguousarray(ankle[:, [0, 2]])
    fx, fz = floor[:, 0], floor[:, 1]
    a = np.array([s[0] for s in spans])
    b = np.array([s[1] for s in spans])
    run_of = np.repeat(np.arange(len(spans)), b - a)
    start = np.repeat(a, b - a)
    frames = start + (np.arange(len(run_of)) - np.repeat(np.cumsum(b - a) - (b - a), b - a))
    far = np.hypot(fx[frames] - fx[start], fz[frames] - fz[start]) > MAX_SLIDE_M
    multi = np.zeros(len(spans), dtype=bool)
    multi[run_of[far]] = True
    one = ~multi[run_of]
    f, at = frames[one], start[one]
    target[f, 0], target[f, 2], weight[f] = fx[at], fz[at], 1.0
    last = a.copy()  # where each stretch's foot was last put down
    if multi.any():
        last[multi] = _lock_stretches(target, weight, stepping, floor, a[multi], b[multi])
    # Released: ease from the last planted place back into the move's own path.
    r = np.minimum(RELEASE_FRAMES, n - b)
    for i in range(RELEASE_FRAMES):
        on = r > i
        g, u = b[on] + i, _EASE_TABLE[r[on], i]
        weight[g] = np.maximum(weight[g], 1.0 - u)
    in_run = np.zeros(n, dtype=bool)
    in_run[frames] = True
    gap = np.flatnonzero(~in_run & (np.arange(n) >= b[0]))
    prev = np.searchsorted(b, gap, side="right") - 1
    i = gap - b[prev]
    on = i < r[prev]
    gap, prev, i = gap[on], prev[on], i[on]
    u = _EASE_TABLE[r[prev], i]
    target[gap, 0] = (1.0 - u) * fx[last[prev]] + u * fx[gap]
    target[gap, 2] = (1.0 - u) * fz[last[prev]] + u * fz[gap]
    return target, weight, stepping


def _lock_stretches(
    target: np.ndarray,
    weight: np.ndarray,
    stepping: np.ndarray,
    floor: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
) -> np.ndarray:
    """:func:`_targets` of the planted stretches [a, b) whose foot is carried out of reach: held at
    each place it is put down, stepping between them. Returns the frame of each one's last place."""
    s0: list[int] = []
    s1: list[int] = []
    before: list[int] = []
    last = np.empty(len(a), dtype=int)
    for m, (hi, put) in enumerate(zip(b.tolist(), places(floor, a, b, MAX_SLIDE_M), strict=True)):
        cuts = [*put, hi]
        s0 += cuts[:-1]
        s1 += cuts[1:]
        before += [-1, *cuts[:-2]]
        last[m] = cuts[-2]
    start, end, prev = np.array(s0), np.array(s1), np.array(before)
    fx, fz = floor[:, 0], floor[:, 1]
    frames = np.repeat(start, end - start)
    frames += np.arange(len(frames)) - np.repeat(np.cumsum(end - start) - (end - start), end - start)
    at = np.repeat(start, end - start)
    target[frames, 0], target[frames, 2], weight[frames] = fx[at], fz[at], 1.0
    # The foot has been carried too far from its place (a join, the mark holding the dancer): it
    # steps there — lifted, moved, put down — rather than sliding.
    moved = prev >= 0
    start, end, prev = start[moved], end[moved], prev[moved]
    r = np.minimum(RELEASE_FRAMES, np.maximum(1, (end - start) // 2))
    lift = np.clip(0.45 * np.hypot(fx[start] - fx[prev], fz[start] - fz[prev]), 0.02, 0.08)
    for i in range(RELEASE_FRAMES):
        on = r > i
        f, u, p, q = start[on] + i, _EASE_TABLE[r[on], i], prev[on], start[on]
        target[f, 0] = (1.0 - u) * fx[p] + u * fx[q]
        target[f, 2] = (1.0 - u) * fz[p] + u * fz[q]
        target[f, 1] += lift[on] * np.sin(np.pi * (i + 1) / (r[on] + 1))
        stepping[f] = True
    return last


def lock_feet(
    skeleton: Skeleton,
    root: np.ndarray,
    rot: np.ndarray,
    planted: np.ndarray | None = None,
    known: np.ndarray | None = None,
    orientations: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(root, rotations, planted) with every planted stretch of each foot held in place; ``planted``
    (T, 2) left/right where ``known`` (T,), elsewhere found from the soles' height (the mask used is
    returned). Frames where no foot is locked are unchanged. ``orientations``: the global
    orientations of ``rot`` (:meth:`Skeleton.orientations`) when already known (dancers dancing the
    same rotations share them)."""
    if orientations is None:
        pos, glob = skeleton.fk_matrices(root, rot)
    else:  # the same numbers, as views of the component-major arrays
        pos = skeleton.positions(root, orientations).transpose(2, 0, 1)
        glob = orientations.transpose(3, 0, 1, 2)
    by_height = planted_from_height(skeleton, pos, glob)
    if planted is None:
        planted = by_height
    elif known is not None:
        planted = np.where(known[:, None], planted, by_height)
    planted = np.array(planted, dtype=bool)
    targets = np.empty((len(root), 2, 3))
    weights = np.zeros((len(root), 2))
    feet: list[np.ndarray] = []
    poles = np.empty((len(root), 2, 3))
    for side, (upper, lower, foot, _toes) in enumerate(LEGS):
        j = skeleton.index(foot)
        targets[:, side], weights[:, side], step = _targets(pos[:, j], planted[:, side])
        planted[:, side] &= ~step
        feet.append(glob[:, j])
        # The knee bends as captured; a straight leg bends toward its toes (knee over toes).
        forward = glob[:, j, :, 2].copy()
        forward[:, 1] = 0.0
        poles[:, side] = pos[:, skeleton.index(lower)] - pos[:, skeleton.index(upper)] + POLE_TOES * forward
    touched = (weights > 0).any(axis=1)
    if not touched.any():
        return root, rot, planted
    f = np.flatnonzero(touched)
    new_root = root.copy()
    new_root[f] = limit_hips_height(skeleton, root[f], rot[f, 0], targets[f])
    new_rot = rot.copy()
    for side in (0, 1):  # each leg where its own foot is held (the other leg stays as danced)
        g = np.flatnonzero(weights[:, side] > 0)
        if len(g):
            # Only the leg's three joints are solved and written (solve_legs, without copying the rest).
            hips = quat.to_matrix(np.asarray(rot[g, 0], dtype=float))
            joints, solved = solve_leg(
                skeleton, new_root[g], hips, targets[g, side], feet[side][g], poles[g, side], side
            )
            for j, q in zip(joints, solved, strict=True):
                new_rot[g, j] = q
    return new_root, new_rot, planted
