"""The built-in library's disk cache: the same clips as building them, rebuilt when the data changes."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from gunbu.motion import library as lib
from gunbu.motion.builder import _data_dir, build_builtin_clips


@pytest.fixture
def cache_home(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.delenv("GUNBU_NO_CACHE", raising=False)
    return tmp_path / "cache" / "gunbu"


def _same(a: list, b: list) -> bool:
    return [c.name for c in a] == [c.name for c in b] and all(
        np.array_equal(x.root_pos, y.root_pos)
        and np.array_equal(x.rotations, y.rotations)
        and (x.fps, x.counts, x.tempo_bpm, x.hits, x.tags) == (y.fps, y.counts, y.tempo_bpm, y.hits, y.tags)
        for x, y in zip(a, b, strict=True)
    )


def test_cached_moves_are_exactly_the_built_ones(cache_home: Path) -> None:
    first = lib._built_clips()  # builds and stores
    files = list(cache_home.glob("builtin-moves-*.npz"))
    assert len(files) == 1
    again = lib._built_clips()  # reads the file
    assert _same(first, again)
    assert _same(build_builtin_clips(), again)


def test_editing_a_move_file_changes_the_cache_key(tmp_path: Path) -> None:
    data = tmp_path / "moves"
    shutil.copytree(_data_dir(None), data)
    before = lib.builtin_key(data)
    assert lib.builtin_key(data) == before  # stable
    steps = data / "steps.toml"
    steps.write_text(steps.read_text() + "\n# an edit\n")
    edited = lib.builtin_key(data)
    assert edited != before
    (data / "extra.toml").write_text("")  # a new move file counts too
    assert lib.builtin_key(data) not in (before, edited)


def test_a_rebuild_keeps_only_the_most_recent_caches_of_earlier_data(cache_home: Path) -> None:
    # Other checkouts of other versions share the cache folder (they would rebuild on every run if a
    # build deleted theirs), so a build keeps the most recent KEEP_CACHES files, its own among them.
    cache_home.mkdir(parents=True)
    stale = []
    for i in range(lib.KEEP_CACHES):
        path = cache_home / f"builtin-moves-{i:024x}.npz"
        path.write_bytes(b"from an older version of the moves")
        os.utime(path, (1_000_000 + i, 1_000_000 + i))  # the first is the oldest
        stale.append(path)
    lib._built_clips()
    assert not stale[0].exists() and all(p.exists() for p in stale[1:])
    assert len(list(cache_home.glob("builtin-moves-*.npz"))) == lib.KEEP_CACHES


def test_a_damaged_cache_file_is_rebuilt_not_trusted(cache_home: Path) -> None:
    good = lib._built_clips()
    (path,) = cache_home.glob("builtin-moves-*.npz")
    path.write_bytes(b"not an npz")
    assert _same(lib._built_clips(), good)
    assert path.read_bytes()[:2] == b"PK"  # written again


def test_an_unwritable_cache_folder_still_gives_the_library(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("a file where the cache folder would go")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))
    assert len(lib._built_clips()) == len(build_builtin_clips())


def test_the_cache_can_be_switched_off(cache_home: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("GUNBU_NO_CACHE", "1")
    lib._built_clips()
    assert not cache_home.exists()
