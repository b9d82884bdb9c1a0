"""The count sheets: ``dancers/NN_counts.pdf`` for each dancer and ``counts.pdf`` with them all.

A4 portrait, one row per eight: the dancer's mark on a small stage map (the others as grey dots,
the travel inside the eight as a line to where they arrive), the eight's number, counts, time and
section, the moves danced, their roles, the travel (how and how far) and whom the dancer passes on
the way (a pass: the two come closer than ``PASS_M`` during the travel and part again). What a
dancer writes on their own paper in rehearsal, taken from the plan.

Each page is one axes in page inches, everything on it collections and text: a 4-minute song has
about 45 eights, so several hundred small maps for a group, which separate axes would make slow.
"""

from __future__ import annotations

import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.collections import LineCollection, PatchCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Rectangle

from gunbu.choreo.model import Plan
from gunbu.errors import InputError
from gunbu.export.palette import dancer_color
from gunbu.export.sheet import _clock, _plain
from gunbu.export.sheet_text import role_name, section_name, text, travel_name
from gunbu.fonts import use_sheet_fonts
from gunbu.move_labels import move_label

A4_IN = (8.27, 11.69)
ROWS_PER_PAGE = 15
PASS_M = 1.2  # closest approach that counts as passing someone
SAMPLES_PER_COUNT = 4
ROW_TOP_IN = 10.55
ROW_H_IN = 0.66
MAP_W_IN = 0.72
COLUMNS_IN = {"eight": 0.45, "where": 1.05, "move": 1.95, "role": 4.75, "travel": 5.6, "pass": 6.45}
MOVE_CHARS = 44  # what fits the move column at 7 pt


@dataclass(frozen=True)
class EightRow:
    """What one dancer does in one eight."""

    eight: int  # 1-based
    start_count: int
    end_count: int  # exclusive
    section: str
    moves: tuple[str, ...]
    roles: tuple[str, ...]
    travel_kind: str  # "" when the dancer stays on their mark
    travel_m: float
    passes: tuple[int, ...]  # 0-based dancers passed
    start: tuple[float, float]
    end: tuple[float, float]
    others: tuple[tuple[float, float], ...]  # everyone's mark at the start (this dancer included)


def eight_spans(plan: Plan) -> list[tuple[int, int, int]]:
    """(1-based eight, first count, end count) of every eight of the song."""
    starts = [e.start_count for e in plan.music.eights]
    ends = [*starts[1:], plan.n_counts]
    return [(i + 1, a, b) for i, (a, b) in enumerate(zip(starts, ends, strict=True)) if b > a]


def _passes(track: np.ndarray, dancer: int) -> tuple[int, ...]:
    """Dancers whom ``dancer`` comes within PASS_M of during ``track`` (M, N, 2), closer than at both ends."""
    gaps = np.linalg.norm(track - track[:, dancer : dancer + 1], axis=2)  # (M, N)
    out = []
    for j in range(track.shape[1]):
        if j == dancer:
            continue
        closest = float(gaps[:, j].min())
        if closest < PASS_M and closest < gaps[0, j] - 0.05 and closest < gaps[-1, j] - 0.05:
            out.append(j)
    return tuple(out)


