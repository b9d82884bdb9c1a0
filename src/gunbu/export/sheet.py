"""formations.pdf / formations.png: the formation sheet a dance teacher prints for rehearsal.

One page per formation, in order: the stage seen from above with the audience at the bottom (as the
choreographer sits), each dancer a numbered disc in its colour with a wedge for the way they face
(the audience, in a held formation) and their name beside it, arrows along the transition paths to
where everybody goes next (dashed discs at the destinations), the floor numbers along the front edge
(0 at the centre, 2 4 6 8 out to each side: the spike marks studios tape down), a 1 m grid labelled
in metres from the centre, and the section, the counts, the eights and the time the formation is
held. Pages are A5 landscape, two to an A4 sheet (or one, enlarged). Words in English or Japanese. ``formations.png`` is the overview: every panel, small,
on one image.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import rc_context
from matplotlib.axes import Axes
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.collections import LineCollection, PatchCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, FancyArrowPatch, Polygon, Rectangle
from matplotlib.ticker import NullLocator

from gunbu.choreo.model import Plan, TransitionSpan
from gunbu.errors import InputError
from gunbu.export.palette import dancer_color, text_color_on
from gunbu.export.sheet_text import section_name, text
from gunbu.fonts import SHEET_FAMILY, fallback_where_needed, quiet_font_warnings
from gunbu.move_labels import move_label
from gunbu.music.model import MusicAnalysis
from gunbu.stage.model import pattern_name

PAGE_IN = (8.27, 5.83)  # A5 landscape: two to an A4 sheet when printed
PATH_SAMPLES = 16
STAY_M = 0.05  # dancers who move less than this get no arrow
PNG_COLUMNS = 4
PNG_PANEL_IN = (4.0, 3.1)
PNG_DPI = 80


def _plain(text: str) -> str:
    """Song text shown as written: matplotlib would read ``$…$`` as mathematics."""
    return str(text).replace("$", r"\$")


def _clock(t_s: float) -> str:
    m, s = divmod(max(t_s, 0.0), 60.0)
    return f"{int(m)}:{s:04.1f}"


def eights_in(music: MusicAnalysis, start_count: int, end_count: int) -> list[int]:
    """1-based numbers of the eights that start inside [start_count, end_count)."""
    return [i + 1 for i, e in enumerate(music.eights) if start_count <= e.start_count < end_count]


def eight_and_count(music: MusicAnalysis, count: int) -> tuple[int, int]:
    """(eight number from 1, count in the eight 1–8) of a song count; eight 0 is the pickup before eight 1."""
    starts = [e.start_count for e in music.eights]
    i = int(np.searchsorted(starts, count, side="right")) - 1
    if i < 0:
        first = starts[0] if starts else 0
        return 0, 8 - (first - count - 1) % 8
    return i + 1, (count - starts[i]) % 8 + 1


def _ranges(numbers: list[int]) -> str:
    if not numbers:
        return "–"
    return f"{numbers[0]}" if len(numbers) == 1 else f"{numbers[0]}–{numbers[-1]}"


def next_transition(plan: Plan, index: int) -> TransitionSpan | None:
    """The transition that leaves formation ``index`` (it may start inside the span or right after it)."""
    span = plan.formations[index]
    nxt = plan.formations[index + 1].start_count if index + 1 < len(plan.formations) else np.inf
    for t in sorted(plan.transitions, key=lambda t: t.start_count):
        if span.start_count <= t.start_count < nxt or (t.start_count < span.end_count <= t.end_count):
            if t.end_count > span.start_count:
                return t
    return None


def plain_formation_name(name: str, shape: str) -> str:
    """The formation as a teacher says it: the pattern's name without the planner's variant suffixes,
    in words (``two_lines`` → ``two lines``); the shape when the name says no more than it."""
    base = pattern_name(name).replace("_", " ").strip()
    return shape if not base or base.lower() == shape.lower() else f"{base} ({shape})"


def panel_caption(plan: Plan, index: int, lang: str = "en") -> tuple[str, str]:
    """Title (formation number, section, plain name) and the counts / eights / time line of a panel."""
    span = plan.formations[index]
    music = plan.music
    section = section_name(music.section_at(span.start_count).label, lang) if music.sections else ""
    name = plain_formation_name(span.formation.name, span.formation.shape)
    title = f"{text('formation', lang)} {index + 1}/{len(plan.formations)} · {section} · {name}"
    counts = f"{text('counts', lang)} {span.start_count}–{span.end_count - 1}"
    first = eight_and_count(music, span.start_count)
    last = eight_and_count(music, span.end_count - 1)
    e, c = text("eight", lang), text("count", lang)
    eights = f"{e} {first[0]} {c} {first[1]} → {e} {last[0]} {c} {last[1]}"
    times = f"{_clock(music.count_to_s(span.start_count))}–{_clock(music.count_to_s(span.end_count))}"
    return _plain(title), f"{counts} · {eights} · {times}"


def draw_panel(ax: Axes, plan: Plan, index: int, small: bool = False, lang: str = "en") -> None:
    """Draw formation ``index`` of ``plan`` into ``ax`` (stage metres, audience at the bottom).

    Artists go in as collections with fixed limits: a long song has a dozen pages of them.
    """
    w, d = float(plan.stage.width_m), float(plan.stage.depth_m)
    _draw_stage(ax, w, d, 6 if small else 9, lang, small)
    _draw_formation(ax, plan, index, small, lang)


def _draw_formation(ax: Axes, plan: Plan, index: int, small: bool = False, lang: str = "en") -> None:
    """What differs between the panels of a plan: the dancers, their paths and the captions."""
    stage = plan.stage
    span = plan.formations[index]
    w, d = float(stage.width_m), float(stage.depth_m)
    r = max(float(stage.body_radius_m), 0.22)
    fs = 6 if small else 9
    pos = np.asarray(span.formation.positions, dtype=float)
    colors = [dancer_color(k) for k in range(pos.shape[0])]
    trans = next_transition(plan, index)
    if trans is not None:
        _draw_paths(ax, trans, pos, colors, r, small)
    _draw_dancers(ax, pos, colors, r, fs, small, {} if small else plan.names)
    title, line = panel_caption(plan, index, lang)
    ax.set_title(f"{title}\n{line}", fontsize=fs + (1 if small else 3), loc="left")
    if trans is not None and not small:
        move = _plain(move_label(trans.travel_move, lang))
        counts = f"{text('counts', lang)} {trans.start_count}–{trans.end_count - 1}"
        ax.text(
            w / 2 + 0.35,
            -d / 2 - 1.3,
            f"{text('next', lang)}: {move}, {counts} ({text('arrows', lang)})",
            ha="right",
            va="center",
            fontsize=fs - 1,
            color="#444444",
        )


FLOOR_NUMBERS = (2, 4, 6, 8)  # each side of 0; 8 at the edge of the stage


def floor_marks(width_m: float) -> list[tuple[float, str]]:
    """(x, label) of the floor numbers along the front edge: 0 at the centre, 2 4 6 8 to each side,
    evenly spaced so that 8 is at the stage's side (a 10 m stage has a mark every 1.25 m)."""
    step = width_m / 2 / len(FLOOR_NUMBERS)
    marks = [(0.0, "0")]
    for i, n in enumerate(FLOOR_NUMBERS, start=1):
        marks += [(-i * step, str(n)), (i * step, str(n))]
    return sorted(marks)


