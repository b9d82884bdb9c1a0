"""The numpy quaternion maths of the hot paths agree with scipy's Rotation (gunbu.motion.quat)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gunbu.motion import SKELETON, quat
from gunbu.motion.skeleton import _fk_quaternions

A = Rotation.random(500, random_state=1)
B = Rotation.random(500, random_state=2)


def _same(q: np.ndarray, r: Rotation) -> None:
    """Equal as rotations (q and -q are the same rotation)."""
    d = np.abs(np.einsum("nk,nk->n", quat.normalize(q), r.as_quat()))
    assert np.allclose(d, 1.0, atol=1e-12)


def test_product_inverse_and_apply() -> None:
    _same(quat.mul(A.as_quat(), B.as_quat()), A * B)
    _same(quat.inv(A.as_quat()), A.inv())
    v = np.random.default_rng(0).normal(size=(500, 3))
    assert np.allclose(quat.apply(A.as_quat(), v), A.apply(v), atol=1e-12)


@pytest.mark.parametrize("scale", [1.0, 1e-4, 0.0])
def test_rotation_vectors_both_ways(scale: float) -> None:
    v = A.as_rotvec() * scale
    assert np.allclose(quat.to_rotvec(Rotation.from_rotvec(v).as_quat()), v, atol=1e-12)
    _same(quat.from_rotvec(v), Rotation.from_rotvec(v))


def test_matrices_both_ways_match_scipy_exactly_enough() -> None:
    m = A.as_matrix()
    assert np.allclose(quat.to_matrix(A.as_quat() * 3.0), m, atol=1e-14)  # normalised first
    # Same hemisphere as scipy too (the writers see these signs).
    assert np.allclose(quat.from_matrix(m), Rotation.from_matrix(m).as_quat(), atol=1e-14)
    # Each branch of Shepperd's method: rotations by pi about each axis and near identity
    special = Rotation.from_rotvec(np.array([[np.pi, 0, 0], [0, np.pi, 0], [0, 0, np.pi], [1e-9, 0, 0]]))
    assert np.allclose(quat.from_matrix(special.as_matrix()), special.as_quat(), atol=1e-12)


def test_forward_kinematics_matches_quaternion_products() -> None:
    rot = Rotation.random(40 * SKELETON.n_joints, random_state=3).as_quat().reshape(40, -1, 4)
    root = np.random.default_rng(1).normal(size=(40, 3))
    pos, glob = SKELETON.fk_matrices(root, rot)
    ref_pos, ref_glob = _fk_quaternions(SKELETON.parents, root, rot, SKELETON.offsets_m)
    assert np.allclose(pos, ref_pos, atol=1e-12) and np.allclose(glob, ref_glob, atol=1e-12)