def dancer_rows(plan: Plan, dancer: int) -> list[EightRow]:
    """One row per eight for ``dancer`` (0-based)."""
    rows = []
    spans = eight_spans(plan)
    for eight, a, b in spans:
        slots = [s for s in plan.slots_for(dancer) if s.start_count < b and s.end_count > a]
        samples = np.linspace(a, b - 1e-6, max(2, (b - a) * SAMPLES_PER_COUNT + 1))
        track = np.stack([plan.positions(float(c)) for c in samples])  # (M, N, 2)
        own = track[:, dancer]
        travel_m = float(np.linalg.norm(np.diff(own, axis=0), axis=1).sum())
        moving = [t for t in plan.transitions if t.start_count < b and t.end_count > a]
        kind = moving[0].kind if moving and travel_m >= 0.05 else ""
        section = plan.music.section_at(a).label if plan.music.sections else ""
        rows.append(
            EightRow(
                eight=eight,
                start_count=a,
                end_count=b,
                section=section,
                moves=tuple(dict.fromkeys(s.move for s in slots)),
                roles=tuple(dict.fromkeys(s.role for s in slots)),
                travel_kind=kind,
                travel_m=travel_m if kind else 0.0,
                passes=_passes(track, dancer) if kind else (),
                start=(float(own[0, 0]), float(own[0, 1])),
                end=(float(own[-1, 0]), float(own[-1, 1])),
                others=tuple((float(x), float(z)) for x, z in track[0]),
            )
        )
    return rows


def dancer_title(plan: Plan, dancer: int) -> str:
    """ "3 Chika" with a name, "3" without."""
    name = plan.names.get(dancer, "")
    return f"{dancer + 1} {_plain(name)}".strip()


def _draw_map(ax: Axes, plan: Plan, row: EightRow, dancer: int, x0: float, y0: float) -> None:
    """The small stage map of a row, its top-left corner at (x0, y0) page inches."""
    w, d = float(plan.stage.width_m), float(plan.stage.depth_m)
    k = MAP_W_IN / w
    h = d * k

    def at(x: float, z: float) -> tuple[float, float]:
        return x0 + (x + w / 2) * k, y0 - h + (d / 2 - z) * k  # downstage (z > 0) at the bottom

    ax.add_patch(Rectangle((x0, y0 - h), MAP_W_IN, h, facecolor="#f4f4f6", edgecolor="#555555", lw=0.6))
    ax.add_line(_line([x0, x0 + MAP_W_IN], [y0 - h - 0.02, y0 - h - 0.02], "#333333", 1.4))
    others = [Circle(at(x, z), 0.035) for j, (x, z) in enumerate(row.others) if j != dancer]
    ax.add_collection(PatchCollection(others, facecolors="#b8b8c0", edgecolors="none"), autolim=False)
    colour = dancer_color(dancer)
    if row.travel_kind:
        (ax0, ay0), (ax1, ay1) = at(*row.start), at(*row.end)
        ax.add_line(_line([ax0, ax1], [ay0, ay1], colour, 1.0, dashed=True))
        ax.add_patch(Circle(at(*row.end), 0.05, facecolor="none", edgecolor=colour, lw=0.8))
    ax.add_patch(Circle(at(*row.start), 0.06, facecolor=colour, edgecolor="#222222", lw=0.6))


def _line(xs: Sequence[float], ys: Sequence[float], colour: str, lw: float, dashed: bool = False) -> Line2D:
    return Line2D(list(xs), list(ys), color=colour, lw=lw, linestyle="--" if dashed else "-")


def _width(ch: str) -> int:
    """Columns a character takes: two for East Asian wide and full-width ones (kana, kanji)."""
    return 2 if unicodedata.east_asian_width(ch) in ("W", "F") else 1


def _fit(s: str, n: int) -> str:
    """``s`` cut to ``n`` columns (a Japanese character counts two), with an ellipsis when cut."""
    if sum(map(_width, s)) <= n:
        return s
    out, used = [], 1  # the ellipsis takes one
    for ch in s:
        used += _width(ch)
        if used > n:
            break
        out.append(ch)
    return "".join(out) + "…"


def _row_texts(plan: Plan, row: EightRow, lang: str) -> dict[str, str]:
    music = plan.music
    times = f"{_clock(music.count_to_s(row.start_count))}"
    eight = f"{row.eight}\n{section_name(row.section, lang)}\n{times}"
    moves = "\n".join(_plain(_fit(move_label(m, lang), MOVE_CHARS)) for m in row.moves[:3])
    roles = "\n".join(role_name(r, lang) for r in row.roles[:3])
    if row.travel_kind:
        travel = f"{_plain(travel_name(row.travel_kind, lang))}\n{row.travel_m:.1f} m"
    else:
        travel = text("stand", lang)
    passes = "\n".join(dancer_title(plan, j) for j in row.passes[:4])
    return {"eight": eight, "move": moves, "role": roles, "travel": travel, "pass": passes}


