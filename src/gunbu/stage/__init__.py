"""Stage: formation patterns (library + generator) and collision-free formation transitions.

METHOD §3, §3.3, §3.4 and §4.2; conventions in docs/STAGE.md.

The names are loaded when first used (PEP 562, as in :mod:`gunbu.choreo`): a process that only reads
a plan (the formation sheet's, issue 16) needs the formation and transition classes, not the
generator, the pattern sheet and scipy.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from gunbu.lazy import lazy_getattr

# Loaded here, not on first use: the submodule of the same name would shadow the function.
from gunbu.stage.generate import generate

if TYPE_CHECKING:
    from gunbu.stage.library import candidates_for, load_pattern_file, patterns
    from gunbu.stage.model import SHAPES, Formation, Stage
    from gunbu.stage.paths import min_clearance
    from gunbu.stage.sheet import draw_pattern_sheet
    from gunbu.stage.transition import FIXES, Transition, plan_transition

_WHERE = {
    "FIXES": "transition",
    "SHAPES": "model",
    "Formation": "model",
    "Stage": "model",
    "Transition": "transition",
    "candidates_for": "library",
    "draw_pattern_sheet": "sheet",
    "load_pattern_file": "library",
    "min_clearance": "paths",
    "patterns": "library",
    "plan_transition": "transition",
}

__all__ = [
    "FIXES",
    "SHAPES",
    "Formation",
    "Stage",
    "Transition",
    "candidates_for",
    "draw_pattern_sheet",
    "generate",
    "load_pattern_file",
    "min_clearance",
    "patterns",
    "plan_transition",
]


__getattr__ = lazy_getattr(__name__, _WHERE, globals())
