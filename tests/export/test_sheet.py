"""formations.pdf / .png: one page per formation, stable bytes, song text drawn as written."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest
from export_helpers import small_plan

from gunbu.export import write_formation_sheet
from gunbu.export.sheet import eight_and_count, eights_in, next_transition, panel_caption


def _pdf_pages(path: Path) -> int:
    return len(re.findall(rb"/Type\s*/Page\b(?!s)", path.read_bytes()))


def test_pdf_has_one_page_per_formation_and_png_shows_them_all(tmp_path: Path) -> None:
    plan = small_plan(4)
    pdf, png = write_formation_sheet(plan, tmp_path / "formations.pdf", tmp_path / "formations.png")
    assert _pdf_pages(pdf) == len(plan.formations) == 3
    img = mpimg.imread(png)
    assert img.shape[1] > img.shape[0] > 100  # one row of three panels: wider than tall
    assert np.std(img[..., :3]) > 0.05  # something is drawn


def test_sheet_bytes_are_identical_for_the_same_plan(tmp_path: Path) -> None:
    plan = small_plan(3)
    a = write_formation_sheet(plan, tmp_path / "a.pdf", tmp_path / "a.png")
    b = write_formation_sheet(plan, tmp_path / "b.pdf", tmp_path / "b.png")
    assert a[0].read_bytes() == b[0].read_bytes()
    assert a[1].read_bytes() == b[1].read_bytes()


def test_song_titles_with_dollar_signs_are_drawn_not_parsed_as_maths(tmp_path: Path) -> None:
    plan = small_plan(3, title="Money $$ for $nothing")
    pdf, _png = write_formation_sheet(plan, tmp_path / "f.pdf", tmp_path / "f.png")
    assert _pdf_pages(pdf) == 3


def test_caption_names_section_counts_and_eights() -> None:
    plan = small_plan(3, n_counts=48)
    title, line = panel_caption(plan, 1)
    span = plan.formations[1]
    assert "2/3" in title and plan.music.section_at(span.start_count).label in title
    assert f"counts {span.start_count}–{span.end_count - 1}" in line
    assert eights_in(plan.music, 16, 28) == [3, 4]
    assert eight_and_count(plan.music, 16) == (3, 1) and eight_and_count(plan.music, 27) == (4, 4)
    assert f"eight 3 count {span.start_count - 16 + 1}" in line


def test_pickup_counts_before_the_first_eight_belong_to_eight_zero() -> None:
    from dataclasses import replace

    from gunbu.music.model import Eight

    music = small_plan(3).music
    shifted = replace(music, eights=tuple(Eight(e.start_count + 3, e.start_s) for e in music.eights))
    assert eight_and_count(shifted, 0) == (0, 6)
    assert eight_and_count(shifted, 2) == (0, 8)
    assert eight_and_count(shifted, 3) == (1, 1)


def test_arrows_come_from_the_transition_leaving_each_formation() -> None:
    plan = small_plan(3)
    assert next_transition(plan, 0) is plan.transitions[0]
    assert next_transition(plan, 1) is plan.transitions[1]
    assert next_transition(plan, 2) is None


def test_each_pdf_page_shows_its_own_formation_only(tmp_path: Path) -> None:
    """The pages share one figure and its stage (issue 16): nothing of a page may stay on the next."""
    import shutil
    import subprocess

    if shutil.which("pdftotext") is None:
        pytest.skip("needs pdftotext (poppler-utils) to read the PDF's pages")
    plan = small_plan(4)
    pdf, _png = write_formation_sheet(plan, tmp_path / "f.pdf", tmp_path / "f.png")
    n = len(plan.formations)
    for page in range(1, n + 1):
        text = subprocess.run(
            ["pdftotext", "-f", str(page), "-l", str(page), str(pdf), "-"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        assert re.findall(r"Formation (\d+)/", text) == [str(page)]
        assert text.count("next:") == (1 if next_transition(plan, page - 1) is not None else 0)
        assert text.count("AUDIENCE") == 1  # the stage once, not once per page drawn before
