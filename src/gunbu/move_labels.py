"""Move names as dancers read them on a sheet or in the viewer.

A captured move's name is an id that keeps it stable and traceable
(``aist_krump_bm05_d30_mkr4_e2c1_2_hit``: genre, basic move 5 of the AIST++ genre, dancer 30, music
mKR4, cut at eight 2 count 1, 2 counts long, a hit), which reads as noise on a count sheet. Its label
says what a dancer can use: the genre, which of the genre's ten basic moves or which routine it
comes from (the same basic move danced by several people is one move to learn), its length, a hit,
a mirrored copy and, for a travel, how it travels: ``Krump basic 5 · 2 counts · hit``.
Authored moves (``step_touch_mirror``) read as their words. Pure string work, light on purpose
like :mod:`gunbu.genres`: the sheet process imports it without the motion package.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

_CAPTURED = re.compile(
    r"^(?:(?P<travel>jump|slide|walk)_)?aist_(?P<genre>[a-z]+)_(?P<kind>bm|fm)(?P<take>\d+)_d\d+_m\w+?"
    r"_e(?P<eight>\d+)c(?P<count>\d+(?:and)?)_(?P<counts>\d+)(?P<hit>_hit)?(?P<mirror>_mirror)?$"
)


@dataclass(frozen=True)
class _Words:
    genre: dict[str, str]
    basic: str  # {n}: which of the genre's ten basic moves
    routine: str  # {n}: the routine, {e}: its eight
    from_count: str  # {c}: the count the cut starts on, when not the eight's first
    one_count: str
    n_counts: str
    hit: str
    mirror: str
    travel: dict[str, str]


_WORDS = {
    "en": _Words(
        genre={
            "break": "Break",
            "pop": "Pop",
            "lock": "Lock",
            "hiphop": "Hip-hop",
            "lahiphop": "LA hip-hop",
            "house": "House",
            "waack": "Waack",
            "krump": "Krump",
            "streetjazz": "Street jazz",
            "balletjazz": "Ballet jazz",
        },
        basic="basic {n}",
        routine="routine {n}, eight {e}",
        from_count=" from {c}",
        one_count="1 count",
        n_counts="{n} counts",
        hit="hit",
        mirror="mirrored",
        travel={"jump": "jump", "slide": "slide", "walk": "walk"},
    ),
    "ja": _Words(
        genre={
            "break": "ブレイク",
            "pop": "ポップ",
            "lock": "ロック",
            "hiphop": "ヒップホップ",
            "lahiphop": "LAヒップホップ",
            "house": "ハウス",
            "waack": "ワック",
            "krump": "クランプ",
            "streetjazz": "ストリートジャズ",
            "balletjazz": "バレエジャズ",
        },
        basic="ベーシック{n}",
        routine="ルーティン{n}の{e}エイト目",
        from_count="{c}カウントから",
        one_count="1カウント",
        n_counts="{n}カウント",
        hit="ヒット",
        mirror="左右反転",
        travel={"jump": "ジャンプ", "slide": "スライド", "walk": "ウォーク"},
    ),
}


def move_label(name: str, lang: str = "en") -> str:
    """The label of move ``name`` in ``lang`` (en or ja); an authored move's words for any other."""
    m = _CAPTURED.match(name)
    if m is None:
        return name.replace("_", " ")
    w = _WORDS.get(lang, _WORDS["en"])
    genre = w.genre.get(m["genre"], m["genre"])
    counts = int(m["counts"])
    source = (w.basic if m["kind"] == "bm" else w.routine).format(n=int(m["take"]), e=int(m["eight"]))
    if m["kind"] == "fm" and m["count"] != "1":  # a routine's cut that starts inside its eight
        source += w.from_count.format(c=m["count"].replace("and", "&"))
    parts = [f"{genre} {source}"]
    parts.append(w.one_count if counts == 1 else w.n_counts.format(n=counts))
    if m["hit"]:
        parts.append(w.hit)
    if m["mirror"]:
        parts.append(w.mirror)
    if m["travel"]:
        parts.insert(0, w.travel[m["travel"]])
    return " · ".join(parts)
