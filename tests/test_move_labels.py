"""Move labels: every captured move of the shipped library reads as genre, source and counts."""

from __future__ import annotations

import json
from pathlib import Path

import gunbu
from gunbu.move_labels import move_label

MOVES = Path(gunbu.__file__).parent / "data" / "moves" / "aist" / "moves.json"


def test_captured_names_read_as_genre_source_and_counts():
    assert move_label("aist_krump_bm05_d30_mkr4_e2c1_2_hit") == "Krump basic 5 · 2 counts · hit"
    assert (
        move_label("slide_aist_hiphop_fm13_d23_mmh5_e5c3and_4_mirror")
        == "slide · Hip-hop routine 13, eight 5 from 3& · 4 counts · mirrored"
    )
    assert move_label("aist_lahiphop_bm01_d02_mlh0_e1c1_1", "ja") == "LAヒップホップ ベーシック1 · 1カウント"
    assert move_label("step_touch_mirror") == "step touch mirror"  # an authored move: its words


def test_every_move_of_the_shipped_library_gets_a_label():
    names = json.loads(MOVES.read_text(encoding="utf-8"))["moves"]["name"]
    unread = [n for n in names if move_label(n) == n.replace("_", " ")]
    assert names and not unread, unread[:5]
