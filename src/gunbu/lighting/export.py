"""The cue list for a real lighting desk: a CSV with DMX values per cue.

Fixture model (stated in docs/LIGHTING.md): a moving head whose first eight channels are 1 pan coarse,
2 pan fine, 3 tilt coarse, 4 tilt fine, 5 dimmer, 6 red, 7 green, 8 blue — with 540° of pan and 270°
of tilt, centred at pan = tilt = 0 (DMX 32768 = straight down, pointing at the spot's home) — and
three more left at 0 (colour macro off, shutter open, no auto program): the 11-channel mode of the
"Flash-Butrym LED Moving Head Mini Beam" definition that ships with QLC+, which ``lights.qxw``
patches (:mod:`gunbu.lighting.qxw`).  Spot k (1..10) patched on universe 1 at address 1 + 11 (k − 1).
One row per spot per cue, in time order.
"""

from __future__ import annotations

import csv
from pathlib import Path

from gunbu.errors import InputError
from gunbu.lighting.cues import LightCue, LightTrack, hex_to_rgb

PAN_RANGE_DEG = 540.0
TILT_RANGE_DEG = 270.0
CHANNELS = 11  # the fixture's footprint: the eight channels below and three left at 0
FILENAME = "lights.csv"
COLUMNS = (
    "cue",
    "t_s",
    "spot",
    "universe",
    "address",
    "effect",
    "pan_deg",
    "tilt_deg",
    "pan_coarse",
    "pan_fine",
    "tilt_coarse",
    "tilt_fine",
    "dimmer",
    "red",
    "green",
    "blue",
)


def to_16bit(angle_deg: float, range_deg: float) -> int:
    """An angle in [−range/2, range/2] as a 16-bit DMX value (coarse × 256 + fine)."""
    frac = (float(angle_deg) + range_deg / 2) / range_deg
    return int(round(min(max(frac, 0.0), 1.0) * 65535))


def from_16bit(value: int, range_deg: float) -> float:
    return value / 65535 * range_deg - range_deg / 2


def address_of(spot: int) -> int:
    """The 1-based DMX start address of spot ``spot`` (1..10) on universe 1."""
    return 1 + CHANNELS * (int(spot) - 1)


def dmx_values(cue: LightCue) -> tuple[int, int, int, int, int, int, int, int]:
    """A cue's first eight channels: pan coarse/fine, tilt coarse/fine, dimmer, red, green, blue."""
    pan = to_16bit(cue.pan_deg, PAN_RANGE_DEG)
    tilt = to_16bit(cue.tilt_deg, TILT_RANGE_DEG)
    r, g, b = hex_to_rgb(cue.color)
    return (pan >> 8, pan & 0xFF, tilt >> 8, tilt & 0xFF, int(round(255 * cue.intensity)), r, g, b)


def export_cues(tracks: list[LightTrack], out_dir: str | Path) -> Path:
    """Write ``lights.csv`` into ``out_dir`` (or to ``out_dir`` itself when it ends in .csv)."""
    out = Path(out_dir)
    path = out if out.suffix.lower() == ".csv" else out / FILENAME
    if not path.parent.is_dir():
        raise InputError(f"{path.parent}: no such folder for the cue list")
    rows = []
    for tr in tracks:
        for c in tr.cues:
            rows.append(
                (
                    round(c.t_s, 4),
                    int(tr.id),
                    1,
                    address_of(tr.id),
                    c.effect,
                    round(c.pan_deg, 2),
                    round(c.tilt_deg, 2),
                    *dmx_values(c),
                )
            )
    rows.sort(key=lambda r: (r[0], r[1]))
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        for i, row in enumerate(rows, start=1):
            w.writerow((i, *row))
    return path
