"""scene.glb: structure per docs/SHOW_FORMAT.md, faithful animation, Khronos validator, three.js."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
from export_helpers import (
    VALIDATOR_DIR,
    baked_from_arrays,
    read_glb,
    read_glb_array,
    small_plan,
    validate_glb,
)
from scipy.spatial.transform import Rotation, Slerp

from gunbu.errors import InputError
from gunbu.export import write_glb
from gunbu.export.keyframes import continuous_quaternions, quantize_quaternions, reduce_keyframes
from gunbu.lighting.rig import look_rotation
from gunbu.motion import SKELETON
from gunbu.show.colors import dancer_color


@pytest.fixture()
def glb3(tmp_path: Path) -> tuple[Path, object, object]:
    baked, plan = baked_from_arrays(3), small_plan(3)
    return write_glb(baked, plan, [], tmp_path / "scene.glb"), baked, plan


def test_nodes_are_named_as_the_show_format_says(glb3) -> None:
    path, _baked, _plan = glb3
    gltf, _ = read_glb(path)
    names = [n.name for n in gltf.nodes]
    scene_roots = {gltf.nodes[i].name for i in gltf.scenes[0].nodes}
    assert {"stage", "dancer_01", "dancer_02", "dancer_03"} <= scene_roots
    for k in (1, 2, 3):
        root = gltf.nodes[names.index(f"dancer_{k:02d}")]
        hips = [c for c in root.children if gltf.nodes[c].name == "hips"]
        assert len(hips) == 1
        # The dancer's skeleton under its node: every joint carries its plain VRM humanoid bone name.
        skin = next(s for s in gltf.skins if s.joints[0] == hips[0])
        assert [gltf.nodes[j].name for j in skin.joints] == list(SKELETON.joint_names)
    assert [a.name for a in gltf.animations] == ["show"]
    assert gltf.asset.version == "2.0"


def test_each_dancer_is_a_skinned_mannequin_in_its_own_colour(glb3) -> None:
    path, _baked, _plan = glb3
    gltf, blob = read_glb(path)
    skinned = [n for n in gltf.nodes if n.skin is not None]
    assert len(skinned) == 3
    colours = set()
    for node in skinned:
        skin = gltf.skins[node.skin]
        assert [gltf.nodes[j].name for j in skin.joints] == list(SKELETON.joint_names)
        body = gltf.meshes[node.mesh].primitives[0]
        colours.add(
            tuple(round(c, 4) for c in gltf.materials[body.material].pbrMetallicRoughness.baseColorFactor)
        )
        # A number badge textured per dancer.
        badge = gltf.meshes[node.mesh].primitives[1]
        assert gltf.materials[badge.material].pbrMetallicRoughness.baseColorTexture is not None
        # Inverse bind matrices undo the rest pose: IBM · (rest joint transform) = identity.
        ibm = read_glb_array(gltf, blob, skin.inverseBindMatrices).reshape(-1, 4, 4).transpose(0, 2, 1)
        rest = SKELETON.fk(
            np.array([[0.0, SKELETON.standing_hips_height_m, 0.0]]), SKELETON.identity_rotations(1)
        )[0]
        for j in range(SKELETON.n_joints):
            m = np.eye(4)
            m[:3, 3] = rest[j]
            assert np.allclose(ibm[j] @ m, np.eye(4), atol=1e-5)
    assert len(colours) == 3
    assert dancer_color(0) != dancer_color(1)


def test_mannequin_stands_on_the_floor_and_has_human_height(glb3) -> None:
    path, _baked, _plan = glb3
    gltf, _ = read_glb(path)
    node = next(n for n in gltf.nodes if n.skin is not None)
    pos = gltf.accessors[gltf.meshes[node.mesh].primitives[0].attributes.POSITION]
    assert abs(pos.min[1]) < 0.01  # soles at y = 0 in the bind pose
    assert 1.6 < pos.max[1] < 1.85
    assert pos.max[2] > 0.1  # the toes point at the audience (+z)


def test_animation_reproduces_the_baked_motion_within_the_key_tolerance(glb3) -> None:
    path, baked, _plan = glb3
    gltf, blob = read_glb(path)
    anim = gltf.animations[0]
    # Which dancer a joint belongs to: its skin (the joints' names are the plain bone names).
    dancer_of = {j: k for k, skin in enumerate(gltf.skins) for j in skin.joints}
    seen = set()
    for ch in anim.channels:
        if ch.target.node not in dancer_of:
            continue
        k = dancer_of[ch.target.node]
        bone = gltf.nodes[ch.target.node].name
        s = anim.samplers[ch.sampler]
        t = read_glb_array(gltf, blob, s.input)[:, 0]
        out = read_glb_array(gltf, blob, s.output)
        assert t[0] == 0.0 and abs(t[-1] - baked.times_s[-1]) < 1e-5 and np.all(np.diff(t) > 0)
        if ch.target.path == "translation":
            assert bone == "hips"
            got = np.stack([np.interp(baked.times_s, t, out[:, i]) for i in range(3)], axis=1)
            assert np.abs(got - baked.root_pos[k]).max() < 0.0021
        else:
            # What a glTF viewer plays: slerp between the kept keys, at every show frame.
            got = Slerp(t, Rotation.from_quat(out))(np.clip(baked.times_s, t[0], t[-1]))
            want = Rotation.from_quat(baked.rotations[k, :, SKELETON.index(bone)])
            assert np.degrees((got * want.inv()).magnitude()).max() < 0.6
            # Neighbouring keys in one hemisphere, so LINEAR (slerp) takes the short way.
            assert (np.einsum("ij,ij->i", out[1:], out[:-1]) > 0).all()
        seen.add((k, bone, ch.target.path))
    for k in range(3):
        assert (k, "hips", "translation") in seen
        assert (k, "leftUpperArm", "rotation") in seen
    # A joint that never moves gets no channel: its rest rotation sits on the node.
    assert (0, "rightLowerLeg", "rotation") not in seen


def test_keyframe_reduction_keeps_fast_moves_dense_and_slow_moves_sparse() -> None:
    t = np.linspace(0.0, 4.0, 121)
    slow = Rotation.from_euler("y", (10.0 * t)[:, None], degrees=True).as_quat()
    fast = Rotation.from_euler("y", (40.0 * np.sin(2 * np.pi * 3 * t))[:, None], degrees=True).as_quat()
    keep = reduce_keyframes(np.stack([slow, fast], axis=1), rotation=True, tolerance=np.radians(0.5))
    assert keep[:, 0].all() and keep[:, -1].all()
    assert keep[0].sum() <= 121 // 8 + 2  # a steady turn needs only the block ends
    assert keep[1].sum() > 4 * keep[0].sum()


def test_channels_keeping_the_same_frames_share_one_time_accessor(glb3) -> None:
    path, _baked, _plan = glb3
    gltf, blob = read_glb(path)
    inputs = [gltf.animations[0].samplers[c.sampler].input for c in gltf.animations[0].channels]
    contents = {read_glb_array(gltf, blob, i).tobytes() for i in set(inputs)}
    assert len(contents) == len(set(inputs)) < len(inputs)


def test_dancer_count_mismatch_is_refused(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="dancers"):
        write_glb(baked_from_arrays(2), small_plan(3), [], tmp_path / "x.glb")


def test_quaternions_are_made_continuous_and_quantised_to_unit_length() -> None:
    q = Rotation.from_euler("y", np.linspace(0, 720, 50)[:, None], degrees=True).as_quat()
    q[::3] *= -1.0
    c = continuous_quaternions(q)
    assert (np.einsum("ij,ij->i", c[1:], c[:-1]) > 0).all()
    assert np.allclose(np.abs(np.einsum("ij,ij->i", c, q)), 1.0)
    s = quantize_quaternions(c).astype(float) / 32767.0
    assert np.allclose(np.linalg.norm(s, axis=1), 1.0, atol=1e-4)


def test_look_rotation_points_the_local_minus_z_axis_along_the_beam() -> None:
    dirs = np.array([[0.0, -1.0, 0.0], [0.3, -0.8, 0.5], [0.0, 0.0, 1.0], [-1.0, -0.2, 0.0]])
    q = look_rotation(dirs)
    got = Rotation.from_quat(q).apply(np.array([0.0, 0.0, -1.0]))
    assert np.allclose(got, dirs / np.linalg.norm(dirs, axis=1, keepdims=True), atol=1e-9)


def test_khronos_validator_reports_no_errors(glb3) -> None:
    path, _baked, _plan = glb3
    report = validate_glb(path)
    errors = [m for m in report["issues"]["messages"] if m["severity"] == 0]
    assert report["issues"]["numErrors"] == 0, errors[:5]


def test_three_js_gltf_loader_parses_the_scene(glb3) -> None:
    path, baked, _plan = glb3
    if not (VALIDATOR_DIR / "node_modules" / "three").is_dir():
        pytest.skip("three is not installed; run 'cd tools/gltf-validate && npm ci'")
    res = subprocess.run(
        ["node", str(VALIDATOR_DIR / "load_three.mjs"), str(path)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert res.returncode == 0, res.stderr[-500:]
    info = json.loads(res.stdout.strip().splitlines()[-1])
    assert info["skinned"] == 9  # body, badge and accent (visor, gloves, shoes) primitives per dancer
    assert [a["name"] for a in info["animations"]] == ["show"]
    assert abs(info["animations"][0]["duration"] - baked.times_s[-1]) < 1e-3
    # three.js makes repeated names unique (hips, hips_1, …); the dancers' nodes keep their ids.
    assert "hips" in info["names"] and "hips_2" in info["names"] and "dancer_03" in info["names"]


def test_the_same_show_gives_the_same_glb_bytes(tmp_path: Path) -> None:
    a = write_glb(baked_from_arrays(2), small_plan(2), [], tmp_path / "a.glb").read_bytes()
    b = write_glb(baked_from_arrays(2), small_plan(2), [], tmp_path / "b.glb").read_bytes()
    assert a == b


def test_the_scene_has_audience_top_and_section_cameras(glb3) -> None:
    path, baked, plan = glb3
    gltf, _ = read_glb(path)
    names = [n.name for n in gltf.nodes]
    scene_roots = {gltf.nodes[i].name for i in gltf.scenes[0].nodes}
    assert {"camera_audience", "camera_top", "camera_sections"} <= scene_roots
    for name in ("camera_audience", "camera_top", "camera_sections"):
        node = gltf.nodes[names.index(name)]
        cam = gltf.cameras[node.camera]
        assert cam.type == "perspective" and cam.perspective.yfov == pytest.approx(np.radians(30))
        forward = Rotation.from_quat(node.rotation).apply([0.0, 0.0, -1.0])
        to_stage = -np.asarray(node.translation) / np.linalg.norm(node.translation)
        assert forward @ to_stage > 0.9  # it looks at the stage
    audience = gltf.nodes[names.index("camera_audience")]
    assert audience.translation[2] > plan.stage.depth_m / 2 and audience.translation[1] > 1.0
    top = gltf.nodes[names.index("camera_top")]
    assert Rotation.from_quat(top.rotation).apply([0.0, 0.0, -1.0])[1] < -0.9  # looking down


def test_the_section_camera_cuts_at_each_section_and_frames_every_dancer(tmp_path: Path) -> None:
    baked, plan = baked_from_arrays(3, seconds=26.0), small_plan(3)  # the song's two sections
    path = write_glb(baked, plan, [], tmp_path / "scene.glb")
    gltf, blob = read_glb(path)
    node = [n.name for n in gltf.nodes].index("camera_sections")
    anim = gltf.animations[0]
    samplers = {c.target.path: anim.samplers[c.sampler] for c in anim.channels if c.target.node == node}
    assert set(samplers) == {"translation", "rotation"}
    assert {s.interpolation for s in samplers.values()} == {"STEP"}
    times = read_glb_array(gltf, blob, samplers["translation"].input)[:, 0]
    assert list(times) == pytest.approx([s.start_s for s in plan.music.sections])
    eye = read_glb_array(gltf, blob, samplers["translation"].output)
    rot = read_glb_array(gltf, blob, samplers["rotation"].output)
    tan_v = np.tan(np.radians(15))
    for k, start in enumerate(times):
        end = times[k + 1] if k + 1 < len(times) else baked.times_s[-1]
        frames = (baked.times_s >= start) & (baked.times_s <= end)
        cam = Rotation.from_quat(rot[k])
        for d in range(baked.n_dancers):
            local = cam.inv().apply(baked.root_pos[d, frames] - eye[k])
            assert np.all(local[:, 2] < 0)
            assert np.all(np.abs(local[:, 0] / local[:, 2]) < tan_v * 16 / 9)
            assert np.all(np.abs(local[:, 1] / local[:, 2]) < tan_v)
    report = validate_glb(path)  # with the STEP camera channels
    assert report["issues"]["numErrors"] == 0, [
        m for m in report["issues"]["messages"] if m["severity"] == 0
    ][:5]


def test_dancers_of_one_pose_share_their_tracks_and_the_bytes_stay(tmp_path: Path) -> None:
    """Dancers dancing one pose (the bake's pose_of) have their shared joints' tracks computed once;
    scene.glb is the same file as when every dancer's are computed."""
    from dataclasses import replace

    from gunbu.show.bake import SHARED_JOINTS

    baked, plan = baked_from_arrays(3), small_plan(3)
    rot = baked.rotations.copy()
    shared = sorted(SHARED_JOINTS)
    rot[2][:, shared] = rot[0][:, shared]
    knee = SKELETON.index("leftLowerLeg")
    assert knee not in SHARED_JOINTS
    frames = rot.shape[1]
    bend = np.linspace(0, 40, frames)[:, None]
    rot[2][:, knee] = Rotation.from_euler("x", bend, degrees=True).as_quat()
    baked = replace(baked, rotations=rot)
    alone = write_glb(baked, plan, [], tmp_path / "alone.glb").read_bytes()
    together = write_glb(replace(baked, pose_of=np.array([0, 1, 0])), plan, [], tmp_path / "shared.glb")
    assert together.read_bytes() == alone
