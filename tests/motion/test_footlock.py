"""The foot lock after baking (gunbu.motion.footlock) and the inertialized join (gunbu.motion.blend)."""

from __future__ import annotations

import numpy as np

from gunbu.motion import SKELETON
from gunbu.motion.blend import inertialize
from gunbu.motion.footlock import (
    MAX_SLIDE_M,
    RELEASE_FRAMES,
    _ease,
    _targets,
    lock_feet,
    places,
    runs,
    segments,
)


def _standing(frames: int) -> tuple[np.ndarray, np.ndarray]:
    root = np.tile([0.0, 0.93, 0.0], (frames, 1))
    rot = np.zeros((frames, SKELETON.n_joints, 4))
    rot[..., 3] = 1.0
    return root, rot


def test_runs_finds_stretches():
    assert runs(np.array([0, 1, 1, 1, 0, 1, 0, 1, 1, 1, 1], bool)) == [(1, 4), (7, 11)]


def _locked(drift_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    root, rot = _standing(40)
    root[:, 0] = np.linspace(0.0, drift_m, 40)  # the whole body drifts: both feet would slide
    planted = np.zeros((40, 2), bool)
    planted[:30] = True
    new_root, new_rot, used = lock_feet(SKELETON, root, rot, planted, np.ones(40, bool))
    j = SKELETON.index("leftFoot")
    return SKELETON.fk(root, rot)[:, j], SKELETON.fk(new_root, new_rot)[:, j], used


def test_a_planted_foot_stays_where_it_was_put_down():
    before, after, used = _locked(0.08)  # 5.9 cm of drift while planted: held
    assert np.ptp(before[:30, 0]) > 0.05
    assert np.abs(after[:30, [0, 2]] - after[0, [0, 2]]).max() < 0.005
    assert np.abs(after[-1] - before[-1]).max() < 0.01  # released back into the move's own path
    assert used[:30].all()


def test_a_foot_carried_too_far_steps_instead_of_sliding():
    before, after, used = _locked(0.3)  # 22 cm while planted: the foot must move
    speed = np.linalg.norm(np.diff(after[:30, [0, 2]], axis=0), axis=1)
    held = used[1:30, 0] & used[:29, 0]
    assert held.sum() > 15 and speed[held].max() < 1e-3  # still while planted
    assert (~used[:30, 0]).any()  # it stepped: lifted, so not planted then
    assert after[:30, 1][~used[:30, 0]].max() > before[0, 1] + 0.01


def test_inertialization_starts_at_the_previous_pose_and_ends_on_the_next_move():
    rng = np.random.default_rng(0)
    j = SKELETON.n_joints
    q_prev = rng.normal(size=(1, j, 4))
    q_prev /= np.linalg.norm(q_prev, axis=2, keepdims=True)
    nxt = np.zeros((5, j, 4))
    nxt[..., 3] = 1.0
    zero_w = np.zeros((1, j, 3))
    u = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    rot, root = inertialize(
        nxt,
        np.zeros((5, 3)),
        u,
        np.zeros(5, int),
        np.array([0.5]),
        (q_prev, zero_w, np.array([[0.1, 0.0, 0.0]]), np.zeros((1, 3))),
        (nxt[:1], zero_w, np.zeros((1, 3)), np.zeros((1, 3))),
    )
    same = np.abs(np.sum(rot[0] * q_prev[0], axis=1))
    assert np.allclose(same, 1.0, atol=1e-9)
    assert np.allclose(np.abs(rot[-1, :, 3]), 1.0) and np.allclose(root[-1], 0.0)
    assert root[0, 0] == 0.1 and 0.0 < root[2, 0] < 0.1


def _targets_one_by_one(ankle: np.ndarray, planted: np.ndarray) -> tuple[np.ndarray, ...]:
    """The foot lock's targets stretch after stretch, each released into the frames after it: the
    definition the vectorised ``_targets`` must reproduce to the bit."""
    n = len(ankle)
    target, weight, stepping = ankle.copy(), np.zeros(n), np.zeros(n, dtype=bool)
    floor = np.ascontiguousarray(ankle[:, [0, 2]])
    for a, b in runs(planted):
        free = floor[a:b]
        cuts = [*segments(free, MAX_SLIDE_M), b - a]
        for i, (s0, s1) in enumerate(zip(cuts[:-1], cuts[1:], strict=True)):
            anchor = free[s0]
            target[a + s0 : a + s1, 0], target[a + s0 : a + s1, 2] = anchor[0], anchor[1]
            weight[a + s0 : a + s1] = 1.0
            if i == 0:
                continue
            before = free[cuts[i - 1]]  # carried out of reach: a step from there to here
            r = min(RELEASE_FRAMES, max(1, (s1 - s0) // 2))
            u = _ease(r)[:, None]
            f = slice(a + s0, a + s0 + r)
            target[f, 0] = (1.0 - u[:, 0]) * before[0] + u[:, 0] * anchor[0]
            target[f, 2] = (1.0 - u[:, 0]) * before[1] + u[:, 0] * anchor[1]
            lift = float(np.clip(0.45 * np.hypot(*(anchor - before)), 0.02, 0.08))
            target[f, 1] += lift * np.sin(np.pi * np.arange(1, r + 1) / (r + 1))
            stepping[f] = True
        last = free[cuts[-2]]
        r = min(RELEASE_FRAMES, n - b)
        if r > 0:
            u = _ease(r)[:, None]
            target[b : b + r, [0, 2]] = (1.0 - u) * last[None, :] + u * floor[b : b + r]
            weight[b : b + r] = np.maximum(weight[b : b + r], 1.0 - u[:, 0])
    return target, weight, stepping


def test_vectorised_targets_match_stretch_by_stretch():
    rng = np.random.default_rng(7)
    for trial in range(200):
        frames = int(rng.integers(1, 300))
        # Slow drifts (held in one place), fast ones (stepping) and planted masks of every density.
        ankle = np.cumsum(rng.normal(scale=rng.choice([0.001, 0.01, 0.04]), size=(frames, 3)), axis=0)
        planted = rng.random(frames) < rng.choice([0.3, 0.7, 0.95, 1.0])
        got, want = _targets(ankle, planted), _targets_one_by_one(ankle, planted)
        for g, w in zip(got, want, strict=True):
            assert np.array_equal(g, w), trial


def test_places_of_all_stretches_at_once_are_each_stretchs_segments() -> None:
    """places() (every stretch together, issue 17) puts each foot down where segments() does."""
    rng = np.random.default_rng(7)
    for _ in range(40):
        n = int(rng.integers(50, 1500))
        floor = np.cumsum(rng.normal(0.0, 0.03 * rng.random(), (n, 2)), axis=0)
        edges = np.sort(rng.choice(np.arange(n + 1), 2 * int(rng.integers(1, 12)), replace=False))
        a, b = edges[::2], edges[1::2]
        want = [
            [int(lo) + c for c in segments(floor[lo:hi], MAX_SLIDE_M)] for lo, hi in zip(a, b, strict=True)
        ]
        assert places(floor, a, b, MAX_SLIDE_M) == want
