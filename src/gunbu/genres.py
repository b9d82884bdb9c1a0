"""The dance genres of the captured move library (AIST++) and ``--style``'s reading of them.

Light on purpose (no numpy): the command line checks ``--style`` before any stage is imported.
"""

from __future__ import annotations

from gunbu.errors import InputError

GENRES = (
    "break",
    "pop",
    "lock",
    "hiphop",
    "la-hiphop",
    "house",
    "waack",
    "krump",
    "street-jazz",
    "ballet-jazz",
)
AUTO = "auto"


def parse_style(text: str | tuple[str, ...] | None) -> tuple[str, ...]:
    """``auto`` → ``()``; ``"pop,lock"`` → ``("lock", "pop")``; an unknown genre is an InputError."""
    if text is None:
        return ()
    parts = [p.strip().lower() for p in (text.split(",") if isinstance(text, str) else text)]
    parts = [p for p in parts if p]
    if not parts or parts == [AUTO]:
        return ()
    bad = [p for p in parts if p not in GENRES]
    if bad:
        raise InputError(f"--style {bad[0]}: unknown genre; choose auto or any of {', '.join(GENRES)}")
    return tuple(sorted(set(parts)))
