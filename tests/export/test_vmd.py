"""dancers/NN.vmd and camera.vmd: read back by pypmxvmd (an independent VMD parser) and posed on a
standard-proportion MMD model (tests/export/mmd_model.py), against the dancers' BVH."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from export_helpers import baked_from_arrays
from scipy.spatial.transform import Rotation

from gunbu.errors import InputError
from gunbu.export import write_dancer_bvh
from gunbu.export.vmd import MMD_BONES, write_camera_vmd, write_dancer_vmd, write_mmd_readme
from gunbu.export.vmd.keys import CURVES, interpolation_error, reduce_keys
from gunbu.export.vmd.writer import sjis
from gunbu.motion import SKELETON, Library
from gunbu.motion.bvh import local_rotations, read_bvh
from gunbu.show.bake import bake
from gunbu.stage import Stage

pypmxvmd = pytest.importorskip("pypmxvmd", reason="the VMD tests read the files with pypmxvmd (dev extra)")
import mmd_model  # noqa: E402  (needs pypmxvmd only when called)


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    """The demo song planned for four dancers, baked at 30 fps, with its VMD and BVH files."""
    from gunbu.choreo import plan as make_plan
    from gunbu.demo import write_demo_song
    from gunbu.music import analyze

    folder = tmp_path_factory.mktemp("mmd")
    song = write_demo_song("paper1", folder / "paper1.mid")
    library = Library.load_builtin()
    plan = make_plan(analyze(song), 4, library, Stage(), 0)
    baked = bake(plan, library, fps=30)
    for k in range(plan.n_dancers):
        write_dancer_vmd(baked, k, folder / f"{k + 1:02d}.vmd")
        write_dancer_bvh(baked, k, folder / f"{k + 1:02d}.bvh")
    write_camera_vmd(baked, folder / "camera.vmd")
    return baked, folder


def test_pypmxvmd_reads_every_standard_bone(demo) -> None:
    baked, folder = demo
    motion = pypmxvmd.load_vmd(str(folder / "01.vmd"))
    assert motion.header.version == 2 and motion.header.model_name == "Gunbu dancer"
    names = {f.bone_name for f in motion.bone_frames}
    assert names == set(MMD_BONES)
    for name in ("センター", "グルーブ", "上半身2", "左ひじ", "右足首", "左足ＩＫ", "右つま先ＩＫ"):
        assert name in names
    frames = [f.frame_number for f in motion.bone_frames]
    assert min(frames) == 0 and max(frames) == baked.n_frames - 1
    assert not any(f.physics_disabled for f in motion.bone_frames)
    # keys were reduced: far fewer than one per bone per frame
    assert len(motion.bone_frames) < 0.5 * len(MMD_BONES) * baked.n_frames


def _bvh_joints(path: Path) -> np.ndarray:
    skel, motion = read_bvh(path)
    rot = local_rotations(skel, motion)
    order = [skel.index(n) for n in SKELETON.joint_names]
    return SKELETON.fk(motion[:, :3] / 100.0, rot[:, order])


@pytest.mark.parametrize("dancer", [0, 3])
def test_hips_wrists_and_ankles_on_a_standard_model_agree_with_the_bvh(demo, dancer: int) -> None:
    baked, folder = demo
    want = _bvh_joints(folder / f"{dancer + 1:02d}.bvh")
    got = mmd_model.pose(folder / f"{dancer + 1:02d}.vmd", baked.n_frames)
    pairs = {"下半身": "hips", "左手首": "leftHand", "右手首": "rightHand", "左足首": "leftFoot"}
    pairs |= {"右足首": "rightFoot", "左足ＩＫ": "leftFoot", "右足ＩＫ": "rightFoot", "頭": "head"}
    for bone, joint in pairs.items():
        err = np.linalg.norm(got[bone] - want[:, SKELETON.index(joint)], axis=1)
        assert err.max() < 0.02, f"{bone}: {err.max() * 100:.2f} cm from the BVH's {joint}"


def test_the_rest_pose_lifts_the_standard_models_a_pose_arms() -> None:
    baked = baked_from_arrays(1, seconds=0.5)
    rest = baked.rotations.copy()
    rest[...] = [0.0, 0.0, 0.0, 1.0]
    root = np.tile([[[0.5, SKELETON.standing_hips_height_m, -1.0]]], (1, rest.shape[1], 1))
    from gunbu.export.vmd import dancer_records

    still = type(baked)(
        fps=baked.fps,
        times_s=baked.times_s,
        root_pos=root,
        rotations=rest,
        energy_per_count=baked.energy_per_count,
    )
    rec = dancer_records(still, 0)
    by_name = {n.decode("shift_jis"): r for n, r in zip(rec["name"], rec, strict=True)}
    # a T-pose is the A-pose arms raised by 35° (the left arm about +z in MMD's mirrored axes)
    for bone, sign in (("左腕", 1.0), ("右腕", -1.0)):
        z = Rotation.from_quat(by_name[bone]["rotation"]).as_euler("xyz", degrees=True)
        assert z == pytest.approx([0.0, 0.0, sign * 35.0], abs=1e-3)
    # stage metres → MMD units, z mirrored: 0.5 m right, 1 m upstage = 6.25 units, +12.5 units
    assert by_name["センター"]["position"] == pytest.approx([6.25, 0.0, 12.5], abs=1e-4)
    assert by_name["グルーブ"]["position"] == pytest.approx([0.0, 0.0, 0.0], abs=1e-4)
    # a still dancer needs one key at each end per bone
    assert len(rec) == 2 * len(MMD_BONES)


def test_key_reduction_keeps_every_frame_within_the_tolerance() -> None:
    t = np.linspace(0, 4 * np.pi, 300)
    pos = np.column_stack([np.sin(t), 0.3 * t, np.cos(2 * t)])
    rot = Rotation.from_rotvec(np.column_stack([0.8 * np.sin(t), 0.2 * t, np.zeros_like(t)])).as_quat()
    keys, curves = reduce_keys(pos, rot, 0.01, np.radians(0.5))
    assert keys[0] == 0 and keys[-1] == len(t) - 1 and len(curves) == len(keys)
    assert len(keys) < len(t) / 3
    err, chosen = interpolation_error(pos, rot, keys, (0.01, np.radians(0.5)))
    assert err.max() <= 1.0 and list(chosen) == list(curves)
    assert set(curves) - {0}  # some segments ease in or out
    linear, _ = reduce_keys(pos, rot, 0.01, np.radians(0.5), curves=CURVES[:1])
    assert len(keys) < len(linear)
    fewer, _ = reduce_keys(pos, rot, 0.05, np.radians(2.0))
    assert len(fewer) < len(keys)


def test_the_camera_keeps_every_dancer_in_the_picture(demo) -> None:
    baked, folder = demo
    motion = pypmxvmd.load_vmd(str(folder / "camera.vmd"))
    cams = sorted(motion.camera_frames, key=lambda c: c.frame_number)
    assert motion.is_camera_motion() and len(cams) >= 2
    assert all(c.fov == 30 for c in cams)
    for c in cams:
        # three.js MMDLoader's reading: mirror z (and the x, y rotations), eye = target + R(0, 0, -d)
        target = np.array(c.position) * [1, 1, -1] * 0.08
        r = np.array(c.rotation)
        rot = Rotation.from_euler("XYZ", [r[0], r[1], -r[2]], degrees=True)  # pypmxvmd gives degrees
        eye = target + rot.apply([0.0, 0.0, -c.distance * 0.08])
        assert eye[2] > target[2] + 5.0 and eye[1] > 1.0  # in the audience, above the floor
        f = min(c.frame_number, baked.n_frames - 1)
        for hips in baked.root_pos[:, f]:
            to = rot.inv().apply(hips - eye)  # camera space: looking down −z
            assert to[2] < 0
            assert (
                abs(to[1] / to[2]) < np.tan(np.radians(15))
                and abs(to[0] / to[2]) < np.tan(np.radians(15)) * 16 / 9
            )


def test_the_readme_tells_how_to_load_the_files(tmp_path: Path) -> None:
    text = write_mmd_readme(tmp_path).read_text(encoding="utf-8")
    for words in ("MikuMikuDance", "MikuMikuMoving", "mmd_tools", "camera.vmd", "0.08", "30 fps"):
        assert words in text


def test_bad_input_is_one_error(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="dancer 3"):
        write_dancer_vmd(baked_from_arrays(2), 3, tmp_path / "04.vmd")
    with pytest.raises(InputError, match="at most 15"):
        sjis("とても長いボーンの名前です", 15)
    with pytest.raises(InputError, match="cannot write the VMD"):
        write_dancer_vmd(baked_from_arrays(1), 0, tmp_path / "no" / "such" / "01.vmd")


def test_the_same_show_gives_the_same_vmd_bytes(tmp_path: Path) -> None:
    a = write_dancer_vmd(baked_from_arrays(2), 1, tmp_path / "a.vmd").read_bytes()
    b = write_dancer_vmd(baked_from_arrays(2), 1, tmp_path / "b.vmd").read_bytes()
    assert a == b and len(a) > 1000