def _draw_stage(ax: Axes, w: float, d: float, fs: int, lang: str = "en", small: bool = False) -> None:
    """The floor with its labelled metre grid, the floor numbers, the audience's side and the sides."""
    ax.set_aspect("equal")
    ax.set_xlim(-w / 2 - 0.7, w / 2 + 0.4)
    ax.set_ylim(-d / 2 - 1.5, d / 2 + 0.85)  # y on the page = −z on stage: downstage at the bottom
    ax.set_autoscale_on(False)
    ax.set_axis_off()
    # No tick is ever shown; without locators matplotlib still builds a dozen Tick artists per axis
    # to place the title, the largest share of the sheet's time.
    ax.xaxis.set_major_locator(NullLocator())
    ax.yaxis.set_major_locator(NullLocator())
    ax.add_patch(Rectangle((-w / 2, -d / 2), w, d, facecolor="#f4f4f6", edgecolor="#333333", lw=1.2))
    xs = np.arange(-np.floor(w / 2), np.floor(w / 2) + 1)
    zs = np.arange(-np.floor(d / 2), np.floor(d / 2) + 1)
    grid = [[(x, -d / 2), (x, d / 2)] for x in xs] + [[(-w / 2, z), (w / 2, z)] for z in zs]
    shades = ["#b0b0ba" if v == 0 else "#d9d9df" for v in (*xs, *zs)]  # metre grid, centre lines darker
    ax.add_collection(LineCollection(grid, colors=shades, linewidths=0.5, zorder=1.5), autolim=False)
    grey: dict[str, Any] = {"ha": "center", "va": "center", "fontsize": fs - 2, "color": "#888888"}
    if not small:
        for x in xs:  # metres from the centre along the back edge, and downstage (+) along the side
            ax.text(x, d / 2 + 0.2, f"{x:+.0f}" if x else "0", **grey)
        for z in zs[1:]:  # the back edge's row is the x labels'
            ax.text(-w / 2 - 0.3, -z, f"{z:+.0f}" if z else "0", **grey)
        ax.text(-w / 2 - 0.3, d / 2 + 0.2, "m", **grey)
    marks = floor_marks(w)
    spikes = [[(x, -d / 2 - 0.02), (x, -d / 2 + 0.18)] for x, _ in marks]
    ax.add_collection(LineCollection(spikes, colors="#c0392b", linewidths=2.0, zorder=2), autolim=False)
    for x, label in marks:
        ax.text(
            x, -d / 2 - 0.3, label, ha="center", va="center", fontsize=fs, fontweight="bold", color="#c0392b"
        )
    ax.text(
        0,
        -d / 2 - 0.98,
        text("audience", lang),
        ha="center",
        va="center",
        fontsize=fs + 2,
        fontweight="bold",
        color="#333333",
    )
    ax.add_line(Line2D([-w / 2, w / 2], [-d / 2 - 0.62, -d / 2 - 0.62], color="#333333", lw=2.5))
    side: dict[str, Any] = {"va": "center", "fontsize": fs, "color": "#666666"}
    ax.text(-w / 2 + 0.1, d / 2 + 0.6, text("stage_right", lang), ha="left", **side)
    ax.text(w / 2 - 0.1, d / 2 + 0.6, text("stage_left", lang), ha="right", **side)


