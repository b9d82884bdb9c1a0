"""The shippable move store: quantised frames round-trip, damaged files are one error, clips decode lazily."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gunbu.errors import DataError
from gunbu.motion.clip import MoveTags
from gunbu.motion.library import Library
from gunbu.motion.movestore import read_store, write_store
from gunbu.motion.movestore_layout import dequantise_rotations, quantise_rotations
from gunbu.motion.movestore_table import StoredMove
from gunbu.motion.skeleton import SKELETON


def take(n: int = 40, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    root = np.cumsum(rng.normal(0, 0.01, (n, 3)), axis=0) + [1.0, 0.95, -2.0]
    rot = Rotation.from_rotvec(rng.normal(0, 0.8, (n * SKELETON.n_joints, 3))).as_quat().reshape(n, -1, 4)
    rot[:, 0] = Rotation.from_rotvec(np.tile([0.0, 2.0, 0.0], (n, 1))).as_quat()  # the hips face sideways
    contacts = rng.random((n, 2)) > 0.5
    return root, rot, contacts


def tags(**kw: object) -> MoveTags:
    return MoveTags(category="step", focus="lower", energy=0.5, **kw)  # type: ignore[arg-type]


def store_dir(tmp_path: Path) -> Path:
    root, rot, contacts = take()
    moves = [
        StoredMove("a_8", "t", 0, 33, 8, 120.0, tags(), (1.0,)),
        StoredMove("a_4", "t", 16, 17, 4, 120.0, tags(mirrorable=False)),
    ]
    write_store(tmp_path / "s", [("t", root, rot, contacts, 120.0, {})], moves, 30.0, {"x": 1})
    return tmp_path / "s"


def test_quantised_rotations_are_within_a_hundredth_of_a_degree() -> None:
    _, rot, _ = take(200)
    back = dequantise_rotations(quantise_rotations(rot))
    err = (Rotation.from_quat(rot.reshape(-1, 4)).inv() * Rotation.from_quat(back.reshape(-1, 4))).magnitude()
    assert np.degrees(err).max() < 0.01


def test_moves_decode_on_their_mark_facing_the_audience(tmp_path: Path) -> None:
    root, rot, contacts = take()
    lib = Library(store=read_store(store_dir(tmp_path), mirrors=True))
    assert lib.names() == ["a_4", "a_8", "a_8_mirror"]
    clip = lib.get("a_4")
    assert clip.n_frames == 17 and clip.counts == 4
    assert np.allclose(clip.root_pos[0, [0, 2]], 0.0)
    fwd = Rotation.from_quat(clip.rotations[0, 0]).apply([0, 0, 1])
    assert np.allclose(fwd[[0, 2]] / np.linalg.norm(fwd[[0, 2]]), [0, 1], atol=1e-4)
    # The body-relative motion is the stored take's, moved and turned as a whole.
    a = SKELETON.fk(clip.root_pos, clip.rotations)
    b = SKELETON.fk(root[16:33], rot[16:33])
    assert np.allclose(
        np.linalg.norm(a - a[:, :1], axis=-1), np.linalg.norm(b - b[:, :1], axis=-1), atol=2e-3
    )
    assert np.array_equal(lib.contacts("a_4"), contacts[16:33])
    assert np.array_equal(lib.contacts("a_8_mirror"), contacts[0:33, ::-1])
    assert lib.counts_of("a_8") == 8 and lib.hits_of("a_8") == (1.0,)
    assert lib.select(counts=4) == ["a_4"]


def test_a_mirrors_tags_travel_and_turn_the_other_way(tmp_path: Path) -> None:
    root, rot, contacts = take()
    moves = [StoredMove("a_8", "t", 0, 33, 8, 120.0, tags(travel_dir_deg=60.0, facing_change_deg=-90.0))]
    write_store(tmp_path / "s", [("t", root, rot, contacts, 120.0, {})], moves, 30.0, {"x": 1})
    lib = Library(store=read_store(tmp_path / "s", mirrors=True))
    for read in (lib.tags_of("a_8_mirror"), lib.get("a_8_mirror").tags):
        assert (read.travel_dir_deg, read.facing_change_deg) == (-60.0, 90.0)
    assert lib.tags_of("a_8").travel_dir_deg == 60.0


def test_a_damaged_store_is_one_error_naming_the_file(tmp_path: Path) -> None:
    d = store_dir(tmp_path)
    (d / "moves.json").write_text("{not json")
    with pytest.raises(DataError, match="moves.json"):
        read_store(d)
    d = store_dir(tmp_path / "b")
    doc = json.loads((d / "moves.json").read_text())
    doc["joint_names"] = ["hips"]
    (d / "moves.json").write_text(json.dumps(doc))
    with pytest.raises(DataError, match="not Gunbu's skeleton"):
        read_store(d)
    d = store_dir(tmp_path / "c")
    np.save(d / "frames.npy", np.zeros((5, 3), np.int16))
    with pytest.raises(DataError, match="frames.npy"):
        read_store(d)


def test_a_part_of_the_captured_library_reads_join_frames_without_decoding():
    lib = Library.vocabulary("aist")
    names = [n for n in lib.names() if n.startswith("aist_lock")][:4] + [
        n for n in lib.names() if n.endswith("_mirror")
    ][:2]
    part = lib.subset(names)
    assert part.names() == sorted(names) and part is lib.subset(reversed(names))
    for n, (root, rot, cpf) in zip(names, part.join_frames(names), strict=True):
        clip = lib.get(n)
        idx = [0, 1, clip.n_frames - 2, clip.n_frames - 1]
        assert np.allclose(root, clip.root_pos[idx]) and np.allclose(rot, clip.rotations[idx])
        assert cpf == clip.counts / (clip.n_frames - 1)
    assert "finish_point" in lib.names()  # the keyframed finishing poses come with the captured moves
