"""Japanese song titles on the sheets (issue 17): drawn with a CJK font, no "Glyph missing" warning."""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import pytest

from gunbu.fonts import cjk_family, missing_font_note, needs_cjk


def test_cjk_text_is_told_apart_from_latin() -> None:
    assert needs_cjk("夜に駆ける") and needs_cjk("カタカナ") and needs_cjk("한국어") and needs_cjk("ＡＢＣ")
    assert not needs_cjk("Café — naïve, Ωmega") and not needs_cjk("")


@pytest.mark.parametrize("charset", ["utf-8", "cp932"])
def test_a_japanese_title_is_drawn_without_missing_glyphs(tmp_path: Path, charset: str) -> None:
    if cjk_family() is None:
        assert missing_font_note("夜に駆ける") is not None  # the user is told what to install
        pytest.skip("no CJK font installed (scripts/sysdeps.sh installs fonts-noto-cjk)")
    from gunbu.choreo import plan
    from gunbu.export.sheet import write_formation_sheet
    from gunbu.motion import Library
    from gunbu.music import analyze
    from gunbu.stage import Stage

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "music"))
    from midi_songs import build_midi, chords, drum_groove

    song = tmp_path / "song.mid"
    mid = build_midi([chords(64), drum_groove(64)])
    as_written = "夜に駆ける".encode(charset).decode("latin-1")  # the bytes, as mido keeps them
    mid.tracks[0].insert(0, __import__("mido").MetaMessage("track_name", name=as_written))
    mid.save(song)
    music = analyze(song)
    assert music.title == "夜に駆ける"
    p = plan(music, 3, Library.load_builtin(), Stage(), 0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # matplotlib's "Glyph … missing from font(s)" is a UserWarning
        write_formation_sheet(p, tmp_path / "f.pdf", tmp_path / "f.png")
    assert (tmp_path / "f.pdf").stat().st_size > 0 and missing_font_note("夜に駆ける") is None


def test_quiet_generate_of_a_japanese_song_prints_nothing_on_stderr(tmp_path: Path) -> None:
    import subprocess

    import mido

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "music"))
    from midi_songs import build_midi, chords, drum_groove

    mid = build_midi([chords(32), drum_groove(32)])
    mid.tracks[0].insert(0, mido.MetaMessage("track_name", name="夜に駆ける".encode().decode("latin-1")))
    mid.save(tmp_path / "song.mid")
    cmd = [sys.executable, "-m", "gunbu.cli", "--quiet", "generate", str(tmp_path / "song.mid")]
    cmd += ["--dancers", "2", "--no-audio", "--lights", "off", "--out", str(tmp_path / "show")]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    assert run.stderr == ""  # no "Glyph … missing", no note: (or the font note when none is installed)
    assert (tmp_path / "show" / "formations.pdf").is_file()
