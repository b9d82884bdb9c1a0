"""lights.qxw: the cue list as a QLC+ 4 workspace (the free lighting desk's own file).

The workspace patches the ten spots on universe 1 at the addresses of ``lights.csv`` as a moving-head
definition that ships with QLC+ (``gunbu/data/lighting/qlcplus.toml`` names it), and holds one Show
with one track per spot. A track plays one Sequence (QLC+'s list of steps over one fixture's
channels) from the start of the song; step *i* fades to cue *i*'s DMX values over the time since the
cue before (QLC+ fades linearly, as Gunbu's cues interpolate), so it arrives at the cue's own time:
the cues are kept in absolute milliseconds, not beats (QLC+'s beat-based shows drift). The first
step holds the first cue from 0 s (a track holds its first cue before it, as the viewer does), the
last holds to the end of the song. Cues that fall on the same millisecond (a snap's hold and
change, at most) keep the later one.

The XML follows QLC+ 4.12's own writer (``engine/src/{doc,fixture,scene,sequence,chaserstep,show,
track,showfunction}.cpp``, read for the element and attribute names): a hidden Scene per spot bound
to its Sequence, step values as ``fixture:channel,value,channel,value`` with the zero values left
out (QLC+ fills them from the bound Scene).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from gunbu.errors import InputError
from gunbu.lighting.cues import LightTrack
from gunbu.lighting.export import address_of, dmx_values
from gunbu.tables import packaged_table

FILENAME = "lights.qxw"
# QLC+ runs its functions on a 50 Hz clock: a step shorter than a tick still takes one, and the
# time it overran is not carried into the next step, so every step is made a tick long at least.
TICK_MS = 20
SHOW_NAME = "Gunbu show"


@dataclass(frozen=True)
class QlcFixture:
    manufacturer: str
    model: str
    mode: str
    channels: int
    qlc_version: str


@cache
def qlc_fixture() -> QlcFixture:
    return packaged_table(QlcFixture, "lighting/qlcplus.toml")


@dataclass(frozen=True)
class Step:
    """One Sequence step: fade to ``values`` (the fixture's channels from 0) over ``fade_in_ms``, hold."""

    fade_in_ms: int
    hold_ms: int
    values: tuple[int, ...]


def _spaced(cues: list[tuple[int, tuple[int, ...]]]) -> list[tuple[int, tuple[int, ...]]]:
    """Cues (ms, values), sorted, with every step at least one QLC+ tick long: the hold before a
    snap comes a tick early, or, with no room for that, the later cue wins."""
    kept: list[tuple[int, tuple[int, ...]]] = []
    for t, values in cues:
        if kept and t - kept[-1][0] < TICK_MS:
            if len(kept) >= 2 and t - TICK_MS >= kept[-2][0] + TICK_MS:
                kept[-1] = (t - TICK_MS, kept[-1][1])
            else:
                kept.pop()
        kept.append((t, values))
    return kept


def track_steps(track: LightTrack, duration_s: float, channels: int) -> list[Step]:
    """The steps that reproduce ``track``'s cues from 0 s to ``duration_s`` (see the module docstring)."""
    ordered = sorted(track.cues, key=lambda c: c.t_s)
    cues = _spaced([(int(round(c.t_s * 1000)), dmx_values(c)) for c in ordered])
    if not cues:
        return []
    end_ms = max(int(round(duration_s * 1000)), cues[-1][0])
    steps = []
    for i, (t, values) in enumerate(cues):
        fade = 0 if i == 0 else t - cues[i - 1][0]
        hold = t if i == 0 else 0
        steps.append(Step(fade_in_ms=fade, hold_ms=hold, values=values + (0,) * (channels - len(values))))
    last = steps[-1]  # the last cue holds to the end of the song (the first may be the last)
    steps[-1] = Step(last.fade_in_ms, last.hold_ms + end_ms - cues[-1][0], last.values)
    return steps


def _sub(parent: ET.Element, tag: str, text: str | None = None, **attrs: str) -> ET.Element:
    el = ET.SubElement(parent, tag, attrs)
    if text is not None:
        el.text = text
    return el


def _fixture(engine: ET.Element, fx: QlcFixture, spot: int) -> None:
    el = _sub(engine, "Fixture")
    for tag, text in (
        ("Manufacturer", fx.manufacturer),
        ("Model", fx.model),
        ("Mode", fx.mode),
        ("ID", str(spot - 1)),
        ("Name", f"Spot {spot}"),
        ("Universe", "0"),
        ("Address", str(address_of(spot) - 1)),  # QLC+ counts addresses from 0
        ("Channels", str(fx.channels)),
    ):
        _sub(el, tag, text)


def _sequence(engine: ET.Element, spot: int, scene_id: int, seq_id: int, steps: list[Step]) -> None:
    fixture = spot - 1
    scene = _sub(
        engine, "Function", ID=str(scene_id), Type="Scene", Name=f"Spot {spot} channels", Hidden="True"
    )
    _sub(scene, "Speed", FadeIn="0", FadeOut="0", Duration="0")
    n = len(steps[0].values) if steps else qlc_fixture().channels
    _sub(scene, "FixtureVal", ",".join(f"{ch},0" for ch in range(n)), ID=str(fixture))
    seq = _sub(engine, "Function", ID=str(seq_id), Type="Sequence", Name=f"Spot {spot} cues")
    seq.set("BoundScene", str(scene_id))
    _sub(seq, "Speed", FadeIn="0", FadeOut="0", Duration="0")
    _sub(seq, "Direction", "Forward")
    _sub(seq, "RunOrder", "SingleShot")
    _sub(seq, "SpeedModes", FadeIn="PerStep", FadeOut="PerStep", Duration="PerStep")
    for i, st in enumerate(steps):
        text = ",".join(f"{ch},{v}" for ch, v in enumerate(st.values) if v != 0)
        _sub(
            seq,
            "Step",
            f"{fixture}:{text}" if text else None,
            Number=str(i),
            FadeIn=str(st.fade_in_ms),
            Hold=str(st.hold_ms),
            FadeOut="0",
            Values=str(len(st.values)),
        )


def workspace(tracks: list[LightTrack], duration_s: float) -> ET.Element:
    """The QLC+ workspace of ``tracks`` as an XML element tree."""
    fx = qlc_fixture()
    root = ET.Element(
        "Workspace", {"xmlns": "http://www.qlcplus.org/Workspace", "CurrentWindow": "ShowManager"}
    )
    creator = _sub(root, "Creator")
    _sub(creator, "Name", "Q Light Controller Plus")
    _sub(creator, "Version", fx.qlc_version)
    _sub(creator, "Author", "Gunbu")
    engine = _sub(root, "Engine")
    _sub(_sub(engine, "InputOutputMap"), "Universe", Name="Universe 1", ID="0")
    ordered = sorted(tracks, key=lambda t: int(t.id))
    for tr in ordered:
        _fixture(engine, fx, int(tr.id))
    show = ET.Element("Function", ID=str(2 * len(ordered)), Type="Show", Name=SHOW_NAME)
    _sub(show, "TimeDivision", Type="Time", BPM="120")
    for k, tr in enumerate(ordered):
        spot = int(tr.id)
        steps = track_steps(tr, duration_s, fx.channels)
        _sequence(engine, spot, scene_id=2 * k, seq_id=2 * k + 1, steps=steps)
        total = sum(s.fade_in_ms + s.hold_ms for s in steps)
        track = _sub(show, "Track", ID=str(k), Name=f"Spot {spot}", SceneID=str(2 * k), isMute="0")
        _sub(track, "ShowFunction", ID=str(2 * k + 1), StartTime="0", Duration=str(total))
    engine.append(show)
    return root


def export_qxw(tracks: list[LightTrack], out_dir: str | Path, duration_s: float) -> Path:
    """Write ``lights.qxw`` into ``out_dir`` (or to ``out_dir`` itself when it ends in .qxw)."""
    out = Path(out_dir)
    path = out if out.suffix.lower() == ".qxw" else out / FILENAME
    if not path.parent.is_dir():
        raise InputError(f"{path.parent}: no such folder for the QLC+ workspace")
    tree = workspace(tracks, duration_s)
    ET.indent(tree, space=" ")
    body = ET.tostring(tree, encoding="unicode")
    path.write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE Workspace>\n' + body + "\n", encoding="utf-8"
    )
    return path