def _page(plan: Plan, dancer: int, rows: list[EightRow], page: int, pages: int, lang: str) -> Figure:
    fig = Figure(figsize=A4_IN)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, A4_IN[0])
    ax.set_ylim(0, A4_IN[1])
    ax.set_axis_off()
    title = _plain(plan.music.title or Path(plan.music.source or "song").stem)
    colour = dancer_color(dancer)
    ax.add_patch(Circle((0.62, 11.2), 0.17, facecolor=colour, edgecolor="#222222", lw=0.8))
    head = f"{text('dancer', lang)} {dancer_title(plan, dancer)} — {text('count_sheet', lang)}"
    ax.text(0.9, 11.2, head, fontsize=15, fontweight="bold", va="center")
    ax.text(
        0.9, 10.95, f"{title} · {text('page', lang)} {page}/{pages}", fontsize=9, color="#555555", va="center"
    )
    heads = {"eight": "col_eight", "where": "col_where", "move": "col_move", "role": "col_role"}
    heads |= {"travel": "col_travel", "pass": "col_pass"}
    for col, key in heads.items():
        ax.text(
            COLUMNS_IN[col], ROW_TOP_IN + 0.12, text(key, lang), fontsize=9, fontweight="bold", va="bottom"
        )
    lines = []
    for i, row in enumerate(rows):
        top = ROW_TOP_IN - i * ROW_H_IN
        lines.append([(0.4, top + 0.05), (A4_IN[0] - 0.4, top + 0.05)])
        _draw_map(ax, plan, row, dancer, COLUMNS_IN["where"], top - 0.02)
        for col, value in _row_texts(plan, row, lang).items():
            size = 7 if col == "move" else 8
            ax.text(COLUMNS_IN[col], top - 0.04, value, fontsize=size, va="top", linespacing=1.25)
    ax.add_collection(LineCollection(lines, colors="#cccccc", linewidths=0.5), autolim=False)
    return fig


def write_count_sheets(plan: Plan, folder: str | Path, lang: str = "en") -> list[Path]:
    """Write ``dancers/NN_counts.pdf`` for every dancer and ``counts.pdf``; returns their paths."""
    folder = Path(folder)
    if not plan.music.eights:
        raise InputError("the song has no eights to write count sheets for")
    use_sheet_fonts()
    title = _plain(plan.music.title or Path(plan.music.source or "song").stem)
    meta = {"Creator": "gunbu", "CreationDate": None, "Producer": None}
    paths = []
    try:
        (folder / "dancers").mkdir(exist_ok=True)
        with PdfPages(folder / "counts.pdf", metadata={"Title": f"{title} — counts", **meta}) as combined:
            for dancer in range(plan.n_dancers):
                rows = dancer_rows(plan, dancer)
                chunks = [rows[i : i + ROWS_PER_PAGE] for i in range(0, len(rows), ROWS_PER_PAGE)]
                path = folder / "dancers" / f"{dancer + 1:02d}_counts.pdf"
                own_meta = {"Title": f"{title} — {dancer_title(plan, dancer)}", **meta}
                with PdfPages(path, metadata=own_meta) as own:
                    for p, chunk in enumerate(chunks):
                        fig = _page(plan, dancer, chunk, p + 1, len(chunks), lang)
                        own.savefig(fig)
                        combined.savefig(fig)
                paths.append(path)
    except OSError as e:
        raise InputError(f"cannot write the count sheets ({e.strerror}: {e.filename})") from None
    return [*paths, folder / "counts.pdf"]
