"""Colour helpers and the mannequin data file for the exporters.

Which colour dancer k wears is decided in one place, :func:`dancer_color` (also
``gunbu.show.colors.dancer_color``), so scene.glb, formations.pdf and show.json agree; this module
also converts those colours for glTF.
"""

from __future__ import annotations

import colorsys
import json
from functools import lru_cache
from importlib import resources
from typing import Any

from gunbu.errors import DataError

# Twelve well-separated hues first (readable on a dark stage and on paper), then golden-ratio hues.
BASE_PALETTE = (
    "#e6194b",
    "#3cb44b",
    "#ffe119",
    "#4363d8",
    "#f58231",
    "#911eb4",
    "#42d4f4",
    "#f032e6",
    "#bfef45",
    "#fabed4",
    "#469990",
    "#dcbeff",
)


def dancer_color(k: int) -> str:
    """Colour of dancer ``k`` (0-based) as ``#rrggbb``."""
    if k < len(BASE_PALETTE):
        return BASE_PALETTE[k]
    hue = (0.13 + 0.618033988749895 * k) % 1.0
    light = 0.55 if k % 2 else 0.45
    r, g, b = colorsys.hls_to_rgb(hue, light, 0.75)
    return f"#{round(r * 255):02x}{round(g * 255):02x}{round(b * 255):02x}"


def dancer_colors(n: int) -> list[str]:
    return [dancer_color(k) for k in range(n)]


@lru_cache(maxsize=1)
def mannequin_data() -> dict[str, Any]:
    """The mannequin data file (segments, badge, floor)."""
    try:
        text = resources.files("gunbu").joinpath("data/export/mannequin.json").read_text(encoding="utf-8")
        data = json.loads(text)
    except (OSError, json.JSONDecodeError) as e:
        raise DataError(f"gunbu/data/export/mannequin.json is unreadable ({e}); reinstall gunbu") from None
    if data.get("format") != "gunbu.mannequin/1":
        raise DataError("gunbu/data/export/mannequin.json is not a gunbu.mannequin/1 file; reinstall gunbu")
    return data


def dancer_label(dancer: int) -> str:
    """The number a person sees for the 0-based dancer index: "01", "02", …"""
    return f"{dancer + 1:02d}"


def hex_to_srgb(color: str) -> tuple[float, float, float]:
    c = color.lstrip("#")
    if len(c) != 6:
        raise DataError(f"colour {color!r} is not #rrggbb")
    return tuple(int(c[i : i + 2], 16) / 255.0 for i in (0, 2, 4))  # type: ignore[return-value]


def hex_to_linear(color: str) -> tuple[float, float, float]:
    """glTF's baseColorFactor is linear; convert from sRGB (IEC 61966-2-1 transfer function)."""

    def lin(v: float) -> float:
        return v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4

    return tuple(lin(v) for v in hex_to_srgb(color))  # type: ignore[return-value]


def text_color_on(color: str) -> str:
    """Black or white, whichever reads better on ``color`` (relative luminance, WCAG)."""
    r, g, b = hex_to_linear(color)
    return "#000000" if 0.2126 * r + 0.7152 * g + 0.0722 * b > 0.25 else "#ffffff"
