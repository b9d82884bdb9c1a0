"""The words on the paper sheets (formations.pdf, the count sheets) in English and Japanese.

A small table per language, as in the viewer (viewer/src/i18n.ts): no i18n framework. Section labels
(``intro``, ``A`` … ``outro``) are named as Japanese choreographers name them (イントロ, Aメロ, サビ …).
"""

from __future__ import annotations

LANGS = ("en", "ja")

_EN = {
    "formation": "Formation",
    "dancers": "dancers",
    "dancer": "Dancer",
    "audience": "AUDIENCE",
    "stage_right": "stage right",
    "stage_left": "stage left",
    "counts": "counts",
    "eight": "eight",
    "count": "count",
    "next": "next",
    "arrows": "arrows",
    "floor_numbers": "floor numbers",
    "metres": "m from centre",
    "count_sheet": "count sheet",
    "col_eight": "Eight",
    "col_where": "Mark",
    "col_move": "Move",
    "col_role": "Role",
    "col_travel": "Travel",
    "col_pass": "Passes",
    "stand": "stay",
    "page": "page",
    "facing": "facing: the audience (wedge)",
}

_JA = {
    "formation": "フォーメーション",
    "dancers": "人",
    "dancer": "ダンサー",
    "audience": "客席",
    "stage_right": "下手",  # the audience’s left
    "stage_left": "上手",
    "counts": "カウント",
    "eight": "エイト",
    "count": "カウント",
    "next": "次",
    "arrows": "矢印",
    "floor_numbers": "場ミリ番号",
    "metres": "中心からの距離 (m)",
    "count_sheet": "カウント表",
    "col_eight": "エイト",
    "col_where": "立ち位置",
    "col_move": "振り",
    "col_role": "役割",
    "col_travel": "移動",
    "col_pass": "すれ違う相手",
    "stand": "その場",
    "page": "ページ",
    "facing": "向き: 客席(くさび形)",
}

_SECTIONS_JA = {
    "intro": "イントロ",
    "A": "Aメロ",
    "B": "Bメロ",
    "C": "Cメロ",
    "chorus": "サビ",
    "bridge": "ブリッジ",
    "interlude": "間奏",
    "outro": "アウトロ",
}

_ROLES_JA = {
    "unison": "ユニゾン",
    "fill": "つなぎ",
    "featured": "メイン",
    "accent": "キメ",
    "canon": "カノン",
    "group": "グループ",
    "individual": "ソロ",
    "travel": "移動",
    "hook": "フック",
    "opening": "はじめ",
}


def text(key: str, lang: str = "en") -> str:
    """A sheet word in ``lang`` (``en`` or ``ja``)."""
    return (_JA if lang == "ja" else _EN)[key]


def section_name(label: str, lang: str = "en") -> str:
    """A section label as the sheet prints it."""
    return _SECTIONS_JA.get(label, label) if lang == "ja" else label


_TRAVEL_JA = {"walk": "ウォーク", "step_touch": "ステップタッチ", "slide": "スライド", "jump": "ジャンプ"}


def travel_name(kind: str, lang: str = "en") -> str:
    """How a dancer travels (show.json ``transitions[].travel_kind``) as the sheet prints it."""
    return _TRAVEL_JA.get(kind, kind) if lang == "ja" else kind.replace("_", " ")


def role_name(role: str, lang: str = "en") -> str:
    """A move's role (show.json ``moves[].role``) as the sheet prints it."""
    return _ROLES_JA.get(role, role) if lang == "ja" else role
