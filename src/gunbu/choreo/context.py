"""What every step of the plan reads (METHOD §3.1): the song, the group, the stage, the moves, the
rules and the seed. A step that needs more from the user (a pinned formation, a chosen travel style)
takes it from here too."""

from __future__ import annotations

from dataclasses import dataclass

from gunbu.choreo.keymotions import MoveInfo
from gunbu.choreo.rules import Rules
from gunbu.edits import Edits
from gunbu.music.model import MusicAnalysis
from gunbu.stage import Stage


@dataclass(frozen=True)
class PlanContext:
    music: MusicAnalysis
    n: int  # dancers
    stage: Stage
    moves: dict[str, MoveInfo]
    rules: Rules
    seed: int
    edits: Edits | None = None  # the user's pins (gunbu.choreo.pins); None: plan freely
