"""The choreography planner: key motions, move allocation and formation choice (METHOD §3.1–3.4).

The names are loaded when first used (PEP 562): a process that only reads a plan (the formation
sheet's, issue 16) needs :mod:`gunbu.choreo.model`, not the planner and everything it loads.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from gunbu.lazy import lazy_getattr

if TYPE_CHECKING:
    from gunbu.choreo.model import Decision, FormationSpan, MoveSlot, Plan, TransitionSpan
    from gunbu.choreo.planner import plan

_WHERE = {
    "Decision": "model",
    "FormationSpan": "model",
    "MoveSlot": "model",
    "Plan": "model",
    "TransitionSpan": "model",
    "plan": "planner",
}

__all__ = ["Decision", "FormationSpan", "MoveSlot", "Plan", "TransitionSpan", "plan"]


__getattr__ = lazy_getattr(__name__, _WHERE, globals())
