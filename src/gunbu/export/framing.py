"""Where a camera stands to frame the whole group: camera.vmd and the section camera of scene.glb.

Gunbu's own rule (the paper has no camera): the camera stands in the audience (+z), square to the
stage, and looks at the middle of the dancers' floor area at ``target_height_m``. It stands far enough
back that the area plus ``margin_m`` each side fits the width of the picture at the front row and
``height_m`` fits its height, never closer than ``min_distance_m``, at ``eye_height_m``. The numbers are
``gunbu/data/export/framing.toml``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
from scipy.ndimage import maximum_filter1d, minimum_filter1d, uniform_filter1d

from gunbu.tables import packaged_table


@dataclass(frozen=True)
class FramingParams:
    fov_deg: float
    aspect: float
    target_height_m: float
    eye_height_m: float
    margin_m: float
    height_m: float
    min_distance_m: float
    smooth_s: float


@cache
def framing_params() -> FramingParams:
    return packaged_table(FramingParams, "export/framing.toml")


@dataclass(frozen=True)
class Framing:
    """Camera placements (K of them): the eye and the point it looks at, metres in stage space."""

    eye: np.ndarray  # (K, 3)
    target: np.ndarray  # (K, 3)


def group_extent(root_pos: np.ndarray, frames: np.ndarray) -> np.ndarray:
    """The dancers' floor area at ``frames``: (K, 4) columns x_min, x_max, z_min, z_max (hips)."""
    at = np.asarray(root_pos, dtype=float)[:, np.asarray(frames, dtype=int)]  # (N, K, 3)
    return np.stack([at[..., 0].min(0), at[..., 0].max(0), at[..., 2].min(0), at[..., 2].max(0)], axis=1)


def frame_extent(extent: np.ndarray, params: FramingParams | None = None) -> Framing:
    """The audience camera that frames each row of ``extent`` (:func:`group_extent`)."""
    p = params or framing_params()
    ext = np.atleast_2d(np.asarray(extent, dtype=float))
    cx = (ext[:, 0] + ext[:, 1]) / 2
    cz = (ext[:, 2] + ext[:, 3]) / 2
    half_depth = (ext[:, 3] - ext[:, 2]) / 2
    tan_v = np.tan(np.radians(p.fov_deg) / 2)
    # the front row is half the depth nearer than the middle: the width must fit there
    fit_width = ((ext[:, 1] - ext[:, 0]) / 2 + p.margin_m) / (tan_v * p.aspect) + half_depth
    fit_height = (p.height_m / 2) / tan_v + half_depth
    distance = np.maximum.reduce([fit_width, fit_height, np.full(len(ext), p.min_distance_m)])
    target = np.column_stack([cx, np.full(len(ext), p.target_height_m), cz])
    eye = np.column_stack([cx, np.full(len(ext), p.eye_height_m), cz + distance])
    return Framing(eye=eye, target=target)


def following_framing(
    root_pos: np.ndarray, fps: float, sample_s: float, params: FramingParams | None = None
) -> tuple[np.ndarray, Framing]:
    """A camera that follows the formation: the framing every ``sample_s`` seconds, smoothed over
    ``smooth_s``. Returns the sample times (s) and the framings."""
    p = params or framing_params()
    n_frames = np.asarray(root_pos).shape[1]
    duration = (n_frames - 1) / fps
    times = np.arange(0.0, duration + 1e-9, sample_s)
    frames = np.minimum(np.round(times * fps).astype(int), n_frames - 1)
    extent = group_extent(root_pos, frames)
    window = max(1, int(round(p.smooth_s / sample_s)))
    # the widest extent over the window, then its mean over the window: smooth, and every term of
    # the mean holds the dancers of the frame in the middle, so the picture always holds them all
    wide = extent.copy()
    for lo in (0, 2):
        wide[:, lo] = minimum_filter1d(extent[:, lo], size=window, mode="nearest")
        wide[:, lo + 1] = maximum_filter1d(extent[:, lo + 1], size=window, mode="nearest")
    smooth = uniform_filter1d(wide, size=window, axis=0, mode="nearest")
    return times, frame_extent(smooth, p)


def section_framing(
    root_pos: np.ndarray,
    fps: float,
    sections_s: list[tuple[float, float]],
    params: FramingParams | None = None,
) -> Framing:
    """One framing per section (``(start_s, end_s)`` each) that holds the group all through it."""
    n_frames = np.asarray(root_pos).shape[1]
    rows = []
    for start, end in sections_s:
        a = min(int(np.floor(start * fps)), n_frames - 1)
        b = min(max(int(np.ceil(end * fps)), a + 1), n_frames)
        ext = group_extent(root_pos, np.arange(a, b))
        rows.append([ext[:, 0].min(), ext[:, 1].max(), ext[:, 2].min(), ext[:, 3].max()])
    return frame_extent(np.array(rows).reshape(-1, 4), params)
