"""Readable titles for moves, computed from their tags (issue 19: captured moves' ids are not names).

A captured move's id (``aist_hiphop_fm20_d24_mmh5_e3c5_8``) names its source, which a choreographer
cannot read; the move sheet shows a title made from what the move is instead (show sheets and the
viewer read ids through :mod:`gunbu.move_labels`): genre, focus, length,
level, travel and hits — ``hiphop full-body eight · walks 1.2 m left · hits 1, 3, 5&``. Authored
and user moves keep their own names (underscores read as spaces).
"""

from __future__ import annotations

from gunbu.motion.clip import MoveTags

MIRROR_SUFFIX = "_mirror"
LENGTH_WORDS = {1: "one", 2: "two", 4: "four", 8: "eight"}
FOCUS_WORDS = {"upper": "arms", "lower": "footwork", "whole": "full-body"}
CATEGORY_WORDS = {"accent": "hit", "turn": "turn", "jump": "jump", "idle": "groove"}
TRAVEL_WORDS = {"walk": "walks", "step_touch": "step-touches", "slide": "slides", "jump": "jumps"}
# travel_dir_deg: 0 toward the audience (the dancer's front), +90 toward +x (the dancer's left).
DIRECTIONS = ("forward", "left", "back", "right")
MAX_HITS_SHOWN = 4


def is_captured(name: str, tags: MoveTags) -> bool:
    """A move of the motion-captured library (an id, not a name): it has a genre and a source."""
    return tags.genre is not None and tags.source is not None


def _direction(deg: float) -> str:
    return DIRECTIONS[int(round((deg % 360.0) / 90.0)) % 4]


def _count_word(offset: float) -> str:
    """A hit's offset into the move (0 = its first count) as a dancer counts it: 1, 2, 2& …"""
    whole = int(offset // 1)
    return f"{whole + 1}" + ("&" if offset - whole >= 0.25 else "")


def _hits(hits: tuple[float, ...]) -> str:
    if not hits:
        return ""
    shown = ", ".join(_count_word(h) for h in hits[:MAX_HITS_SHOWN]) + (
        ", …" if len(hits) > MAX_HITS_SHOWN else ""
    )
    return f"hit on {shown}" if len(hits) == 1 else f"hits {shown}"


def move_title(
    name: str, tags: MoveTags, counts: int, hits: tuple[float, ...] = (), short: bool = False
) -> str:
    """The move's title: its tags in words for a captured move, else its own name. ``short``
    leaves out the hits (a narrow column)."""
    if not is_captured(name, tags):
        return name.replace("_", " ")
    mirrored = name.endswith(MIRROR_SUFFIX)
    kind = CATEGORY_WORDS.get(tags.category, FOCUS_WORDS.get(tags.focus, tags.focus))
    length = LENGTH_WORDS.get(int(counts), f"{counts}-count")
    head = f"{tags.genre} {kind} {length}" if kind != "hit" else f"{tags.genre} {FOCUS_WORDS[tags.focus]} hit"
    bits = [head]
    if tags.level != "standing":
        bits.append(f"{tags.level} level" if tags.level == "low" else "floor work")
    if tags.travels:
        verb = TRAVEL_WORDS.get(tags.travel_family or "", TRAVEL_WORDS.get(tags.travel_kind or "", "travels"))
        bits.append(f"{verb} {tags.travel_m:.1f} m {_direction(tags.travel_dir_deg)}")
    elif abs(tags.facing_change_deg) >= 90.0:
        bits.append(
            f"turns {abs(tags.facing_change_deg):.0f}° {'left' if tags.facing_change_deg > 0 else 'right'}"
        )
    if hits and not short:
        bits.append(_hits(tuple(hits)))
    title = " · ".join(bits)
    return f"{title} (mirrored)" if mirrored else title
