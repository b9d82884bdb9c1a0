"""The formation sheet's second process: it reads the pickled plan and draws formations.pdf/png.

Its own small module (issue 16): a spawned process imports the module of its target, and the target
used to live in :mod:`gunbu.build`, so the child loaded every stage of the pipeline before drawing
(measured on RWC P004, 7 dancers: 5.7 s of CPU in the child, 1.9 s of it imports to read the plan).
Here it loads only matplotlib, the sheet and the classes the plan is made of; the child is a fresh
interpreter (``python -c``), so the command's own module is not imported into it either.

:class:`SheetProcess` starts that interpreter at the start of a run, before the plan exists: it
imports matplotlib and the sheet modules (about a second of CPU) on the other core while the show's
process imports its stages and analyses the song, then waits on its stdin for the plan's file.
"""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from gunbu.choreo.model import Plan

# False where the process lives on (a batch worker): the sheet is drawn in it, matplotlib loaded once.
IN_SECOND_PROCESS = True


def draw_sheet_file(plan_file: str, pdf: str, png: str, lang: str = "en", counts: str = "") -> None:
    warnings.simplefilter("ignore")  # a spawned process: the command line's filter is not inherited
    try:
        plan = pickle.loads(Path(plan_file).read_bytes())
        Path(plan_file).unlink(missing_ok=True)
        write_sheets(plan, Path(pdf), Path(png), lang, Path(counts) if counts else None)
    except BaseException:  # the parent draws it again and reports the error in its one line
        raise SystemExit(1) from None


def serve() -> None:
    """The pre-started process's entry: load the drawing modules, then draw the sheets of the one
    request read from stdin (a JSON list of :func:`draw_sheet_file`'s arguments); an empty stdin (the
    run failed before its plan) ends it quietly."""
    warnings.simplefilter("ignore")
    try:
        import gunbu.choreo.model  # noqa: F401 - the plan's classes, loaded while the parent plans
        import gunbu.export.counts  # noqa: F401
        import gunbu.export.sheet  # noqa: F401

        line = sys.stdin.readline()
        request = json.loads(line) if line.strip() else None
    except BaseException:  # drawn by the parent (finish() finds no file) and its error said there
        raise SystemExit(1) from None
    if request is not None:
        draw_sheet_file(*request)


def start_sheets() -> SheetProcess | None:
    """The sheet's process started now (its imports overlap the run's), or None where the sheet is
    drawn in the show's process (:data:`IN_SECOND_PROCESS`)."""
    return SheetProcess() if IN_SECOND_PROCESS else None


class SheetProcess:
    """A second interpreter running :func:`serve`, started before the plan is made; :meth:`send`
    gives it the plan. ``proc`` is None when no second process can run here."""

    def __init__(self) -> None:
        self.plan_file: Path | None = None
        code = "from gunbu.export.sheet_file import serve; serve()"
        try:
            # Its own session: Ctrl-C is the parent's to handle (it stops this process), not a
            # traceback from a child waiting on its stdin.
            self.proc: subprocess.Popen[bytes] | None = subprocess.Popen(
                [sys.executable, "-c", code], stdin=subprocess.PIPE, start_new_session=True
            )
        except OSError:  # no second process here (e.g. a restricted sandbox)
            self.proc = None

    def send(self, plan: Plan, pdf: Path, png: Path, lang: str, counts: Path | None) -> bool:
        """Give the plan to the process (through a file: a pickle written into its pipe would make
        this process wait until the child reads it); False when it cannot take it."""
        if self.proc is None or self.proc.stdin is None or self.proc.poll() is not None:
            return False
        try:
            fd, name = tempfile.mkstemp(prefix="gunbu-plan-", suffix=".pickle")
            self.plan_file = Path(name)
            with os.fdopen(fd, "wb") as f:
                pickle.dump(plan, f, protocol=pickle.HIGHEST_PROTOCOL)
            request = [name, str(pdf), str(png), lang, str(counts) if counts else ""]
            self.proc.stdin.write((json.dumps(request) + "\n").encode("utf-8"))
            self.proc.stdin.close()
            return True
        except OSError:  # the process ended meanwhile (a broken pipe): drawn here
            self.stop()
            return False

    def wait(self, timeout_s: float) -> int | None:
        """Wait for the drawing; the exit status (None when there was no process)."""
        if self.proc is None:
            return None
        try:
            return self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.stop()
            return None
        finally:
            self._drop_plan()

    def stop(self) -> None:
        """End the process (a failed run, or it could not take the plan)."""
        if self.proc is not None:
            if self.proc.poll() is None:
                self.proc.kill()
            self.proc.wait()
            if self.proc.stdin is not None:
                try:
                    self.proc.stdin.close()
                except OSError:
                    pass
        self._drop_plan()

    def _drop_plan(self) -> None:
        if self.plan_file is not None:
            self.plan_file.unlink(missing_ok=True)


def write_sheets(plan: Plan, pdf: Path, png: Path, lang: str, counts: Path | None) -> None:
    """formations.pdf/png and, when ``counts`` names the show folder, the count sheets in it."""
    from gunbu.export.sheet import write_formation_sheet

    write_formation_sheet(plan, pdf, png, lang)
    if counts is not None:
        from gunbu.export.counts import write_count_sheets

        write_count_sheets(plan, counts, lang)