def _draw_paths(
    ax: Axes, trans: TransitionSpan, pos: np.ndarray, colors: list[str], r: float, small: bool
) -> None:
    """Arrows along the transition paths to dashed discs where the dancers go next."""
    paths = np.asarray(trans.transition.position(np.linspace(0.0, 1.0, PATH_SAMPLES)), dtype=float)
    movers = [k for k in range(pos.shape[0]) if np.linalg.norm(paths[-1, k] - paths[0, k]) >= STAY_M]
    ax.add_collection(
        PatchCollection(
            [Circle((paths[-1, k, 0], -paths[-1, k, 1]), r) for k in movers],
            facecolors="none",
            edgecolors=[colors[k] for k in movers],
            linewidths=1.0,
            linestyles="--",
            zorder=2,
        ),
        autolim=False,
    )
    ax.add_collection(
        LineCollection(
            [np.column_stack([paths[:-1, k, 0], -paths[:-1, k, 1]]) for k in movers],
            colors=[colors[k] for k in movers],
            linewidths=1.3,
            alpha=0.9,
            zorder=2.5,
        ),
        autolim=False,
    )
    for k in movers:
        ax.add_artist(
            FancyArrowPatch(
                (paths[-2, k, 0], -paths[-2, k, 1]),
                (paths[-1, k, 0], -paths[-1, k, 1]),
                arrowstyle="-|>",
                mutation_scale=8 if small else 12,
                color=colors[k],
                lw=1.3,
                zorder=2.5,
                shrinkB=r * 10,
            )
        )


