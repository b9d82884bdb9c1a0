"""The command line's value types: each turns one option's text into its value, or refuses it in one
line (``gunbu: error: …`` through :class:`~gunbu.cli._Parser`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from gunbu.errors import InputError
from gunbu.options import MAX_SEED


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def dancers(text: str) -> int:
    value = positive_int(text)
    if value > 64:
        raise argparse.ArgumentTypeError(f"at most 64 dancers are supported, got {value}")
    return value


def folder(text: str) -> Path:
    if not text.strip():
        raise argparse.ArgumentTypeError("is empty; give a folder")
    if "\0" in text:
        raise argparse.ArgumentTypeError("holds a NUL character; give a folder")
    return Path(text)


def seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"must be from 0 to {MAX_SEED}, got {value}")
    return value


def fps(text: str) -> int:
    value = positive_int(text)
    if value not in (24, 25, 30, 50, 60):
        raise argparse.ArgumentTypeError(f"fps must be one of 24, 25, 30, 50, 60; got {value}")
    return value


def parse_stage(text: str | None) -> tuple[float, float] | None:
    """``WxD`` in metres; None (the default stage of gunbu.stage.Stage) when not given."""
    if text is None:
        return None
    try:
        w, d = (float(x) for x in text.lower().split("x"))
    except ValueError:
        raise InputError(f"--stage must look like 10x8 (width x depth in metres), got {text!r}") from None
    # Real stages run from a few metres to a stadium's ~60 m; beyond that nothing is visible on screen.
    if not (1.0 <= w <= 100.0 and 1.0 <= d <= 100.0):
        raise InputError(f"--stage {text}: width and depth must each be between 1 and 100 metres")
    return w, d
