"""End to end: a song in, the output folder of DESIGN.md out, deterministic for a seed."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from gunbu.demo import write_demo_song
from gunbu.pipeline import ShowOptions, generate
from gunbu.show import read_show_json

FAST = ShowOptions(dancers=5, seed=0, render_audio=False, no_audio=True)


@pytest.fixture(scope="module")
def paper1(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_demo_song("paper1", tmp_path_factory.mktemp("song") / "paper1.mid")


@pytest.fixture(scope="module")
def paper1_show(paper1: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return generate(paper1, tmp_path_factory.mktemp("shows") / "a", FAST)


def test_output_folder_has_every_file_of_the_contract(paper1_show: Path) -> None:
    for name in ("show.json", "scene.glb", "show.html", "formations.pdf", "formations.png"):
        assert (paper1_show / name).is_file(), name
    dancers = sorted(p.name for p in (paper1_show / "dancers").iterdir())
    assert dancers == [f"{k:02d}.bvh" for k in range(1, 6)]  # the other tools' files only on request
    for name in ("lights.csv", "lights.qxw"):
        assert (paper1_show / name).is_file(), name
    assert not (paper1_show / "camera.vmd").exists()
    files = read_show_json(paper1_show / "show.json")["files"]
    assert files["lights_qlc"] == "lights.qxw" and "mmd_camera" not in files


def test_export_adds_the_mmd_and_vrma_files(paper1: Path, tmp_path: Path) -> None:
    from dataclasses import replace

    out = generate(paper1, tmp_path / "x", replace(FAST, dancers=2, exports=("mmd", "vrma")))
    dancers = sorted(p.name for p in (out / "dancers").iterdir())
    assert dancers == ["01.bvh", "01.vmd", "01.vrma", "02.bvh", "02.vmd", "02.vrma", "README.txt"]
    assert (out / "camera.vmd").stat().st_size > 0
    assert read_show_json(out / "show.json")["files"]["mmd_camera"] == "camera.vmd"


def test_show_json_is_valid_and_describes_the_dancers(paper1_show: Path) -> None:
    doc = read_show_json(paper1_show / "show.json")
    assert doc["format"] == "gunbu.show/1"
    assert len(doc["dancers"]) == 5
    assert {m["dancer"] for m in doc["moves"]} == {1, 2, 3, 4, 5}
    assert all(len(f["positions"]) == 5 for f in doc["formations"])


def test_same_input_and_seed_give_byte_identical_show_json(
    paper1: Path, paper1_show: Path, tmp_path: Path
) -> None:
    again = generate(paper1, tmp_path / "b", FAST)
    assert (again / "show.json").read_bytes() == (paper1_show / "show.json").read_bytes()


def test_another_seed_gives_another_show(paper1: Path, paper1_show: Path, tmp_path: Path) -> None:
    other = generate(
        paper1, tmp_path / "c", ShowOptions(dancers=5, seed=7, render_audio=False, no_audio=True)
    )
    a = json.loads((paper1_show / "show.json").read_text())
    b = json.loads((other / "show.json").read_text())
    assert (a["moves"], a["formations"]) != (b["moves"], b["formations"])


def test_failed_run_leaves_no_folder_and_no_temporary_files(tmp_path: Path) -> None:
    from gunbu.errors import GunbuError

    bad = tmp_path / "bad.mid"
    bad.write_bytes(b"MThd\x00\x00\x00\x06\x00\x01\x00\x02\x01\xe0MTrk\x00\x00\xff\xff")
    with pytest.raises(GunbuError):
        generate(bad, tmp_path / "out", FAST)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.mid"]


def test_a_show_written_with_forked_children_and_one_without_have_the_same_files(
    paper1: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The BVH files, the cue list and the QLC+ workspace are written by forked children beside the
    scene (issue 16); where there is no fork the show's process writes them, the same bytes."""
    from dataclasses import replace

    from gunbu import forked

    opts = replace(FAST, exports=("mmd",))
    a = generate(paper1, tmp_path / "a", opts)
    monkeypatch.setattr(forked, "can_fork", lambda: False)
    b = generate(paper1, tmp_path / "b", opts)
    names = sorted(p.relative_to(a).as_posix() for p in a.rglob("*") if p.is_file())
    assert {"lights.csv", "lights.qxw", "dancers/01.bvh", "camera.vmd"} <= set(names)
    assert names == sorted(p.relative_to(b).as_posix() for p in b.rglob("*") if p.is_file())
    for name in names:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
