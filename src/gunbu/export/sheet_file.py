"""The formation sheet's second process: it reads the pickled plan and draws formations.pdf/png.

Its own small module (issue 16): a spawned process imports the module of its target, and the target
used to live in :mod:`gunbu.build`, so the child loaded every stage of the pipeline before drawing
(measured on RWC P004, 7 dancers: 5.7 s of CPU in the child, 1.9 s of it imports to read the plan).
Here it loads only matplotlib, the sheet and the classes the plan is made of.
"""

from __future__ import annotations

import pickle
import warnings
from pathlib import Path


def draw_sheet_file(plan_file: str, pdf: str, png: str) -> None:
    warnings.simplefilter("ignore")  # a spawned process: the command line's filter is not inherited
    try:
        from gunbu.export.sheet import write_formation_sheet

        plan = pickle.loads(Path(plan_file).read_bytes())
        Path(plan_file).unlink(missing_ok=True)
        write_formation_sheet(plan, Path(pdf), Path(png))
    except BaseException:  # the parent draws it again and reports the error in its one line
        raise SystemExit(1) from None
