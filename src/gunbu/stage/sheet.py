"""The pattern sheet: every formation of the library for N dancers, one panel each.

Panels are drawn as a choreographer reads a floor plan: the audience at the bottom (downstage, +z,
points down the page), stage left of the audience on the left (+x to the right).
"""

from __future__ import annotations

import math
from pathlib import Path

from gunbu.errors import InputError
from gunbu.stage.audience import audience_ready
from gunbu.stage.library import patterns
from gunbu.stage.model import Stage

SUFFIXES = (".png", ".pdf")


def draw_pattern_sheet(n: int, stage: Stage | None, path: str | Path) -> Path:
    """Write the pattern library for ``n`` dancers as a PNG or PDF (by the suffix of ``path``)."""
    import matplotlib  # a second to import: only for 'gunbu formations --sheet'

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Rectangle

    stage = stage or Stage()
    path = Path(path)
    if path.suffix.lower() not in SUFFIXES:
        raise InputError(f"{path}: the sheet must end in .png or .pdf")
    if path.parent and not path.parent.exists():
        raise InputError(f"{path.parent}: no such folder; create it or write the sheet elsewhere")
    # The patterns as the planner offers them: opened into windows, so nobody is hidden from the house.
    forms = audience_ready(patterns(n, stage), stage)
    cols = 4
    rows = math.ceil(len(forms) / cols)
    aspect = stage.depth_m / stage.width_m
    fig, axes = plt.subplots(rows, cols, figsize=(cols * 3.2, rows * (3.2 * aspect + 0.7)), squeeze=False)
    fig.suptitle(
        f"Gunbu formation patterns for {n} dancer{'s' if n != 1 else ''} "
        f"— stage {stage.width_m:g} × {stage.depth_m:g} m, spacing ≥ {stage.min_spacing_m:g} m, "
        "back rows in windows",
        fontsize=11,
    )
    for ax in axes.ravel():
        ax.set_axis_off()
    hw, hd = stage.width_m / 2, stage.depth_m / 2
    label_size = max(4.0, min(8.0, 60.0 / math.sqrt(n + 1)))
    for ax, f in zip(axes.ravel(), forms, strict=False):
        ax.set_axis_on()
        ax.add_patch(
            Rectangle(
                (-hw, -hd),
                stage.width_m,
                stage.depth_m,
                facecolor="#f4f1ea",
                edgecolor="#555555",
                linewidth=1.0,
            )
        )
        ax.plot([-hw, hw], [0, 0], color="#d8d2c4", linewidth=0.6, zorder=1)
        ax.plot([0, 0], [-hd, hd], color="#d8d2c4", linewidth=0.6, zorder=1)
        for k, (x, z) in enumerate(f.positions):
            ax.add_patch(
                Circle(
                    (x, z),
                    stage.body_radius_m,
                    facecolor="#2b6cb0",
                    edgecolor="white",
                    linewidth=0.5,
                    zorder=3,
                )
            )
            ax.text(x, z, str(k + 1), ha="center", va="center", fontsize=label_size, color="white", zorder=4)
        ax.set_xlim(-hw - 0.2, hw + 0.2)
        ax.set_ylim(hd + 0.9, -hd - 0.2)  # +z (downstage) points down the page
        ax.text(0, hd + 0.55, "audience", ha="center", va="center", fontsize=6, color="#777777")
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        fams = ", ".join(sorted(f.families - {f.shape}))
        ax.set_title(f"{f.name}  [{f.shape}]\n{fams}", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path
