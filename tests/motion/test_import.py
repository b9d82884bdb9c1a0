"""Motion beats, tempo, cutting into primitives, tags, and the import-bvh / retarget commands."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gunbu.cli import main
from gunbu.errors import InputError
from gunbu.motion import bvh, segment
from gunbu.motion.clip import n_frames_for
from gunbu.motion.importer import import_bvh_files, import_take, retarget_file
from gunbu.motion.library import Library
from gunbu.motion.skeleton import SKELETON
from gunbu.progress import Progress

ARMS = ("leftUpperArm", "leftLowerArm", "rightUpperArm", "rightLowerArm")
LEGS = ("leftUpperLeg", "leftLowerLeg", "rightUpperLeg", "rightLowerLeg")


def beat_dance(
    bpm: float = 100.0,
    fps: float = 30.0,
    seconds: float = 12.0,
    arms: float = 1.0,
    legs: float = 1.0,
    walk_m_s: float = 0.0,
    start_s: float = 0.0,
):  # noqa: ANN201
    """Every moving joint swings as cos(pi * beats), so the body stops exactly on each count."""
    t = np.arange(int(seconds * fps)) / fps
    sway = np.cos(np.pi * (t - start_s) * bpm / 60.0)
    rv = np.zeros((len(t), SKELETON.n_joints, 3))
    for side, s in (("left", 1.0), ("right", -1.0)):
        rv[:, SKELETON.index(f"{side}UpperArm"), 2] = -s * (0.8 + 0.6 * arms * sway)
        rv[:, SKELETON.index(f"{side}LowerArm"), 1] = -s * (0.6 + 0.5 * arms * sway)
        rv[:, SKELETON.index(f"{side}UpperLeg"), 0] = -(0.3 + 0.25 * legs * s * sway)
        rv[:, SKELETON.index(f"{side}LowerLeg"), 0] = 0.5 + 0.4 * legs * s * sway
    rot = Rotation.from_rotvec(rv.reshape(-1, 3)).as_quat().reshape(len(t), SKELETON.n_joints, 4)
    root = np.stack([np.zeros_like(t), 0.9 + 0.02 * legs * sway, walk_m_s * t], axis=1)
    return root, rot


def write(tmp_path, name: str, **kw):  # noqa: ANN001, ANN201
    root, rot = beat_dance(**kw)
    return bvh.write_bvh(tmp_path / name, SKELETON, root, rot, kw.get("fps", 30.0))


@pytest.mark.parametrize("bpm, fps", [(100.0, 30.0), (128.0, 60.0), (90.0, 120.0)])
def test_motion_beats_give_the_tempo_and_counts_of_the_dance(bpm, fps):
    root, rot = beat_dance(bpm=bpm, fps=fps, start_s=0.13)
    grid = segment.beat_grid(SKELETON.fk(root, rot), fps)
    assert grid.tempo_bpm == pytest.approx(bpm, abs=1.0)
    # The counts fall where the body stops: t = 0.13 s + k beats.
    true_counts = (0.13 + np.arange(40) * 60.0 / bpm) * fps
    inside = true_counts[true_counts < len(root) - 2]
    nearest = np.abs(grid.beats[:, None] - inside[None, :]).min(axis=0)
    assert np.median(nearest) < 1.0 and grid.coherence > 0.8


def test_counts_of_built_in_moves_danced_at_a_known_tempo_are_found():
    from dataclasses import replace

    from gunbu.motion.blend import blend_join
    from gunbu.motion.retime import retime

    lib = Library.load_builtin()
    pool = [n for n in lib.names() if lib.get(n).tags.category in ("step", "arm", "full_body")]
    rng = np.random.default_rng(7)
    bpm, fps = 112.0, 30.0
    roots, rots, counts_at, start, prev = [], [], [], 0, None
    while len(counts_at) < 40:
        clip = retime(lib.get(pool[int(rng.integers(len(pool)))]), bpm, fps)
        if prev is not None:
            clip = blend_join(prev, replace(clip, root_pos=clip.root_pos + prev.root_pos[-1] * [1, 0, 1]))
        prev = clip
        roots.append(clip.root_pos[:-1])
        rots.append(clip.rotations[:-1])
        counts_at += [start + i * 60 * fps / bpm for i in range(clip.counts)]
        start += clip.n_frames - 1
    grid = segment.beat_grid(SKELETON.fk(np.concatenate(roots), np.concatenate(rots)), fps)
    assert grid.tempo_bpm == pytest.approx(bpm, rel=0.02)
    cuts = np.array([p.start for p in segment.cut(grid)])
    off_counts = np.abs(cuts[:, None] - np.array(counts_at)[None, :]).min(axis=1) * bpm / (60 * fps)
    assert np.median(off_counts) < 0.2  # a grid unrelated to the moves would sit 0.25 off


def test_a_known_tempo_is_kept_and_only_the_counts_are_placed(tmp_path):
    root, rot = beat_dance(bpm=100.0, start_s=0.2)
    grid = segment.beat_grid(SKELETON.fk(root, rot), 30.0, tempo_bpm=50.0)  # counted in half time
    assert grid.tempo_bpm == 50.0
    assert np.allclose(np.diff(grid.beats), 36.0)
    assert min(abs(grid.beats[0] - 6.0), abs(grid.beats[0] - 24.0)) < 1.0  # on a stop: 0.2 s + k beats
    path = write(tmp_path, "slow.bvh", bpm=100.0, seconds=8.0)
    clips = import_bvh_files([path], tmp_path / "lib", Progress(quiet=True), tempo_bpm=100.0)
    assert all(c.tempo_bpm == pytest.approx(100.0, rel=0.02) for c in clips)
    with pytest.raises(InputError, match="out of range"):
        import_take(path, tempo_bpm=0.0)


def test_primitives_are_1_2_4_or_8_counts_and_tile_the_beat_grid():
    root, rot = beat_dance(bpm=120.0, seconds=11.0)
    grid = segment.beat_grid(SKELETON.fk(root, rot), 30.0)
    pieces = segment.cut(grid)
    assert {p.counts for p in pieces} <= {1, 2, 4, 8}
    assert all(a.end == b.start for a, b in zip(pieces, pieces[1:], strict=False))
    assert sum(p.counts for p in pieces) == len(grid.beats) - 1
    assert max(p.counts for p in pieces) >= 4  # phrases, not a pile of single counts


def test_tags_follow_where_the_body_moves():
    fps = 30.0
    arms_root, arms_rot = beat_dance(legs=0.0, seconds=2.4)
    legs_root, legs_rot = beat_dance(arms=0.0, seconds=2.4)
    still_root, still_rot = beat_dance(arms=0.0, legs=0.0, seconds=2.4)
    walk_root, walk_rot = beat_dance(walk_m_s=0.8, seconds=2.4)
    arms = segment.tag(arms_root, arms_rot, fps, 4)
    legs = segment.tag(legs_root, legs_rot, fps, 4)
    still = segment.tag(still_root, still_rot, fps, 4)
    walk = segment.tag(walk_root, walk_rot, fps, 4)
    assert (arms.focus, arms.category) == ("upper", "arm")
    assert (legs.focus, legs.category) == ("lower", "step")
    assert still.category == "idle" and still.energy < min(arms.energy, legs.energy)
    assert walk.travels and walk.travel_kind == "walk" and walk.category == "travel"
    assert 0.0 <= still.energy < arms.energy <= 1.0


def test_imported_moves_start_at_centre_facing_the_audience(tmp_path):
    root, rot = beat_dance(seconds=6.0)
    turned = Rotation.from_rotvec([0, 2.0, 0])
    rot[:, 0] = (turned * Rotation.from_quat(rot[:, 0])).as_quat()
    root = root + [1.5, 0, -2.0]
    path = bvh.write_bvh(tmp_path / "turned.bvh", SKELETON, root, rot, 30.0)
    for clip in import_take(path).clips:
        assert np.allclose(clip.root_pos[0, [0, 2]], 0.0, atol=1e-9)
        assert segment.facing_yaw(clip.rotations[:1, 0])[0] == pytest.approx(0.0, abs=1e-6)


def test_import_bvh_writes_a_library_generate_can_load(tmp_path):
    take = write(tmp_path, "Groove Take 1.bvh", bpm=110.0, seconds=10.0)
    lib_dir = tmp_path / "mylib"
    clips = import_bvh_files([take], lib_dir, Progress(quiet=True))
    lib = Library.from_dir(lib_dir)
    assert sorted(c.name for c in clips) == lib.names()
    for name in lib.names():
        clip = lib.get(name)
        assert clip.counts in (1, 2, 4, 8)
        assert clip.n_frames == n_frames_for(clip.counts, clip.tempo_bpm, clip.fps)
        assert clip.tempo_bpm == pytest.approx(110.0, rel=0.05)
        assert clip.tags.style == "captured"
    index = json.loads((lib_dir / "index.json").read_text())
    assert set(index["moves"]) == set(lib.names())
    assert index["sources"]["Groove Take 1.bvh"]["naming"] == "gunbu"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".mylib")]  # no temp folder left


def test_a_folder_imports_its_bvh_files_and_moves_export_back_to_bvh(tmp_path):
    takes = tmp_path / "takes"
    takes.mkdir()
    write(takes, "a.bvh", seconds=4.0)
    write(takes, "b.bvh", seconds=4.0, bpm=120.0)
    (takes / "notes.txt").write_text("not motion")
    clips = import_bvh_files([takes], tmp_path / "lib", Progress(quiet=True))
    assert {c.name.split("_")[0] for c in clips} == {"a", "b"}
    out = bvh.write_clip(tmp_path / "move.bvh", clips[0])
    skel, motion = bvh.read_bvh(out)
    assert motion.shape[0] == clips[0].n_frames and skel.fps == pytest.approx(clips[0].fps, rel=1e-5)


def test_reimporting_a_take_replaces_its_old_moves(tmp_path):
    lib_dir = tmp_path / "lib"
    long_take = write(tmp_path, "take.bvh", seconds=12.0)
    import_bvh_files([long_take], lib_dir, Progress(quiet=True))
    other = write(tmp_path, "other.bvh", seconds=5.0, bpm=120.0)
    import_bvh_files([other], lib_dir, Progress(quiet=True))
    before = set(Library.from_dir(lib_dir).names())
    short_take = write(tmp_path, "take.bvh", seconds=4.0)
    new = import_bvh_files([short_take], lib_dir, Progress(quiet=True))
    after = set(Library.from_dir(lib_dir).names())
    other_moves = {n for n in before if n.startswith("other")}
    assert after == other_moves | {c.name for c in new}
    assert len(after) < len(before)


def test_a_bad_file_leaves_the_library_untouched_and_exits_2(tmp_path, capsys):
    lib_dir = tmp_path / "lib"
    good = write(tmp_path, "good.bvh", seconds=5.0)
    import_bvh_files([good], lib_dir, Progress(quiet=True))
    before = sorted(p.name for p in lib_dir.iterdir())
    bad = tmp_path / "bad.bvh"
    bad.write_text(good.read_text().replace("MOTION", "MOTON"))
    status = main(["import-bvh", str(good), str(bad), "--out", str(lib_dir)])
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("gunbu:")]
    assert status == 2
    assert len(err) == 1 and err[0].startswith("gunbu: error:") and "bad.bvh" in err[0] and "MOTION" in err[0]
    assert sorted(p.name for p in lib_dir.iterdir()) == before


def test_import_says_which_bones_did_not_map_but_not_when_quiet(tmp_path, capsys):
    path = write(tmp_path, "partial.bvh", seconds=4.0)
    path.write_text(path.read_text().replace("JOINT leftToes", "JOINT leftToeTip"))
    import_bvh_files([path], tmp_path / "lib", Progress())
    err = capsys.readouterr().err
    assert "note: partial.bvh" in err and "leftToes" in err and "leftToeTip" in err
    assert Library.from_dir(tmp_path / "lib").names()
    import_bvh_files([path], tmp_path / "lib", Progress(quiet=True))  # issue 17: --quiet is quiet
    assert "note:" not in str(capsys.readouterr())


def test_a_take_too_short_for_a_count_is_skipped_with_a_note(tmp_path, capsys):
    good = write(tmp_path, "good.bvh", seconds=4.0)
    short = write(tmp_path, "blip.bvh", seconds=0.2)
    clips = import_bvh_files([good, short], tmp_path / "lib", Progress())
    assert clips and all(c.name.startswith("good") for c in clips)
    assert "note: skipped" in capsys.readouterr().err
    assert main(["import-bvh", str(short), "--out", str(tmp_path / "lib2")]) == 2
    assert not (tmp_path / "lib2").exists()


def test_retarget_command_writes_a_bvh_on_our_skeleton(tmp_path, capsys):
    src = write(tmp_path, "in.bvh", seconds=3.0, fps=60.0)
    out = tmp_path / "out.bvh"
    assert main(["retarget", str(src), str(out)]) == 0
    assert "retargeted BVH" in capsys.readouterr().out
    skel, motion = bvh.read_bvh(out)
    assert set(skel.names) == set(SKELETON.joint_names) and skel.fps == pytest.approx(60.0, rel=1e-4)
    assert main(["retarget", str(tmp_path / "missing.bvh"), str(out)]) == 2


def test_retargeting_real_capture_writes_a_readable_bvh(shared_data, tmp_path):
    src = shared_data / "mocap" / "cmu_dance" / "05_03.bvh"
    if not src.is_file():
        pytest.skip(f"needs {src}")
    result = retarget_file(src, tmp_path / "05_03_gunbu.bvh", Progress(quiet=True))
    skel, motion = bvh.read_bvh(tmp_path / "05_03_gunbu.bvh")
    assert motion.shape[0] == len(result.root_pos) and skel.fps == pytest.approx(120.0, rel=1e-4)


def test_real_capture_cuts_into_tagged_moves_at_a_dance_tempo(shared_data):
    src = shared_data / "mocap" / "bandai" / "dataset-1_dance-short_normal_001.bvh"
    if not src.is_file():
        pytest.skip(f"needs {src}")
    take = import_take(src)
    assert segment.TEMPO_RANGE_BPM[0] <= take.grid.tempo_bpm <= segment.TEMPO_RANGE_BPM[1]
    assert len(take.clips) >= 8
    assert len({c.tags.focus for c in take.clips}) >= 2  # not everything tagged alike
    assert all(c.fps == 30.0 for c in take.clips)


def test_an_import_into_a_library_another_run_holds_stops_and_a_dead_import_is_cleared(tmp_path):
    from gunbu.destination import DestinationLock

    take = write(tmp_path, "take.bvh", seconds=4.0)
    dead = tmp_path / ".lib.import-abcd1234"  # what a killed import left
    dead.mkdir()
    (dead / "take_01.npz").write_bytes(b"PK")
    with DestinationLock(tmp_path / "lib"):
        with pytest.raises(InputError, match="another gunbu run"):
            import_bvh_files([take], tmp_path / "lib", Progress(quiet=True))
    import_bvh_files([take], tmp_path / "lib", Progress(quiet=True))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lib", "take.bvh"]
