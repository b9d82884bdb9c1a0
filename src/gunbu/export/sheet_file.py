"""The formation sheet's second process: it reads the pickled plan and draws formations.pdf/png.

Its own small module (issue 16): a spawned process imports the module of its target, and the target
used to live in :mod:`gunbu.build`, so the child loaded every stage of the pipeline before drawing
(measured on RWC P004, 7 dancers: 5.7 s of CPU in the child, 1.9 s of it imports to read the plan).
Here it loads only matplotlib, the sheet and the classes the plan is made of; the child is a fresh
interpreter (``python -c``), so the command's own module is not imported into it either.
"""

from __future__ import annotations

import pickle
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from gunbu.choreo.model import Plan


def draw_sheet_file(plan_file: str, pdf: str, png: str, lang: str = "en", counts: str = "") -> None:
    warnings.simplefilter("ignore")  # a spawned process: the command line's filter is not inherited
    try:
        plan = pickle.loads(Path(plan_file).read_bytes())
        Path(plan_file).unlink(missing_ok=True)
        write_sheets(plan, Path(pdf), Path(png), lang, Path(counts) if counts else None)
    except BaseException:  # the parent draws it again and reports the error in its one line
        raise SystemExit(1) from None


def write_sheets(plan: Plan, pdf: Path, png: Path, lang: str, counts: Path | None) -> None:
    """formations.pdf/png and, when ``counts`` names the show folder, the count sheets in it."""
    from gunbu.export.sheet import write_formation_sheet

    write_formation_sheet(plan, pdf, png, lang)
    if counts is not None:
        from gunbu.export.counts import write_count_sheets

        write_count_sheets(plan, counts, lang)
