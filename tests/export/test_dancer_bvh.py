"""dancers/NN.bvh: each dancer's motion as BVH (cm, y up, root hips), readable again."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from export_helpers import baked_from_arrays
from scipy.spatial.transform import Rotation

from gunbu.errors import InputError
from gunbu.export import write_dancer_bvh, write_dancer_bvhs
from gunbu.export.dancer_bvh import background_bvhs
from gunbu.motion import SKELETON
from gunbu.motion.bvh import local_rotations, read_bvh


def test_each_dancer_bvh_reads_back_to_the_baked_motion(tmp_path: Path) -> None:
    baked = baked_from_arrays(2, seconds=2.0)
    for k in range(2):
        path = write_dancer_bvh(baked, k, tmp_path / f"{k + 1:02d}.bvh")
        skel, motion = read_bvh(path)
        assert skel.names[0] == "hips"
        assert set(skel.names) == set(SKELETON.joint_names)
        assert motion.shape[0] == baked.n_frames
        assert skel.frame_time_s == pytest.approx(1.0 / baked.fps, abs=1e-6)
        # Centimetres, y up: the root channels are the hips position times 100.
        assert np.allclose(motion[:, :3], baked.root_pos[k] * 100.0, atol=0.006)
        rot = local_rotations(skel, motion)
        for name in ("hips", "leftUpperArm"):
            got = Rotation.from_quat(rot[:, skel.index(name)])
            want = Rotation.from_quat(baked.rotations[k, :, SKELETON.index(name)])
            assert np.degrees((got * want.inv()).magnitude()).max() < 0.03


def test_a_dancer_outside_the_show_is_refused(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="dancer 5"):
        write_dancer_bvh(baked_from_arrays(2), 5, tmp_path / "06.bvh")


def test_three_js_bvh_loader_opens_a_dancer_file(tmp_path: Path) -> None:
    import json
    import shutil
    import subprocess

    from export_helpers import VALIDATOR_DIR

    if shutil.which("node") is None or not (VALIDATOR_DIR / "node_modules" / "three").is_dir():
        pytest.skip("needs node and three (cd tools/gltf-validate && npm ci)")
    baked = baked_from_arrays(2, seconds=2.0)
    path = write_dancer_bvh(baked, 1, tmp_path / "02.bvh")
    res = subprocess.run(
        ["node", str(VALIDATOR_DIR / "load_bvh_three.mjs"), str(path)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert res.returncode == 0, res.stderr[-400:]
    info = json.loads(res.stdout)
    assert info["bones"][0] == "hips"
    assert set(SKELETON.joint_names) <= set(info["bones"])
    assert info["duration"] == pytest.approx(baked.times_s[-1], abs=1e-3)


def test_dancers_of_one_pose_are_written_as_one_at_a_time(tmp_path: Path) -> None:
    import dataclasses

    baked = baked_from_arrays(4, seconds=2.0)
    rot = baked.rotations.copy()
    rot[2] = rot[0]  # dancer 2 dances dancer 0's pose, but for its own legs
    knee = SKELETON.index("rightLowerLeg")
    rot[2, :, knee] = Rotation.from_euler(
        "x", np.linspace(0, 40, baked.n_frames)[:, None], degrees=True
    ).as_quat()
    baked = dataclasses.replace(baked, rotations=rot, pose_of=np.array([0, 1, 0, 3]))
    paths = write_dancer_bvhs(baked, [tmp_path / f"all_{k}.bvh" for k in range(4)])
    for k, path in enumerate(paths):
        alone = write_dancer_bvh(baked, k, tmp_path / f"one_{k}.bvh")
        assert path.read_bytes() == alone.read_bytes()
    with pytest.raises(InputError, match="3 BVH paths"):
        write_dancer_bvhs(baked, paths[:3])


def test_the_files_written_by_a_second_process_are_the_same(tmp_path: Path) -> None:
    baked = baked_from_arrays(3, seconds=2.0)
    here = write_dancer_bvhs(baked, [tmp_path / f"here_{k}.bvh" for k in range(3)])
    there = [tmp_path / f"there_{k}.bvh" for k in range(3)]
    with background_bvhs(baked, there) as job:
        assert sys.platform != "linux" or job.pid > 0  # a second process on Linux (no other threads)
    assert [p.read_bytes() for p in there] == [p.read_bytes() for p in here]


def test_a_second_process_that_cannot_write_says_why(tmp_path: Path) -> None:
    missing = tmp_path / "no such folder"
    with pytest.raises(InputError, match="cannot write the BVH file"):
        with background_bvhs(baked_from_arrays(2), [missing / "01.bvh", missing / "02.bvh"]):
            pass


def test_work_failing_beside_the_second_process_stops_it(tmp_path: Path) -> None:
    import os

    job = background_bvhs(baked_from_arrays(2, seconds=60.0), [tmp_path / "01.bvh", tmp_path / "02.bvh"])
    with pytest.raises(RuntimeError, match="scene"):
        with job:
            raise RuntimeError("the scene failed")
    if job.pid:  # stopped and waited for: no child of that number is left
        with pytest.raises(ChildProcessError):
            os.waitpid(job.pid, os.WNOHANG)
