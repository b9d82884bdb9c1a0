"""The built-in moves' cache keeps other installations' caches (issue 16): two checkouts or virtual
environments sharing one cache folder must not delete each other's cache on every run."""

from __future__ import annotations

import os
from pathlib import Path

from gunbu.motion import library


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
