"""Random valid pins on real songs keep every guarantee (a subset of the RWC dev set; all 50 songs in
bench/bench_studio.py)."""

from __future__ import annotations

import numpy as np
import pytest
from choreo_helpers import random_edits

from gunbu.choreo import plan
from gunbu.choreo.checks import check_plan
from gunbu.edits import parse_edits
from gunbu.motion import Library
from gunbu.music import analyze
from gunbu.stage import Stage

SONGS = ("RWC_P003", "RWC_P017", "RWC_P029", "RWC_P041")
DANCERS = (5, 12)

pytestmark = pytest.mark.data


@pytest.fixture(scope="module")
def library() -> Library:
    return Library.load_builtin()


def two_count_moves(library: Library) -> list[str]:
    return [m for m in library.names() if library.counts_of(m) == 2 and not library.tags_of(m).travels]


@pytest.mark.parametrize("song", SONGS)
def test_random_pins_keep_the_guarantees(song, rwc_dir, library):
    path = rwc_dir / "midi" / f"{song}.mid"
    if not path.exists():
        pytest.skip(f"{path} is absent")
    music = analyze(path)
    for n in DANCERS:
        p0 = plan(music, n, library, Stage(), 0)
        doc = random_edits(p0, np.random.default_rng(n), two_count_moves(library))
        p = plan(music, n, library, Stage(), 0, edits=parse_edits(doc))
        where = f"{song} with {n} dancers and pins {doc}"
        c = check_plan(p)
        assert c["tiling_problems"] == [], where
        assert c["crossings"] == 0, where
        assert c["min_clearance_m"] >= 0.6 - 1e-6, where
        assert c["squeezed_travels"] == [], where
        pinned = {f for q in p.pins for f in q.formations}
        for f, g in zip(p.formations[:-1], p.formations[1:], strict=True):
            if f.n_counts < 16:
                assert f.start_count in pinned or g.start_count in pinned, where
        for m in doc.get("moves", []):
            s = p.slot_at(m["dancer"] - 1, m["start_count"])
            assert s is not None and s.move == m["move"], where
        for f in doc["formations"]:
            held = p.formation_at(f["start_count"])
            assert held is not None and held.start_count == f["start_count"], where
            for q in f.get("positions", []):
                assert np.allclose(held.positions[q["dancer"] - 1], [q["x"], q["z"]]), where
