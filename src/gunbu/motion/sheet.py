"""A contact sheet of the move library: a few stick-figure frames per move, with name and tags."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

from gunbu.errors import InputError  # noqa: E402
from gunbu.fonts import use_sheet_fonts  # noqa: E402
from gunbu.motion.clip import Clip  # noqa: E402
from gunbu.motion.library import (
    Library,  # noqa: E402
    aist_store_dir,  # noqa: E402
)
from gunbu.motion.movestore import read_store  # noqa: E402
from gunbu.motion.skeleton import SKELETON, Skeleton  # noqa: E402
from gunbu.motion.titles import is_captured, move_title  # noqa: E402
from gunbu.motion.travel import travel  # noqa: E402

FRAMES_PER_MOVE = 5
COLUMNS = 3
FRAME_SPACING_M = 1.0
SHEET_TRAVEL_M = 0.8
# A three-quarter view from the audience's front right, so forward reaches and kicks read.
VIEW = Rotation.from_euler("yx", [40.0, 12.0], degrees=True)


def _segments(skeleton: Skeleton) -> list[tuple[int, int]]:
    return [(int(p), j) for j, p in enumerate(skeleton.parents) if p >= 0]


def _color(name: str) -> str:
    if name.startswith("left"):
        return "tab:blue"
    if name.startswith("right"):
        return "tab:red"
    return "0.15"


def _draw_clip(ax: plt.Axes, clip: Clip, skeleton: Skeleton, n_shown: int = FRAMES_PER_MOVE) -> None:
    shown_counts = np.linspace(0.0, clip.counts, n_shown)
    idx = np.clip(
        np.round(shown_counts * (clip.n_frames - 1) / clip.counts).astype(int), 0, clip.n_frames - 1
    )
    pos = skeleton.fk(clip.root_pos[idx], clip.rotations[idx])
    ends = skeleton.end_sites(clip.root_pos[idx], clip.rotations[idx])
    start_xz = clip.root_pos[0, [0, 2]]
    for k in range(len(idx)):
        # Each frame is drawn where the dancer is relative to the move's start, spaced along x.
        to_start = np.array([start_xz[0], 0.0, start_xz[1]])
        shift = np.array([k * FRAME_SPACING_M, 0.0, 0.0])
        p = VIEW.apply(pos[k] - to_start) + shift
        for a, b in _segments(skeleton):
            ax.plot(
                p[[a, b], 0],
                p[[a, b], 1],
                color=_color(skeleton.joint_names[b]),
                lw=1.4,
                solid_capstyle="round",
            )
        for name, e in ends.items():
            j = skeleton.index(name)
            q = VIEW.apply(e[k] - to_start) + shift
            ax.plot([p[j, 0], q[0]], [p[j, 1], q[1]], color=_color(name), lw=1.4)
        head = VIEW.apply(ends["head"][k] - to_start) + shift
        neck = p[skeleton.index("head")]
        centre = (head + neck) / 2
        ax.add_patch(plt.Circle((centre[0], centre[1]), 0.09, fill=False, color="0.15", lw=1.2))
        ax.text(p[0, 0], -0.16, f"{shown_counts[k]:.3g}", ha="center", fontsize=6, color="0.4")
    ax.axhline(0.0, color="0.7", lw=0.6)


def _label(clip: Clip, has_mirror: bool) -> str:
    t = clip.tags
    bits = [t.category, t.focus, f"energy {t.energy:.2f}", f"{clip.counts} counts"]
    if t.genre is not None:
        bits.insert(0, t.genre)
        if t.level != "standing":
            bits.append(f"level {t.level}")
    if t.travels:
        bits.append(f"travel: {t.travel_kind}" + (f" {t.travel_m:.1f} m" if t.travel_m else ""))
    if t.finish:
        bits.append("finish")
    if has_mirror:
        bits.append("+ mirror")
    hits = ", ".join(f"{h:g}" for h in clip.hits)
    if is_captured(clip.name, t):  # an id: the title from its tags first, the id to look it up
        return f"{move_title(clip.name, t, clip.counts, clip.hits)}\n{clip.name} · energy {t.energy:.2f}"
    return f"{clip.name}\n{' · '.join(bits)}\nhits: {hits}"


def draw_clip_strip(clip: Clip, path: str | Path, n_shown: int = 9, skeleton: Skeleton = SKELETON) -> Path:
    """One move, larger and with more frames: for reviewing a move while authoring it."""
    path = Path(path)
    use_sheet_fonts()
    fig, ax = plt.subplots(figsize=(n_shown * 1.6, 3.2))
    ax.set_axis_off()
    _draw_clip(ax, clip, skeleton, n_shown)
    ax.set_title(_label(clip, False), fontsize=9, loc="left")
    ax.set_aspect("equal")
    ax.set_xlim(-0.9, FRAME_SPACING_M * (n_shown - 1) + 0.9)
    ax.set_ylim(-0.25, 2.2)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


# The captured library is drawn a page per genre, with this many moves of each kind on a page.
PAGE_KINDS = (("phrase", 6), ("basic", 4), ("accent", 4), ("half", 2), ("piece", 2))
PNG_PER_GENRE = 2


def _spread(names: list[str], k: int) -> list[str]:
    """``k`` names evenly spread over the sorted list (deterministic)."""
    if len(names) <= k:
        return list(names)
    idx = np.linspace(0, len(names) - 1, k).round().astype(int)
    return [names[i] for i in idx]


def aist_pages(
    library: Library, genre: str | None = None, per_genre: int | None = None
) -> list[tuple[str, list[str]]]:
    """(title, move names) per page: one page per genre, a readable subset of each kind of move."""
    store = read_store(aist_store_dir())
    kinds = {n: str(store.info(n).get("kind", "")) for n in store.names()}
    genres = sorted({library.tags_of(n).genre or "" for n in library.names()} - {""})
    if genre is not None:
        if genre not in genres:
            raise InputError(f"unknown genre {genre!r}; the library has {', '.join(genres)}")
        genres = [genre]
    pages = []
    for g in genres:
        names = [n for n in library.names() if library.tags_of(n).genre == g]
        chosen: list[str] = []
        for kind, k in PAGE_KINDS:
            chosen += _spread([n for n in names if kinds.get(n) == kind], k)
        if per_genre is not None:
            chosen = _spread(chosen, per_genre)
        pages.append((f"AIST++ moves, {g}: {len(chosen)} of {len(names)}", sorted(chosen)))
    return pages


def _draw_page(library: Library, names: list[str], title: str) -> Figure:
    rows = max(1, int(np.ceil(len(names) / COLUMNS)))
    fig, axes = plt.subplots(rows, COLUMNS, figsize=(COLUMNS * 6.0, rows * 2.3), squeeze=False)
    for ax in axes.ravel():
        ax.set_axis_off()
    for ax, name in zip(axes.ravel(), names, strict=False):
        clip = library.get(name)
        label = _label(clip, f"{name}_mirror" in library)
        if clip.tags.travels and clip.tags.genre is None:
            # An authored travel move is on the spot: show it covering ground (METHOD §3.4).
            clip = travel(clip, np.array([SHEET_TRAVEL_M, 0.0]), clip.counts, clip.tempo_bpm, clip.fps)
            label += f" · shown travelling {SHEET_TRAVEL_M:g} m"
        _draw_clip(ax, clip, SKELETON)
        ax.set_title(label, fontsize=7, loc="left")
        ax.set_aspect("equal")
        ax.set_xlim(-0.9, FRAME_SPACING_M * (FRAMES_PER_MOVE - 1) + 0.9 + SHEET_TRAVEL_M)
        ax.set_ylim(-0.25, 2.2)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / (rows * 2.3)))
    return fig


def draw_move_sheet(
    path: str | Path,
    library_dir: str | Path | None = None,
    library: str = "keyframed",
    genre: str | None = None,
) -> Path:
    """Draw a move library into a PNG, PDF or SVG.

    The keyframed library (or a user folder, ``library_dir``) is one page of every move. The AIST++
    library (``library="aist"``) is grouped by genre: a PDF has a page per genre with a readable
    subset of each kind of move (whole eights, basic moves, accents, halves, pieces); a PNG or SVG
    is one page: ``genre``'s page, or two moves of every genre.
    """
    from matplotlib.backends.backend_pdf import PdfPages

    use_sheet_fonts()  # imported moves are named after their files, in any script
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".png", ".pdf", ".svg"):
        raise InputError(f"{path}: the move sheet must be a .png, .pdf or .svg file")
    if library_dir is not None:
        lib = Library.from_dir(library_dir)
    else:
        lib = Library.load(library)
    if library_dir is None and library == "aist":
        pages = aist_pages(lib, genre)
        if suffix != ".pdf" and genre is None:
            picked = [n for _t, names in aist_pages(lib, per_genre=PNG_PER_GENRE) for n in names]
            pages = [
                (
                    f"AIST++ moves: {len(picked)} of {len(lib)} ({PNG_PER_GENRE} per genre; a PDF has a page per genre)",
                    picked,
                )
            ]
    else:
        names = lib.names()
        shown = [n for n in names if not (n.endswith("_mirror") and n[: -len("_mirror")] in lib)]
        pages = [(f"Gunbu move library: {len(shown)} moves ({len(names)} with mirrored variants)", shown)]
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        if suffix == ".pdf":
            with PdfPages(path) as pdf:
                for title, names in pages:
                    fig = _draw_page(lib, names, title)
                    pdf.savefig(fig, dpi=110)
                    plt.close(fig)
        else:
            fig = _draw_page(lib, pages[0][1], pages[0][0])
            try:
                fig.savefig(path, dpi=110)
            finally:
                plt.close(fig)
    except OSError as e:
        raise InputError(f"{path}: cannot write the move sheet ({e.strerror})") from None
    return path
