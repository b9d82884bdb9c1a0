"""dancers/NN.vrma (VRMC_vrm_animation 1.0): checked by the Khronos glTF validator and played by
@pixiv/three-vrm-animation onto VRM avatars (written by the test, of other heights) in Chromium."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from export_helpers import baked_from_arrays, read_glb, validate_glb
from scipy.spatial.transform import Rotation
from three_vrm_page import three_vrm_missing, three_vrm_page
from vrm_helpers import write_test_vrm

from gunbu.export.vrma import EXTENSION, write_vrma
from gunbu.motion import SKELETON


@pytest.fixture(scope="module")
def baked():
    return baked_from_arrays(2, seconds=4.0)


def test_the_vrma_maps_every_humanoid_bone_and_animates_the_show(baked, tmp_path: Path) -> None:
    gltf, _ = read_glb(write_vrma(baked, 1, tmp_path / "02.vrma"))
    ext = gltf.extensions[EXTENSION]
    assert ext["specVersion"] == "1.0" and EXTENSION in gltf.extensionsUsed
    bones = ext["humanoid"]["humanBones"]
    assert set(bones) == set(SKELETON.joint_names)
    assert all(gltf.nodes[b["node"]].name == name for name, b in bones.items())
    (anim,) = gltf.animations
    hips = bones["hips"]["node"]
    paths = {(ch.target.node, ch.target.path) for ch in anim.channels}
    assert (hips, "translation") in paths
    # Translation only on the hips: the VRMA spec allows no other.
    assert {p for n, p in paths if n != hips} == {"rotation"}
    # The rest pose is the T-pose: no rest rotation on any node.
    assert all(n.rotation is None for n in gltf.nodes)


def test_the_vrma_passes_the_khronos_validator(baked, tmp_path: Path) -> None:
    report = validate_glb(write_vrma(baked, 0, tmp_path / "01.vrma"))
    errors = [m for m in report["issues"]["messages"] if m["severity"] == 0]
    assert report["issues"]["numErrors"] == 0, errors[:5]


@pytest.mark.browser
@pytest.mark.parametrize(("version", "scale"), [("1.0", 1.15), ("0.x", 0.9)])
def test_three_vrm_animation_plays_it_on_a_vrm_of_another_height(
    baked, tmp_path: Path, version: str, scale: float
) -> None:
    if three_vrm_missing():
        pytest.skip(three_vrm_missing() or "")
    vrma = write_vrma(baked, 1, tmp_path / "02.vrma")
    vrm = write_test_vrm(tmp_path / "avatar.vrm", scale=scale, version=version)
    frames = [0, 17, 45, 90, 119]  # not the very end: a looping action wraps to 0 there
    times = [float(baked.times_s[f]) for f in frames]
    with three_vrm_page({"avatar.vrm": vrm, "02.vrma": vrma}) as page:
        got = page.evaluate(
            "([t, b]) => window.play('/f/avatar.vrm', '/f/02.vrma', t, b)",
            [times, ["leftUpperArm", "hips"]],
        )
    assert abs(got["duration"] - baked.times_s[-1]) < 1e-3
    assert got["metaVersion"] == ("1" if version == "1.0" else "0")
    flip = np.array([-1, 1, -1, 1]) if version == "0.x" else np.ones(4)  # 0.x: the model's own axes
    for f, frame in zip(frames, got["frames"], strict=True):
        # A taller avatar's hips are higher (and its steps longer): the translation is scaled by height.
        want = baked.root_pos[1, f] * scale
        assert np.abs(np.array(frame["hips"]) - want).max() < 0.01
        arm = Rotation.from_quat(np.array(frame["bones"]["leftUpperArm"]) * flip)
        err = arm * Rotation.from_quat(baked.rotations[1, f, SKELETON.index("leftUpperArm")]).inv()
        assert np.degrees(err.magnitude()) < 1.0
