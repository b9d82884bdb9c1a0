"""Number badges: a small PNG per dancer (its number on a white disc ringed in its colour).

Drawn with Pillow (matplotlib's own image library, so always installed with it) and matplotlib's
bundled DejaVu Sans Bold, which is identical on every machine: the PNG bytes are reproducible.
"""

from __future__ import annotations

import importlib.util
import io
from functools import lru_cache
from pathlib import Path

from PIL import Image, ImageDraw, ImageFont

# Supersampled, then reduced: smooth edges without relying on Pillow's antialiasing of ellipses.
_SUPERSAMPLE = 4


@lru_cache(maxsize=1)
def _font_path() -> Path:
    # The package's folder, found without importing matplotlib (half a second; issue 16).
    spec = importlib.util.find_spec("matplotlib")
    if spec is None or not spec.submodule_search_locations:
        raise ModuleNotFoundError("matplotlib (for its DejaVu font) is not installed")
    return (
        Path(list(spec.submodule_search_locations)[0]) / "mpl-data" / "fonts" / "ttf" / "DejaVuSans-Bold.ttf"
    )


@lru_cache(maxsize=256)  # the same dancers' badges again in the next show of a batch worker
def badge_png(label: str, color: str, size_px: int = 128) -> bytes:
    """PNG bytes (RGBA, transparent outside the disc) of ``label`` on a white disc ringed in ``color``."""
    big = size_px * _SUPERSAMPLE
    img = Image.new("RGBA", (big, big), (0, 0, 0, 0))
    draw = ImageDraw.Draw(img)
    pad = int(big * 0.015)
    draw.ellipse((pad, pad, big - 1 - pad, big - 1 - pad), fill=color)
    ring = int(big * 0.11)
    draw.ellipse((pad + ring, pad + ring, big - 1 - pad - ring, big - 1 - pad - ring), fill="#ffffff")
    font = ImageFont.truetype(str(_font_path()), int(big * (0.42 if len(label) <= 2 else 0.32)))
    draw.text((big / 2, big / 2), label, fill="#111111", font=font, anchor="mm")
    small = img.resize((size_px, size_px), Image.Resampling.LANCZOS)
    buf = io.BytesIO()
    small.save(buf, format="PNG", optimize=False)
    return buf.getvalue()
