"""The count sheets (dancers/NN_counts.pdf, counts.pdf) and the formation sheet's rehearsal marks,
read back as text from the PDFs (pypdf), in English and in Japanese."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

pypdf = pytest.importorskip("pypdf", reason="pypdf (dev extra) reads the sheets' text")

from gunbu.choreo import plan as make_plan  # noqa: E402
from gunbu.demo import write_demo_song  # noqa: E402
from gunbu.destination import is_gunbu_name  # noqa: E402
from gunbu.export.counts import _passes, dancer_rows, eight_spans, write_count_sheets  # noqa: E402
from gunbu.export.sheet import floor_marks, plain_formation_name, write_formation_sheet  # noqa: E402
from gunbu.fonts import cjk_family  # noqa: E402
from gunbu.motion import Library  # noqa: E402
from gunbu.move_labels import move_label  # noqa: E402
from gunbu.music import analyze  # noqa: E402
from gunbu.stage import Stage  # noqa: E402


@pytest.fixture(scope="module")
def plan(tmp_path_factory: pytest.TempPathFactory):
    song = write_demo_song("paper2", tmp_path_factory.mktemp("song") / "paper2.mid")
    p = make_plan(analyze(song), 4, Library.vocabulary("keyframed"), Stage(), 0)
    p.names.update({0: "Aki", 2: "ちか"})
    return p


def _text(path: Path) -> str:
    return "\n".join(page.extract_text() for page in pypdf.PdfReader(path).pages)


def test_one_row_per_eight_with_the_moves_the_plan_gives(plan) -> None:
    rows = dancer_rows(plan, 1)
    assert [r.eight for r in rows] == list(range(1, len(plan.music.eights) + 1))
    assert rows[0].start_count == plan.music.eights[0].start_count
    for r in rows:
        planned = {
            s.move for s in plan.slots_for(1) if s.start_count < r.end_count and s.end_count > r.start_count
        }
        assert set(r.moves) == planned
        assert r.start == pytest.approx(plan.position(1, r.start_count))
    assert any(r.travel_kind for r in rows) == any(
        np.linalg.norm(np.subtract(plan.position(1, b - 1e-6), plan.position(1, a))) > 0.05
        for _, a, b in eight_spans(plan)
    )


def test_a_pass_is_coming_close_and_parting_again() -> None:
    t = np.linspace(0, 1, 9)
    walker = np.column_stack([-2 + 4 * t, np.zeros(9)])  # walks past dancer 1 at (0, 0.5)
    still_near = np.tile([0.0, 0.5], (9, 1))
    neighbour = np.tile([-2.0, 0.6], (9, 1))  # stays beside the start: close, but never passed
    track = np.stack([walker, still_near, neighbour], axis=1)
    assert _passes(track, 0) == (1,)


def test_count_sheets_say_who_what_and_when(plan, tmp_path: Path) -> None:
    paths = write_count_sheets(plan, tmp_path)
    assert [p.name for p in paths] == [
        "01_counts.pdf",
        "02_counts.pdf",
        "03_counts.pdf",
        "04_counts.pdf",
        "counts.pdf",
    ]
    assert all(is_gunbu_name(str(p.relative_to(tmp_path))) for p in paths)
    own = _text(tmp_path / "dancers" / "01_counts.pdf")
    assert "Dancer 1 Aki — count sheet" in own
    for heading in ("Eight", "Mark", "Move", "Role", "Travel", "Passes"):
        assert heading in own
    slot = plan.slots_for(0)[0]
    assert move_label(slot.move)[:30] in own  # the label dancers read, not the library's id
    assert "aist" not in own
    assert slot.role in own
    assert re.search(r"\b0:00\.0\b", own)
    combined = _text(tmp_path / "counts.pdf")
    assert all(f"Dancer {k}" in combined for k in (1, 2, 3, 4))
    assert len(pypdf.PdfReader(tmp_path / "counts.pdf").pages) == sum(
        len(pypdf.PdfReader(p).pages) for p in paths[:-1]
    )
    page = pypdf.PdfReader(paths[0]).pages[0]
    assert float(page.mediabox.width) == pytest.approx(595.4, abs=1) and float(
        page.mediabox.height
    ) == pytest.approx(841.7, abs=1)  # A4 portrait


@pytest.mark.skipif(cjk_family() is None, reason="no CJK font installed (scripts/sysdeps.sh: fonts-noto-cjk)")
def test_japanese_count_sheet_has_japanese_headings(plan, tmp_path: Path) -> None:
    write_count_sheets(plan, tmp_path, lang="ja")
    own = _text(tmp_path / "dancers" / "03_counts.pdf")
    assert "ダンサー 3 ちか — カウント表" in own
    for heading in ("エイト", "立ち位置", "振り", "役割", "移動", "すれ違う相手"):
        assert heading in own
    assert any(name in own for name in ("イントロ", "Aメロ", "Bメロ", "サビ"))


def test_formation_sheet_has_floor_numbers_grid_names_and_plain_names(plan, tmp_path: Path) -> None:
    write_formation_sheet(plan, tmp_path / "f.pdf", tmp_path / "f.png")
    text = _text(tmp_path / "f.pdf")
    assert "8 6 4 2 0 2 4 6 8" in text  # the floor numbers along the front edge, left to right
    assert "+1" in text and "-1" in text and "m" in text.split()
    assert "Aki" in text and "ちか" in text
    assert "~" not in text  # no planner variant suffixes in a formation's name
    assert "AUDIENCE" in text and "stage right" in text


def test_floor_marks_and_plain_names() -> None:
    assert floor_marks(10.0) == [
        (-5.0, "8"), (-3.75, "6"), (-2.5, "4"), (-1.25, "2"), (0.0, "0"),
        (1.25, "2"), (2.5, "4"), (3.75, "6"), (5.0, "8"),
    ]  # fmt: skip
    assert plain_formation_name("two_lines~mirror~shift(+0.30,+0.00)", "lines") == "two lines (lines)"
    assert plain_formation_name("V~scale(0.90)", "V") == "V"


@pytest.mark.skipif(cjk_family() is None, reason="no CJK font installed (scripts/sysdeps.sh: fonts-noto-cjk)")
def test_japanese_formation_sheet(plan, tmp_path: Path) -> None:
    write_formation_sheet(plan, tmp_path / "f.pdf", tmp_path / "f.png", lang="ja")
    text = _text(tmp_path / "f.pdf")
    for word in ("フォーメーション", "客席", "上手", "下手", "カウント", "エイト"):
        assert word in text


def test_generate_writes_the_count_sheets_on_request_in_japanese(tmp_path: Path) -> None:
    from gunbu.options import ShowOptions
    from gunbu.pipeline import generate_demo

    opts = ShowOptions(
        dancers=3, library="keyframed", render_audio=False, no_audio=True, names=("Aki", "Ben"),
        exports=("counts",), lang="ja",
    )  # fmt: skip
    out = generate_demo("paper2", tmp_path / "show", opts)
    assert sorted(p.name for p in (out / "dancers").glob("*_counts.pdf")) == [
        f"0{k}_counts.pdf" for k in (1, 2, 3)
    ]
    assert "ダンサー 2 Ben" in _text(out / "counts.pdf")
    assert '<html data-gunbu-lang="ja"' in (out / "show.html").read_text(encoding="utf-8")[:400]
    # An earlier show with count sheets is Gunbu's own folder: written again without --force.
    again = generate_demo(
        "paper2", out, ShowOptions(dancers=3, library="keyframed", render_audio=False, no_audio=True)
    )
    assert (again / "formations.pdf").is_file()


def test_a_japanese_move_label_is_cut_to_the_column_by_its_width() -> None:
    from gunbu.export.counts import MOVE_CHARS, _fit, _width

    label = move_label("walk_aist_pop_fm16_d01_mpo1_e1c1_8_mirror", "ja")
    cut = _fit(label, MOVE_CHARS)
    assert cut.endswith("…") and sum(map(_width, cut)) <= MOVE_CHARS  # kana take two columns
    assert _fit("Krump basic 5 · 2 counts", MOVE_CHARS) == "Krump basic 5 · 2 counts"
