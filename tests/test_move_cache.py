"""The built-in moves' cache keeps other installations' caches (issue 16): two checkouts or virtual
environments sharing one cache folder must not delete each other's cache on every run."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from gunbu.motion import library
from gunbu.motion.graph import MoveGraph


def test_pruning_keeps_the_most_recent_caches_of_other_installations(tmp_path: Path) -> None:
    old = []
    for k in range(6):
        p = tmp_path / f"builtin-moves-{k:024d}.npz"
        p.write_bytes(b"x")
        os.utime(p, (1_000_000 + k, 1_000_000 + k))
        old.append(p)
    mine = tmp_path / "builtin-moves-mine.npz"
    mine.write_bytes(b"x")
    library._prune(mine)
    kept = sorted(p.name for p in tmp_path.iterdir())
    # this one and the three most recently used of the others
    assert kept == sorted([mine.name] + [p.name for p in old[-(library.KEEP_CACHES - 1) :]])


def test_the_move_graph_weights_come_back_identical_from_the_cache_and_follow_the_library(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv("GUNBU_NO_CACHE", raising=False)
    lib = library.Library.vocabulary("keyframed")
    names = lib.names()
    first = MoveGraph(lib).weights
    files = sorted((tmp_path / "gunbu").glob("move-graph-*.npy"))
    assert len(files) == 1
    again = MoveGraph(lib).weights  # read from the file
    assert again.tobytes() == first.tobytes()
    monkeypatch.setenv("GUNBU_NO_CACHE", "1")
    assert MoveGraph(lib).weights.tobytes() == first.tobytes()
    monkeypatch.delenv("GUNBU_NO_CACHE")
    part = lib.subset(names[1:])  # another library: another key, its own weights
    assert MoveGraph(part).weights.tobytes() == first[1:, 1:].tobytes()
    assert len(list((tmp_path / "gunbu").glob("move-graph-*.npy"))) == 2
    files[0].write_bytes(b"damaged")
    assert MoveGraph(lib).weights.tobytes() == first.tobytes()
