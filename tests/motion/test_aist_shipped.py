"""The shipped AIST++ library: present in a fresh clone, attributed, loadable, and plannable today."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from gunbu.errors import DataError
from gunbu.genres import GENRES
from gunbu.motion.clip import CATEGORIES
from gunbu.motion.library import Library, aist_store_dir
from gunbu.motion.movestore import read_store

NAME = re.compile(
    r"^((jump|slide|walk)_)?aist_[a-z]+_(fm|bm)\d\d_d\d\d_m[a-z]{2}\d_e\d+c\d(and)?_(1|2|4|8)(_hit)?$"
)


@pytest.fixture(scope="module")
def aist() -> Library:
    return Library.load("aist")


def test_the_library_ships_with_its_attribution() -> None:
    text = (aist_store_dir() / "ATTRIBUTION.md").read_text(encoding="utf-8")
    for needed in (
        "CC BY 4.0",
        "Li, Shan Yang, David A. Ross, Angjoo Kanazawa",
        "ICCV 2021",
        "Google LLC",
        "Tsuchida",
        "Fukayama",
        "Hamasaki",
        "Goto",
        "ISMIR 2019",
        "What was changed",
    ):
        assert needed in text
    meta = read_store(aist_store_dir()).meta
    assert meta["licence"] == "CC BY 4.0" and meta["attribution"] == "ATTRIBUTION.md"


def test_a_thousand_real_moves_in_ten_genres_with_readable_names(aist: Library) -> None:
    names = aist.names()
    assert len(names) >= 1000
    assert {aist.tags_of(n).genre for n in names} == set(GENRES)
    assert all(NAME.match(n) for n in names)
    assert {aist.counts_of(n) for n in names} == {1, 2, 4, 8}
    assert all(aist.tags_of(n).category in CATEGORIES for n in names)
    # The keyframed moves stay available by name.
    assert Library.load("keyframed") is Library.load_builtin()


def test_a_move_decodes_on_the_clip_contract(aist: Library) -> None:
    name = aist.select(genre="house", counts=8)[0]
    clip = aist.get(name)
    assert clip.n_frames == round(clip.counts * 60 * clip.fps / clip.tempo_bpm) + 1
    assert np.allclose(clip.root_pos[0, [0, 2]], 0.0)
    contacts = aist.contacts(name)
    assert contacts is not None and contacts.shape == (clip.n_frames, 2)
    assert clip.tags.source is not None and clip.tags.source.startswith("gHO_sFM_")


def test_a_damaged_copy_is_one_error_naming_the_file(tmp_path: Path) -> None:
    copy = tmp_path / "aist"
    shutil.copytree(aist_store_dir(), copy)
    doc = json.loads((copy / "moves.json").read_text())
    doc["moves"]["frames"][0] = 10**7
    (copy / "moves.json").write_text(json.dumps(doc))
    with pytest.raises(DataError, match="moves.json"):
        read_store(copy)
    (copy / "frames.npy").write_bytes(b"broken")
    with pytest.raises(DataError, match="frames.npy"):
        read_store(copy)


def test_todays_planner_makes_a_valid_show_from_one_genre_of_real_moves(
    aist: Library, tmp_path: Path
) -> None:
    from gunbu.choreo import plan
    from gunbu.demo import write_demo_song
    from gunbu.music import analyze
    from gunbu.show import bake, build_document, write_show_json
    from gunbu.stage import Stage

    house = Library([aist.get(n) for n in aist.select(genre="house")])
    music = analyze(write_demo_song("paper1", tmp_path / "paper1.mid"))
    p = plan(music, 3, house, Stage(), seed=0)
    for d in range(3):
        slots = p.slots_for(d)
        assert slots[0].start_count == 0 and slots[-1].end_count == music.n_counts
        assert all(a.end_count == b.start_count for a, b in zip(slots, slots[1:], strict=False))
    assert {s.move for s in p.slots} <= set(house.names())
    baked = bake(p, house, fps=30)
    write_show_json(build_document(p, baked, [], {"dancers": "dancers/"}), tmp_path / "show.json")
    assert baked.root_pos.shape[0] == 3 and np.isfinite(baked.rotations).all()
