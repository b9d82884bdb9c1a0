"""The skeleton: VRM names, proportions of a 1.7 m dancer, the stated T-pose, and forward kinematics."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from gunbu.errors import InputError
from gunbu.motion import SKELETON
from gunbu.motion.skeleton import END_SITES_M, SOLE_HEIGHT_M

VRM_REQUIRED = (
    "hips",
    "spine",
    "chest",
    "neck",
    "head",
    "leftUpperArm",
    "leftLowerArm",
    "leftHand",
    "rightUpperArm",
    "rightLowerArm",
    "rightHand",
    "leftUpperLeg",
    "leftLowerLeg",
    "leftFoot",
    "rightUpperLeg",
    "rightLowerLeg",
    "rightFoot",
)


def rest_positions() -> np.ndarray:
    return SKELETON.fk(
        np.array([[0.0, SKELETON.standing_hips_height_m, 0.0]]), SKELETON.identity_rotations(1)
    )[0]


def test_joint_names_are_vrm_humanoid_bones_with_hips_first():
    assert SKELETON.joint_names[0] == "hips"
    assert set(VRM_REQUIRED) <= set(SKELETON.joint_names)
    assert all(SKELETON.parents[j] < j for j in range(1, SKELETON.n_joints))
    assert SKELETON.parents[0] == -1


def test_rest_pose_is_a_t_pose_facing_the_audience_with_feet_on_the_floor():
    p = rest_positions()
    i = SKELETON.index
    assert p[i("leftHand"), 0] > 0.6 and abs(p[i("leftHand"), 1] - p[i("leftUpperArm"), 1]) < 1e-9
    assert p[i("rightHand"), 0] < -0.6
    assert p[i("leftToes"), 2] > p[i("leftFoot"), 2]  # toes point to +z, the audience
    for foot in ("leftFoot", "rightFoot", "leftToes", "rightToes"):
        assert p[i(foot), 1] - SOLE_HEIGHT_M[foot] == pytest.approx(0.0, abs=1e-9)


def test_proportions_are_those_of_a_1_7_m_dancer():
    p = rest_positions()
    head_top = p[SKELETON.index("head"), 1] + END_SITES_M["head"][1]
    assert 1.65 <= head_top <= 1.75
    assert 0.9 <= SKELETON.standing_hips_height_m <= 1.0
    span = 2 * (p[SKELETON.index("leftHand"), 0] + END_SITES_M["leftHand"][0])
    assert abs(span - head_top) < 0.12  # arm span about equals height


def test_mirror_index_swaps_left_and_right_and_is_its_own_inverse():
    m = SKELETON.mirror_index
    assert np.array_equal(m[m], np.arange(SKELETON.n_joints))
    assert SKELETON.joint_names[m[SKELETON.index("leftHand")]] == "rightHand"
    assert m[SKELETON.index("spine")] == SKELETON.index("spine")


def test_turning_the_hips_turns_the_whole_body():
    rot = SKELETON.identity_rotations(1)
    rot[0, 0] = Rotation.from_euler("y", 90, degrees=True).as_quat()
    p = SKELETON.fk(np.array([[0.0, 0.95, 0.0]]), rot)[0]
    # a quarter turn to the left (+yaw) moves the left hand from +x to -z
    assert p[SKELETON.index("leftHand"), 2] < -0.6
    assert abs(p[SKELETON.index("leftHand"), 0]) < 1e-9


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 6), st.integers(0, 2**32 - 1))
def test_fk_keeps_every_bone_length(n_frames, seed):
    rng = np.random.default_rng(seed)
    rot = Rotation.random(n_frames * SKELETON.n_joints, random_state=seed).as_quat()
    rot = rot.reshape(n_frames, SKELETON.n_joints, 4)
    root = rng.normal(size=(n_frames, 3))
    p = SKELETON.fk(root, rot)
    assert p.shape == (n_frames, SKELETON.n_joints, 3)
    assert np.allclose(p[:, 0], root)
    for j in range(1, SKELETON.n_joints):
        length = np.linalg.norm(p[:, j] - p[:, SKELETON.parents[j]], axis=1)
        assert np.allclose(length, np.linalg.norm(SKELETON.offsets_m[j]))


def test_fk_rejects_mismatched_shapes_with_a_clear_error():
    with pytest.raises(InputError, match="fk needs"):
        SKELETON.fk(np.zeros((3, 3)), SKELETON.identity_rotations(2))


def test_split_kinematics_is_forward_kinematics_to_the_bit():
    """The bake shares one pose's orientations between dancers and re-solves only the legs: the
    two halves (orientations, positions) and a partial recomputation give fk_matrices' numbers."""
    from gunbu.motion.skeleton import reoriented

    rng = np.random.default_rng(3)
    rot, root = rng.normal(size=(50, SKELETON.n_joints, 4)), rng.normal(size=(50, 3))
    glob = SKELETON.orientations(rot)
    pos, mats = SKELETON.fk_matrices(root, rot)
    assert np.array_equal(SKELETON.positions(root, glob).transpose(2, 0, 1), pos)
    assert np.array_equal(glob.transpose(3, 0, 1, 2), mats)
    legs = [SKELETON.index(n) for n in ("leftUpperLeg", "leftFoot", "rightLowerLeg")]
    rot[:, legs] = rng.normal(size=(50, len(legs), 4))
    pos, mats = SKELETON.fk_matrices(root, rot)
    again = reoriented(SKELETON.parents, glob, rot, legs)
    assert np.array_equal(SKELETON.positions(root, again).transpose(2, 0, 1), pos)
    assert all(np.array_equal(again[j].transpose(2, 0, 1), mats[:, j]) for j in range(SKELETON.n_joints))
