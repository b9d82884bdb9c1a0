"""Light cues and tracks, and how a track is read between cues.

A cue is a keyframe: between two cues colour, intensity, pan and tilt change linearly (the viewer's
``lightStateAt`` does the same; the GLB slerps the beam direction between the cue rotations, which
for the small steps of a follow-spot is the same within millimetres).  A *snap* is written as two
cues a few milliseconds apart: the old state held, then the new one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

SNAP_S = 0.02  # the hold cue before a snap


@dataclass(frozen=True)
class LightCue:
    t_s: float
    color: str  # "#rrggbb"
    intensity: float  # 0..1
    pan_deg: float
    tilt_deg: float
    effect: str


@dataclass
class LightTrack:
    id: int
    position_m: np.ndarray
    beam_angle_deg: float
    cues: list[LightCue] = field(default_factory=list)

    def times(self) -> np.ndarray:
        return np.array([c.t_s for c in self.cues])

    def state_at(self, t_s: float | np.ndarray) -> dict[str, np.ndarray]:
        """Linear interpolation between cues (held before the first and after the last)."""
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        times = self.times()
        rgb = np.array([hex_to_rgb(c.color) for c in self.cues], dtype=float)
        cols = {
            "intensity": np.array([c.intensity for c in self.cues]),
            "pan_deg": np.array([c.pan_deg for c in self.cues]),
            "tilt_deg": np.array([c.tilt_deg for c in self.cues]),
        }
        out = {k: _interp(t, times, v) for k, v in cols.items()}
        out["rgb"] = np.stack([_interp(t, times, rgb[:, i]) for i in range(3)], axis=-1)
        return out


def _interp(t: np.ndarray, times: np.ndarray, values: np.ndarray) -> np.ndarray:
    # np.interp needs increasing x; equal times (a snap written at one instant) take the later value.
    idx = np.searchsorted(times, t, side="right") - 1
    idx = np.clip(idx, 0, len(times) - 1)
    nxt = np.clip(idx + 1, 0, len(times) - 1)
    t0, t1 = times[idx], times[nxt]
    w = np.where(t1 > t0, np.clip((t - t0) / np.maximum(t1 - t0, 1e-12), 0, 1), 0.0)
    return values[idx] * (1 - w) + values[nxt] * w


@lru_cache(maxsize=4096)
def hex_to_rgb(color: str) -> tuple[int, int, int]:
    c = color.lstrip("#")
    return int(c[0:2], 16), int(c[2:4], 16), int(c[4:6], 16)


def rgb_to_hex(rgb: np.ndarray | tuple[float, float, float]) -> str:
    # Python's min/max, not np.clip: this runs for every cue (issue 16), and gives the same numbers.
    r, g, b = (int(round(min(max(float(x), 0.0), 255.0))) for x in rgb)
    return f"#{r:02x}{g:02x}{b:02x}"


# A change the audience sees: these thresholds separate an effect's change from a follow-spot's
# small tracking steps.
VISIBLE_INTENSITY = 0.15
VISIBLE_RGB = 40.0
VISIBLE_AIM_DEG = 10.0


def visible_changes(track: LightTrack) -> np.ndarray:
    """Times (s) of the cues that visibly change the light from the previous cue."""
    out = []
    prev = None
    for c in track.cues:
        if prev is not None:
            d_int = abs(c.intensity - prev.intensity)
            d_rgb = math.sqrt(
                sum((a - b) ** 2 for a, b in zip(hex_to_rgb(c.color), hex_to_rgb(prev.color), strict=True))
            )
            d_aim = max(abs(c.pan_deg - prev.pan_deg), abs(c.tilt_deg - prev.tilt_deg))
            lit = max(c.intensity, prev.intensity) > 0.05
            if d_int >= VISIBLE_INTENSITY or (lit and (d_rgb >= VISIBLE_RGB or d_aim >= VISIBLE_AIM_DEG)):
                out.append(c.t_s)
        prev = c
    return np.array(out)


def change_rate_per_eight(tracks: list[LightTrack], eight_starts_s: np.ndarray, end_s: float) -> np.ndarray:
    """Visible light changes (all spots) in each eight, per second of the eight."""
    edges = np.append(np.asarray(eight_starts_s, dtype=float), end_s)
    counts = np.zeros(len(edges) - 1)
    for tr in tracks:
        t = visible_changes(tr)
        if len(t):
            counts += np.histogram(t, bins=edges)[0]
    return counts / np.maximum(np.diff(edges), 1e-9)
