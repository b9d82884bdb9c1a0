"""FID-style realism: identical motion is at distance 0, other motion is not, diversity counts variety."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from gunbu.metrics.realism import (
    Yardstick,
    diversity,
    features,
    frechet_distance,
    hips_yaw,
    kinetic_features,
    pose_features,
    realism,
    window_starts,
)
from gunbu.motion.skeleton import SKELETON

FPS = 30.0


def motion(seconds: float, freq_hz: float, amp: float, yaw: float = 0.0, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    n = int(seconds * FPS)
    t = np.arange(n) / FPS
    rot = SKELETON.identity_rotations(n)
    phase = rng.uniform(0, 2 * np.pi, SKELETON.n_joints)
    for j in range(1, SKELETON.n_joints):
        a = amp * np.sin(2 * np.pi * freq_hz * t + phase[j])
        rot[:, j] = Rotation.from_rotvec(np.stack([a, 0.5 * a, 0.3 * a], 1)).as_quat()
    rot[:, 0] = Rotation.from_rotvec(np.tile([0.0, yaw, 0.0], (n, 1))).as_quat()
    root = np.tile([0.0, 0.95, 0.0], (n, 1))
    return SKELETON.fk(root, rot)


def test_windows_and_feature_sizes() -> None:
    assert window_starts(300, FPS) == [0, 45, 90, 135, 180]
    assert window_starts(80, FPS) == []
    pos = motion(10, 1.0, 0.3)
    assert kinetic_features(pos[:90], FPS).shape == (3 * SKELETON.n_joints,)
    f = features([(pos, FPS)])
    assert f.n_windows == 5 and f.pose.shape == (5 * 15, 3 * SKELETON.n_joints)


def test_pose_features_ignore_where_the_dancer_faces() -> None:
    a, b = motion(4, 1.0, 0.3, yaw=0.0), motion(4, 1.0, 0.3, yaw=1.2)
    assert np.allclose(hips_yaw(b), 1.2, atol=1e-6)
    assert np.allclose(pose_features(a), pose_features(b), atol=1e-9)
    # In world axes the facing stays in: the same dance turned is another pose.
    assert not np.allclose(pose_features(a, facing=True), pose_features(b, facing=True), atol=1e-2)
    assert np.allclose(pose_features(a, facing=True), (a - a[:, :1]).reshape(len(a), -1))


def test_turning_the_dancers_moves_only_the_world_axes_pose_distance() -> None:
    ref = features([(motion(60, 1.0, 0.3, seed=s), FPS) for s in range(4)])
    turned = features([(motion(60, 1.0, 0.3, yaw=1.2, seed=s), FPS) for s in range(4)])
    r = realism(Yardstick.of(ref), turned)
    assert abs(r["pose_fid"]) < 1e-3 and r["pose_world_fid"] > 1.0


def test_the_same_motion_is_at_distance_zero_and_livelier_motion_is_not() -> None:
    ref = features([(motion(60, 1.0, 0.3, seed=s), FPS) for s in range(4)])
    yard = Yardstick.of(ref)
    same = realism(yard, ref)
    assert abs(same["kinetic_fid"]) < 1e-3 and abs(same["pose_fid"]) < 1e-3
    wild = realism(yard, features([(motion(60, 2.5, 0.8, seed=s), FPS) for s in range(4)]))
    assert wild["kinetic_fid"] > 10 and wild["pose_fid"] > 10


def test_frechet_distance_of_shifted_gaussians_is_the_squared_shift() -> None:
    rng = np.random.default_rng(0)
    a = rng.normal(size=(20000, 3))
    assert abs(frechet_distance(a, a + [2.0, 0, 0]) - 4.0) < 0.05


def test_diversity_grows_with_variety() -> None:
    rng = np.random.default_rng(0)
    assert diversity(np.zeros((50, 4))) == 0.0
    assert diversity(rng.normal(size=(200, 4))) > diversity(0.1 * rng.normal(size=(200, 4)))
