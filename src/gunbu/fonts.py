"""Fonts of the sheets (formations.pdf/png, the move and formation sheets): a CJK-capable font after
matplotlib's own, so a Japanese (Chinese, Korean) song title or move name is drawn, not dropped.

``scripts/sysdeps.sh`` installs Debian's ``fonts-noto-cjk``; IPA Gothic and the other common CJK
fonts are used when that one is absent. Matplotlib (3.6 and later) falls back glyph by glyph through
the families of ``font.sans-serif``, so Latin text keeps DejaVu Sans and only what it lacks comes from
the CJK font.
"""

from __future__ import annotations

import functools
import logging
import unicodedata
from pathlib import Path
from typing import Any

# Families in the order they are preferred, with the files Debian installs them as (looked up
# directly: matplotlib's font cache may predate the font's installation).
CJK_FONTS = (
    ("Noto Sans CJK JP", "/usr/share/fonts/opentype/noto/NotoSansCJK-Regular.ttc"),
    ("Noto Sans CJK JP", "/usr/share/fonts/opentype/noto/NotoSansCJK-Bold.ttc"),
    ("IPAGothic", "/usr/share/fonts/opentype/ipafont-gothic/ipag.ttf"),
    ("IPAexGothic", "/usr/share/fonts/opentype/ipaexfont-gothic/ipaexg.ttf"),
    ("Noto Sans JP", ""),
    ("Source Han Sans JP", ""),
    ("TakaoGothic", "/usr/share/fonts/truetype/takao-gothic/TakaoGothic.ttf"),
    ("VL Gothic", "/usr/share/fonts/truetype/vlgothic/VL-Gothic-Regular.ttf"),
    ("Droid Sans Fallback", "/usr/share/fonts/truetype/droid/DroidSansFallbackFull.ttf"),
    ("WenQuanYi Zen Hei", "/usr/share/fonts/truetype/wqy/wqy-zenhei.ttc"),
)
INSTALL_HINT = "apt install fonts-noto-cjk"
SHEET_FAMILY = "DejaVu Sans"  # matplotlib's own font, shipped with it: the sheets' Latin text


@functools.cache
def cjk_family() -> str | None:
    """The first CJK-capable family matplotlib can use here, registering its file when needed."""
    from matplotlib import font_manager  # matplotlib (~1 s) only where a sheet is drawn

    known = {f.fname for f in font_manager.fontManager.ttflist}
    found: str | None = None
    for family, path in CJK_FONTS:
        if found is not None and family != found:
            break
        if path and path not in known and Path(path).is_file():
            try:
                font_manager.fontManager.addfont(path)  # the bold face too, when it is there
            except (OSError, RuntimeError, ValueError):
                continue
        if family in {f.name for f in font_manager.fontManager.ttflist}:
            found = family
    return found


def quiet_font_warnings() -> None:
    # "findfont: Failed to find font weight bold for IPAGothic, now using 400": a face the font
    # does not have is drawn in the regular one, which is all the user needs to know.
    logging.getLogger("matplotlib.font_manager").setLevel(logging.ERROR)


def use_sheet_fonts() -> str | None:
    """Put the CJK family after the sheets' Latin font; returns it (None: there is none)."""
    import matplotlib  # only where a sheet is drawn

    quiet_font_warnings()
    family = cjk_family()
    if family is not None:
        # Fallback goes through the families named in font.family (a generic name stands for one).
        matplotlib.rcParams["font.family"] = [SHEET_FAMILY, family, "sans-serif"]
    return family


@functools.cache
def _latin_glyphs() -> frozenset[int]:
    """The characters the sheets' Latin font draws."""
    from matplotlib import font_manager

    return frozenset(font_manager.get_font(font_manager.findfont(SHEET_FAMILY)).get_charmap())


def fallback_where_needed(fig: Any) -> None:
    """The fallback chain of :func:`use_sheet_fonts` given to the texts of the matplotlib figure
    ``fig`` that the Latin font does not draw whole, for a figure whose texts were made with the
    Latin font alone (``font.family`` = :data:`SHEET_FAMILY`): matplotlib looks every text's font up
    through each family of the chain, and registering the CJK font takes 0.15 s, so the formation
    sheet pays for them only where a text needs them (issue 16). What is drawn is the same."""
    from matplotlib.text import Text

    latin = _latin_glyphs()
    for t in fig.findobj(Text):
        if not all(ord(ch) in latin or ch in "\n\t" for ch in t.get_text()):
            family = cjk_family()
            t.set_fontfamily([SHEET_FAMILY, family, "sans-serif"] if family is not None else ["sans-serif"])


def needs_cjk(text: str) -> bool:
    """Text with characters of the CJK scripts (kana, hangul, ideographs, full-width forms)."""
    for ch in text:
        if ord(ch) < 0x2E80:
            continue
        name = unicodedata.name(ch, "")
        if any(w in name for w in ("CJK", "HIRAGANA", "KATAKANA", "HANGUL", "FULLWIDTH", "IDEOGRAPH")):
            return True
    return False


def missing_font_note(text: str) -> str | None:
    """A note for the user when ``text`` needs a CJK font and none is installed (else None)."""
    if needs_cjk(text) and cjk_family() is None:
        return f"note: no Japanese/Chinese/Korean font found ({INSTALL_HINT}); the sheets show boxes for {text!r}"
    return None