def _draw_dancers(
    ax: Axes,
    pos: np.ndarray,
    colors: list[str],
    r: float,
    fs: int,
    small: bool,
    names: dict[int, str] | None = None,
) -> None:
    """Each dancer a numbered disc in its colour, a wedge on the side they face (the audience: in a
    held formation everyone faces front) and their name beside it."""
    ax.add_collection(
        PatchCollection(
            [Circle((x, -z), r) for x, z in pos],
            facecolors=colors,
            edgecolors="#222222",
            linewidths=0.8,
            zorder=3,
        ),
        autolim=False,
    )
    wedges = [
        Polygon([(x - 0.45 * r, -z - 0.85 * r), (x + 0.45 * r, -z - 0.85 * r), (x, -z - 1.6 * r)])
        for x, z in pos
    ]
    ax.add_collection(
        PatchCollection(wedges, facecolors=colors, edgecolors="#222222", linewidths=0.6, zorder=3),
        autolim=False,
    )
    for k, (x, z) in enumerate(pos):
        ax.text(
            x,
            -z,
            str(k + 1),
            ha="center",
            va="center",
            fontsize=fs + (0 if small else 1),
            zorder=4,
            fontweight="bold",
            color=text_color_on(colors[k]),
        )
        name = (names or {}).get(k)
        if name:
            ax.text(
                x + r * 1.15, -z + r * 0.6, _plain(name), ha="left", va="bottom", fontsize=fs - 1, zorder=4
            )


def _write_pages(pdf: PdfPages, plan: Plan, title: str, lang: str) -> None:
    """One page per formation on one figure: the stage, the same on every page, is drawn once and
    each page's dancers, paths and captions are taken off again after it is saved (building the
    figure, its axes and the stage's labels for every page was a third of the sheet's time)."""
    # Figures without pyplot: no window manager, nothing global to close, any backend.
    fig = Figure(figsize=PAGE_IN)
    ax = fig.add_axes((0.04, 0.03, 0.92, 0.84))
    head = f"{title} — {plan.n_dancers} {text('dancers', lang)}"
    fig.text(0.04, 0.965, head, fontsize=9, color="#555555", va="top")
    _draw_stage(ax, float(plan.stage.width_m), float(plan.stage.depth_m), 9, lang)
    stage = set(ax.get_children())
    for i in range(len(plan.formations)):
        _draw_formation(ax, plan, i, lang=lang)
        fallback_where_needed(fig)
        pdf.savefig(fig)
        for artist in ax.get_children():
            if artist not in stage:
                artist.remove()


def write_formation_sheet(
    plan: Plan, pdf_path: str | Path, png_path: str | Path, lang: str = "en"
) -> tuple[Path, Path]:
    """Write the printable PDF (one page per formation) and the PNG overview of ``plan``."""
    pdf_path, png_path = Path(pdf_path), Path(png_path)
    n = len(plan.formations)
    if n == 0:
        raise InputError("the plan has no formations to draw")
    title = _plain(plan.music.title or Path(plan.music.source or "song").stem)
    quiet_font_warnings()
    try:
        _write_sheet(plan, pdf_path, png_path, title, lang)
    except OSError as e:
        raise InputError(f"cannot write the formation sheet ({e.strerror}: {e.filename})") from None
    return pdf_path, png_path


def _write_sheet(plan: Plan, pdf_path: Path, png_path: Path, title: str, lang: str) -> None:
    # The texts are made with the Latin font alone and given the CJK fallback where they need it, so a
    # Japanese title is drawn, not dropped (issue 17), and the others do not pay for the fallback.
    n = len(plan.formations)
    with rc_context({"font.family": [SHEET_FAMILY]}):
        # Fixed metadata (no creation date) keeps the PDF identical for the same plan.
        with PdfPages(
            pdf_path,
            metadata={
                "Title": f"{title} — formations",
                "Creator": "gunbu",
                "CreationDate": None,
                "Producer": None,
            },
        ) as pdf:
            _write_pages(pdf, plan, title, lang)
        cols = min(PNG_COLUMNS, n)
        rows = int(np.ceil(n / cols))
        fig = Figure(figsize=(PNG_PANEL_IN[0] * cols, PNG_PANEL_IN[1] * rows))
        for i in range(n):  # no axes for the empty cells of the last row (an Axes is costly)
            draw_panel(fig.add_subplot(rows, cols, i + 1), plan, i, small=True, lang=lang)
        fig.suptitle(f"{title} — {n} formations, {plan.n_dancers} dancers", fontsize=12)
        fig.subplots_adjust(
            left=0.01,
            right=0.99,
            bottom=0.01,
            top=1 - 0.8 / (PNG_PANEL_IN[1] * rows),
            wspace=0.04,
            hspace=0.25,
        )
        fallback_where_needed(fig)
        fig.savefig(png_path, dpi=PNG_DPI, metadata={"Software": None})
