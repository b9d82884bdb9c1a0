"""Music analysis: from a song file to the ``gunbu.music/1`` :class:`MusicAnalysis`.

The names are loaded when first used (PEP 562): a process that only reads a plan (the formation
sheet's, issue 16) needs :mod:`gunbu.music.model`, not the analysis and its scipy modules (measured:
1.9 s of CPU to unpickle a plan when every package loaded everything).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from gunbu.lazy import lazy_getattr

if TYPE_CHECKING:
    from gunbu.music.analysis import analyze, analyze_with_midi
    from gunbu.music.model import Accent, Eight, MusicAnalysis, Repetition, Section

_WHERE = {
    "Accent": "model",
    "Eight": "model",
    "MusicAnalysis": "model",
    "Repetition": "model",
    "Section": "model",
    "analyze": "analysis",
    "analyze_with_midi": "analysis",
}

__all__ = ["Accent", "Eight", "MusicAnalysis", "Repetition", "Section", "analyze", "analyze_with_midi"]


__getattr__ = lazy_getattr(__name__, _WHERE, globals())
