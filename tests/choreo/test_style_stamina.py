"""--style (the genres of the captured library) and the dancers' stamina (issue 18 item 4)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from choreo_helpers import _still_clip, build_test_library, make_music

from gunbu.choreo import plan
from gunbu.choreo.context import PlanContext
from gunbu.choreo.hooks import HookReturn
from gunbu.choreo.keymotions import move_table
from gunbu.choreo.rules import default_rules
from gunbu.choreo.stamina import hard_runs, is_jump, keep_stamina, window_share
from gunbu.choreo.style import choose_style, fold_tempo, rank_genres, style_vocabulary
from gunbu.choreo.timeline import Timeline
from gunbu.errors import InputError
from gunbu.genres import GENRES, parse_style
from gunbu.motion import Library, MoveTags
from gunbu.stage import Stage


def test_parse_style_reads_genres_and_auto():
    assert parse_style("auto") == ()
    assert parse_style("pop, lock") == ("lock", "pop")
    with pytest.raises(InputError, match="unknown genre"):
        parse_style("polka")
    assert len(GENRES) == 10


def test_tempo_folds_into_the_dancers_range():
    assert fold_tempo(150.0) == 75.0
    assert fold_tempo(45.0) == 90.0
    assert fold_tempo(120.0) == 120.0


def test_auto_style_follows_tempo_and_drive() -> None:
    rules = default_rules()
    fast_driving = [g for g, _, _ in rank_genres(128.0, 1.0, rules)][:2]
    ballad = [g for g, _, _ in rank_genres(80.0, 0.0, rules)][:2]
    assert "house" in fast_driving
    # A piano ballad (no drums) is danced lyrically, never krumped, whatever its loudness.
    assert set(ballad) == {"ballet-jazz", "street-jazz"}
    assert [g for g, _, _ in rank_genres(80.0, 1.0, rules)][0] == "krump"
    assert "break" not in [g for g, _, _ in rank_genres(110.0, 0.9, rules)]  # floor work only when asked
    # Drive not known (a show written before it existed): the tempo alone ranks.
    unknown = rank_genres(128.0, None, rules)
    assert all(miss == 0.0 for g, _, miss in unknown if g in ("house", "waack", "lock", "pop"))


def test_auto_style_says_the_drive() -> None:
    lib = _genre_library()
    for drive, word in ((0.9, "drums on 90% of the counts"), (None, "drive not known")):
        music = replace(make_music(120, [("verse", 32)], intensity=0.5), drive=drive)
        genres, decision = choose_style(music, "auto", lib, default_rules())
        assert decision is not None and word in decision.reason and genres


def _genre_library() -> Library:
    clips = []
    for genre in ("pop", "break"):
        for level in ("standing", "floor"):
            tags = MoveTags(category="step", focus="whole", energy=0.5, genre=genre, level=level)
            clips.append(_still_clip(f"{genre}_{level}", 2, tags, (0.0,)))
    return Library([*clips, *build_test_library().clips()])


def test_style_vocabulary_keeps_floor_work_for_break_only():
    lib, rules = _genre_library(), default_rules()
    pop = style_vocabulary(lib, ("pop",), rules).names()
    assert "pop_standing" in pop and "pop_floor" not in pop and "break_standing" not in pop
    assert "finish_pose" in pop  # moves without a genre (finishing poses, a user's) stay
    brk = style_vocabulary(lib, ("break",), rules).names()
    assert "break_floor" in brk


def test_choose_style_explains_and_checks():
    music = make_music(120, [("verse", 32)], intensity=0.5)
    lib, rules = _genre_library(), default_rules()
    genres, decision = choose_style(music, "pop", lib, rules)
    assert genres == ("pop",) and decision is not None and "--style" in decision.reason
    with pytest.raises(InputError, match="no house moves"):
        choose_style(music, "house", lib, rules)
    assert choose_style(music, "auto", build_test_library(), rules) == ((), None)  # no genres: no style


def test_window_share_and_hard_runs():
    mask = np.zeros(128)
    mask[10:30] = 1
    assert window_share(mask, 64).max() == pytest.approx(20 / 64)
    energy = np.full(40, 0.9)
    assert hard_runs(energy, 0.85, 16) == [16, 32]


def _jumpy_library() -> Library:
    clips = build_test_library().clips()
    hop = MoveTags(category="jump", focus="whole", energy=0.8)
    clips.append(_still_clip("hop", 2, hop, (0.0,)))
    return Library(clips)


def test_stamina_keeps_the_jump_budget():
    music = make_music(120, [("intro", 16), ("verse", 64), ("chorus", 64)], intensity=lambda i: 0.9)
    lib = _jumpy_library()
    p = plan(music, 3, lib, Stage(), 0)
    info = move_table(lib)
    sr = default_rules().stamina
    for k in range(3):
        mask = np.zeros(music.n_counts)
        for s in p.slots_for(k):
            if is_jump(info[s.move]):
                mask[s.start_count : s.end_count] = 1
        assert window_share(mask, sr.window_counts).max() <= sr.max_jump_share + 1e-9


def test_stamina_swaps_a_hook_with_its_returns():
    # The hook's first time (counts 0-15) hops 6 counts, its return (16-31) copies it: 12 of 64 counts
    # (19 %) jump. Each time alone keeps the budget; the swap is made alike in both, so the return
    # still repeats its first time move for move.
    music = make_music(120, [("chorus", 16), ("chorus", 16), ("verse", 32)], intensity=0.9)
    lib = _jumpy_library()
    info, rules = move_table(lib), default_rules()
    ctx = PlanContext(music, 1, Stage(), info, rules, 0)
    tl = Timeline(1, music.n_counts)
    for c in range(0, 16, 2):
        tl.put(0, "hop" if c < 6 else "sway", c, c + 2, "fill", "")
    for c in range(16, 32, 2):
        tl.put(0, tl.move_at[0][c - 16] or "", c, c + 2, "fill", "", origin="hook")
    for c in range(32, 64, 2):
        tl.put(0, "sway", c, c + 2, "fill", "")
    decisions = keep_stamina(tl, lib.move_graph(), ctx, [], [HookReturn(0, 16, 16, "chorus")])
    mask = np.array([is_jump(info[m]) for m in tl.move_at[0] if m is not None], dtype=float)
    assert window_share(mask, rules.stamina.window_counts).max() <= rules.stamina.max_jump_share + 1e-9
    assert tl.move_at[0][:16] == tl.move_at[0][16:32]
    assert any("hook's copies" in d.reason for d in decisions)
