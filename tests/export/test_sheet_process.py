"""The formation sheet's second process, started before the plan exists (issue 16)."""

from __future__ import annotations

from pathlib import Path

import pytest
from export_helpers import small_plan

from gunbu.build import SheetWriter
from gunbu.export.sheet import write_formation_sheet
from gunbu.export.sheet_file import SheetProcess


def test_a_prestarted_process_draws_the_same_sheet_as_this_process(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("PYTHONPATH", str(Path(__file__).parent))  # the test plan's class, unpickled there
    plan = small_plan(4)
    process = SheetProcess()
    assert process.proc is not None
    writer = SheetWriter(plan, tmp_path / "f.pdf", tmp_path / "f.png", "en", None, process)
    assert writer.process is process  # it took the plan
    writer.finish()
    assert process.proc.returncode == 0
    assert process.plan_file is not None and not process.plan_file.exists()
    here = tmp_path / "here"
    here.mkdir()
    write_formation_sheet(plan, here / "f.pdf", here / "f.png")
    assert (tmp_path / "f.png").read_bytes() == (here / "f.png").read_bytes()
    assert (tmp_path / "f.pdf").read_bytes() == (here / "f.pdf").read_bytes()


def test_a_run_that_fails_before_its_plan_stops_the_process(tmp_path: Path) -> None:
    process = SheetProcess()
    process.stop()
    assert process.proc is not None and process.proc.returncode is not None
    assert not list(tmp_path.iterdir())


def test_a_process_that_cannot_draw_leaves_the_sheet_to_this_process(tmp_path: Path) -> None:
    plan = small_plan(3)
    process = SheetProcess()
    process.stop()  # ended before the plan: send() refuses, finish() draws here
    writer = SheetWriter(plan, tmp_path / "f.pdf", tmp_path / "f.png", "en", None, process)
    assert writer.process is None
    writer.finish()
    assert (tmp_path / "f.pdf").is_file() and (tmp_path / "f.png").is_file()


def test_a_process_given_no_plan_ends_quietly_when_its_parent_closes_the_pipe(tmp_path: Path) -> None:
    process = SheetProcess()
    assert process.proc is not None and process.proc.stdin is not None
    process.proc.stdin.close()  # what a parent killed before its plan leaves behind
    assert process.proc.wait(timeout=120) == 0
    assert not list(tmp_path.iterdir())
