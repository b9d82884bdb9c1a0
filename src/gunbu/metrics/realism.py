"""How much a show's motion looks like real dance: FID-style kinetic and pose distances, diversity.

The field compares generated dance with motion capture by the Fréchet distance between feature
distributions (Li et al., AIST++ / FACT, ICCV 2021: FID_k on kinetic features; Siyao et al.,
Bailando, CVPR 2022; Tseng et al., EDGE, CVPR 2023), and by diversity, the mean pairwise distance of
the features. Gunbu measures the same ideas on its own skeleton, in fixed-length windows:

- **kinetic features** of a window (:func:`kinetic_features`): per joint, the mean horizontal and
  vertical kinetic energy per unit mass (½v², from the joints' speeds) and the mean acceleration
  magnitude (how hard the joint is driven), 3 numbers × 22 joints;
- **pose features** (:func:`pose_features`): joint positions relative to the pelvis, turned so the
  hips face +z (the facing is not a pose), sampled ``POSE_HZ`` times a second inside the windows;
  beside them the same positions in **world axes** (``pose_world``: the facing stays in, as a check
  that reads a BVH's joints relative to the pelvis without turning them would see it);
- each feature is standardised by the **reference set's** mean and standard deviation (a fixed
  yardstick, so numbers are comparable between candidates), and the distance is the Fréchet
  distance between Gaussians fitted to the reference and the candidate features
  (‖μ₁ − μ₂‖² + tr(Σ₁ + Σ₂ − 2(Σ₁Σ₂)^½));
- **diversity** (:func:`diversity`): the mean Euclidean distance between the standardised kinetic
  features of pairs of the candidate's windows.

Positions are global joint positions (T, J, 3) in metres, y up, on Gunbu's skeleton
(``Skeleton.fk`` of a clip or a baked dancer, or the FK of a ``dancers/NN.bvh``).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from scipy import linalg

from gunbu.motion.skeleton import SKELETON, Skeleton

WINDOW_S = 3.0
HOP_S = 1.5
POSE_HZ = 5.0
# Diversity is averaged over at most this many pairs (drawn with a fixed seed) to keep it quick.
DIVERSITY_PAIRS = 20_000


def window_starts(n_frames: int, fps: float, window_s: float = WINDOW_S, hop_s: float = HOP_S) -> list[int]:
    """First frames of the windows of ``window_s`` every ``hop_s`` that fit inside ``n_frames``."""
    w = int(round(window_s * fps))
    hop = max(1, int(round(hop_s * fps)))
    return list(range(0, n_frames - w + 1, hop)) if n_frames >= w else []


def kinetic_features(window_m: np.ndarray, fps: float) -> np.ndarray:
    """(3J,): per joint mean horizontal and vertical kinetic energy (½v², m²/s²) and mean |a| (m/s²)."""
    v = np.diff(window_m, axis=0) * fps
    a = np.diff(v, axis=0) * fps
    horizontal = 0.5 * (v[..., 0] ** 2 + v[..., 2] ** 2).mean(axis=0)
    vertical = 0.5 * (v[..., 1] ** 2).mean(axis=0)
    accel = np.linalg.norm(a, axis=-1).mean(axis=0)
    return np.concatenate([horizontal, vertical, accel])


def hips_yaw(positions_m: np.ndarray, skeleton: Skeleton = SKELETON) -> np.ndarray:
    """Facing (T,) radians from the hip joints alone (so any BVH on the skeleton can be measured):
    forward is the left-to-right hip line turned a quarter to the front."""
    lateral = positions_m[:, skeleton.index("leftUpperLeg")] - positions_m[:, skeleton.index("rightUpperLeg")]
    # lateral × up = forward for Gunbu's rest (left hip on +x, facing +z).
    fwd_x, fwd_z = -lateral[:, 2], lateral[:, 0]
    return np.asarray(np.arctan2(fwd_x, fwd_z))


def pose_features(positions_m: np.ndarray, skeleton: Skeleton = SKELETON, facing: bool = False) -> np.ndarray:
    """(T, 3J): joint positions relative to the pelvis, turned so the hips face +z (``facing``: left in
    world axes, the dancer's facing kept)."""
    rel = positions_m - positions_m[:, :1]
    if facing:
        return np.asarray(rel.reshape(len(positions_m), -1))
    yaw = hips_yaw(positions_m, skeleton)
    c, s = np.cos(-yaw)[:, None], np.sin(-yaw)[:, None]
    x, z = rel[..., 0], rel[..., 2]
    out = np.stack([c * x + s * z, rel[..., 1], -s * x + c * z], axis=-1)
    return np.asarray(out.reshape(len(positions_m), -1))


@dataclass(frozen=True)
class Features:
    """The windows' kinetic features (W, 3J) and the sampled pose features (P, 3J) of a set of motion,
    facing removed (``pose``) and in world axes (``pose_world``)."""

    kinetic: np.ndarray
    pose: np.ndarray
    pose_world: np.ndarray

    @property
    def n_windows(self) -> int:
        return int(self.kinetic.shape[0])


def features(
    sequences: Iterable[tuple[np.ndarray, float]],
    skeleton: Skeleton = SKELETON,
    window_s: float = WINDOW_S,
    hop_s: float = HOP_S,
) -> Features:
    """The features of every window of every sequence ``(positions (T, J, 3), fps)``."""
    kin, pose, world = [], [], []
    n_dims = 3 * skeleton.n_joints
    for positions, fps in sequences:
        pos = np.asarray(positions, dtype=float)
        w = int(round(window_s * fps))
        step = max(1, int(round(fps / POSE_HZ)))
        poses, worlds = pose_features(pos, skeleton), pose_features(pos, skeleton, facing=True)
        for start in window_starts(len(pos), fps, window_s, hop_s):
            kin.append(kinetic_features(pos[start : start + w], fps))
            pose.append(poses[start : start + w : step])
            world.append(worlds[start : start + w : step])

    def rows(parts: list[np.ndarray], width: int) -> np.ndarray:
        return np.concatenate(parts).reshape(-1, width) if parts else np.zeros((0, width))

    return Features(kinetic=rows(kin, n_dims), pose=rows(pose, n_dims), pose_world=rows(world, n_dims))


@dataclass(frozen=True)
class Yardstick:
    """The reference set's statistics: standardisation and the Gaussians the distances compare with."""

    kinetic_mean: np.ndarray
    kinetic_std: np.ndarray
    pose_mean: np.ndarray
    pose_std: np.ndarray
    world_mean: np.ndarray
    world_std: np.ndarray
    reference: Features
    # Features that never vary in the reference (the pelvis relative to itself) carry no information.
    kinetic_used: np.ndarray
    pose_used: np.ndarray
    world_used: np.ndarray

    @classmethod
    def of(cls, reference: Features) -> Yardstick:
        if reference.n_windows < 2:
            raise ValueError("the reference set needs at least two windows")
        k_std, p_std = reference.kinetic.std(axis=0), reference.pose.std(axis=0)
        w_std = reference.pose_world.std(axis=0)
        return cls(
            kinetic_mean=reference.kinetic.mean(axis=0),
            kinetic_std=np.maximum(k_std, 1e-9),
            pose_mean=reference.pose.mean(axis=0),
            pose_std=np.maximum(p_std, 1e-9),
            world_mean=reference.pose_world.mean(axis=0),
            world_std=np.maximum(w_std, 1e-9),
            reference=reference,
            kinetic_used=k_std > 1e-9,
            pose_used=p_std > 1e-9,
            world_used=w_std > 1e-9,
        )

    def kinetic(self, f: Features) -> np.ndarray:
        return np.asarray(((f.kinetic - self.kinetic_mean) / self.kinetic_std)[:, self.kinetic_used])

    def pose(self, f: Features) -> np.ndarray:
        return np.asarray(((f.pose - self.pose_mean) / self.pose_std)[:, self.pose_used])

    def pose_world(self, f: Features) -> np.ndarray:
        return np.asarray(((f.pose_world - self.world_mean) / self.world_std)[:, self.world_used])


def frechet_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Fréchet distance between Gaussians fitted to the rows of ``a`` and of ``b``."""
    mu1, mu2 = a.mean(axis=0), b.mean(axis=0)
    s1, s2 = np.atleast_2d(np.cov(a, rowvar=False)), np.atleast_2d(np.cov(b, rowvar=False))
    with warnings.catch_warnings():
        # A nearly singular product still has a usable square root; retried with a ridge if not.
        warnings.simplefilter("ignore")
        covmean = linalg.sqrtm(s1 @ s2)
        if not np.isfinite(covmean).all():
            eps = 1e-6 * np.eye(len(s1))
            covmean = linalg.sqrtm((s1 + eps) @ (s2 + eps))
    covmean = np.real(covmean)
    return float(np.sum((mu1 - mu2) ** 2) + np.trace(s1) + np.trace(s2) - 2.0 * np.trace(covmean))


def diversity(standardised_kinetic: np.ndarray, seed: int = 0) -> float:
    """Mean Euclidean distance between pairs of windows (all pairs, or ``DIVERSITY_PAIRS`` drawn)."""
    x = standardised_kinetic
    n = len(x)
    if n < 2:
        return float("nan")
    if n * (n - 1) // 2 <= DIVERSITY_PAIRS:
        i, j = np.triu_indices(n, k=1)
    else:
        rng = np.random.default_rng(seed)
        i = rng.integers(0, n, DIVERSITY_PAIRS)
        j = (i + rng.integers(1, n, DIVERSITY_PAIRS)) % n
    return float(np.linalg.norm(x[i] - x[j], axis=1).mean())


def realism(yardstick: Yardstick, candidate: Features) -> dict[str, float]:
    """Kinetic and pose Fréchet distances to the reference, and the candidate's diversity."""
    if candidate.n_windows < 2:
        return {
            "kinetic_fid": float("nan"),
            "pose_fid": float("nan"),
            "pose_world_fid": float("nan"),
            "diversity": float("nan"),
            "windows": 0,
        }
    ref = yardstick.reference
    k_ref, k_can = yardstick.kinetic(ref), yardstick.kinetic(candidate)
    return {
        "kinetic_fid": frechet_distance(k_ref, k_can),
        "pose_fid": frechet_distance(yardstick.pose(ref), yardstick.pose(candidate)),
        "pose_world_fid": frechet_distance(yardstick.pose_world(ref), yardstick.pose_world(candidate)),
        "diversity": diversity(k_can),
        "windows": candidate.n_windows,
    }
