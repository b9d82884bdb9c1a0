"""lights.qxw: QLC+ itself opens the workspace headless and plays it, and the workspace's step values
reproduce lights.csv at the cue times."""

from __future__ import annotations

import csv
import os
import shutil
import socket
import subprocess
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from lighting_helpers import make_energy, make_plan

from gunbu.errors import InputError
from gunbu.lighting import design_lights, export_cues
from gunbu.lighting.export import address_of, dmx_values
from gunbu.lighting.qxw import export_qxw, qlc_fixture

NS = {"q": "http://www.qlcplus.org/Workspace"}
DURATION_S = 32.0


@pytest.fixture(scope="module")
def tracks():  # noqa: ANN201
    return design_lights(make_plan(), make_energy(), seed=1)


@pytest.fixture(scope="module")
def folder(tmp_path_factory, tracks) -> Path:  # noqa: ANN001
    out = tmp_path_factory.mktemp("qxw")
    export_cues(tracks, out)
    export_qxw(tracks, out, DURATION_S)
    return out


def _timelines(path: Path) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Per fixture: the times (ms) at which its Sequence's steps arrive and their channel values,
    read from the XML as QLC+ plays it (steps one after another from the track's start time)."""
    root = ET.parse(path).getroot()
    engine = root.find("q:Engine", NS)
    functions = {int(f.get("ID")): f for f in engine.findall("q:Function", NS)}
    show = next(f for f in functions.values() if f.get("Type") == "Show")
    out = {}
    for track in show.findall("q:Track", NS):
        sf = track.find("q:ShowFunction", NS)
        seq = functions[int(sf.get("ID"))]
        assert seq.get("Type") == "Sequence" and int(seq.get("BoundScene")) == int(track.get("SceneID"))
        t = int(sf.get("StartTime"))
        times, values, fixture = [], [], None
        for step in seq.findall("q:Step", NS):
            t += int(step.get("FadeIn"))
            vals = np.zeros(int(step.get("Values")), dtype=int)
            if step.text:
                fx, pairs = step.text.split(":")
                fixture = int(fx)
                nums = [int(x) for x in pairs.split(",")]
                vals[nums[0::2]] = nums[1::2]
            times.append(t)
            values.append(vals)
            t += int(step.get("Hold"))
        out[fixture] = (np.array(times), np.array(values))
    return out


def _value_at(timeline: tuple[np.ndarray, np.ndarray], t_ms: float) -> np.ndarray:
    """A channel's value at ``t_ms``: linear fades between the steps, as QLC+ fades."""
    times, values = timeline
    return np.array([np.interp(t_ms, times, values[:, ch]) for ch in range(values.shape[1])])


def test_the_workspace_patches_ten_shipped_moving_heads_as_lights_csv_says(folder: Path) -> None:
    root = ET.parse(folder / "lights.qxw").getroot()
    fixtures = root.findall("q:Engine/q:Fixture", NS)
    assert len(fixtures) == 10
    fx = qlc_fixture()
    definition = (
        Path("/usr/share/qlcplus/fixtures")
        / fx.manufacturer
        / ("Flash-Butrym-LED-Moving-Head-Mini-Beam-18x3W-RGB-CREE.qxf")
    )
    if definition.exists():  # the definition ships with QLC+: same model, mode and footprint
        d = ET.parse(definition).getroot()
        dns = {"d": "http://www.qlcplus.org/FixtureDefinition"}
        assert d.findtext("d:Model", namespaces=dns) == fx.model
        mode = next(m for m in d.findall("d:Mode", dns) if m.get("Name") == fx.mode)
        names = [c.text for c in mode.findall("d:Channel", dns)]
        assert names[:8] == ["Pan", "Pan fine", "Tilt", "Tilt fine", "Dimmer", "Red", "Green", "Blue"]
        assert len(names) == fx.channels
    with (folder / "lights.csv").open(newline="") as fh:
        csv_address = {int(r["spot"]): int(r["address"]) for r in csv.DictReader(fh)}
    for f in fixtures:
        spot = int(f.findtext("q:Name", namespaces=NS).split()[-1])
        assert f.findtext("q:Universe", namespaces=NS) == "0"
        assert int(f.findtext("q:Address", namespaces=NS)) + 1 == csv_address[spot] == address_of(spot)
        assert f.findtext("q:Mode", namespaces=NS) == fx.mode


def test_the_workspace_values_at_20_cue_times_match_lights_csv(folder: Path) -> None:
    timelines = _timelines(folder / "lights.qxw")
    with (folder / "lights.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    # the last row of each (spot, ms); a snap's hold cue less than a tick (20 ms) before its change
    # moves a tick early in the workspace, so it is not one of the samples
    last = {(int(r["spot"]), round(float(r["t_s"]) * 1000)): r for r in rows}
    keys = sorted(last, key=lambda k: (k[0], k[1]))
    exact = [
        k for k, nxt in zip(keys, keys[1:] + [(0, 0)], strict=True) if nxt[0] != k[0] or nxt[1] - k[1] >= 20
    ]
    picks = np.linspace(0, len(exact) - 1, 20).astype(int)
    channels = ("pan_coarse", "pan_fine", "tilt_coarse", "tilt_fine", "dimmer", "red", "green", "blue")
    for key in np.array(exact)[picks]:
        spot, t_ms = int(key[0]), int(key[1])
        want = [int(last[(spot, t_ms)][c]) for c in channels]
        got = _value_at(timelines[spot - 1], t_ms)
        assert list(got[:8]) == want, f"spot {spot} at {t_ms} ms"
        assert not got[8:].any()  # colour macro off, shutter open, no auto program


def test_each_track_lasts_the_song_and_holds_its_first_cue_from_zero(folder: Path, tracks) -> None:  # noqa: ANN001
    timelines = _timelines(folder / "lights.qxw")
    for tr in tracks:
        times, values = timelines[int(tr.id) - 1]
        assert list(values[0][:8]) == list(dmx_values(sorted(tr.cues, key=lambda c: c.t_s)[0]))
        assert np.all(np.diff(times) > 0)
    root = ET.parse(folder / "lights.qxw").getroot()
    for sf in root.iter("{http://www.qlcplus.org/Workspace}ShowFunction"):
        assert int(sf.get("Duration")) == int(DURATION_S * 1000)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def qlcplus(folder: Path, tmp_path_factory):  # noqa: ANN001, ANN201
    """QLC+ running headless (Qt offscreen) on the workspace, with its web API on a free port."""
    exe = shutil.which("qlcplus")
    if exe is None:
        pytest.skip("QLC+ is not installed; run 'scripts/sysdeps.sh test' (Debian package qlcplus)")
    websocket = pytest.importorskip(
        "websocket", reason="talks to QLC+'s web API (websocket-client, dev extra)"
    )
    home = tmp_path_factory.mktemp("qlchome")
    runtime = home / "run"
    runtime.mkdir(mode=0o700)
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen", HOME=str(home), XDG_RUNTIME_DIR=str(runtime))
    port = _free_port()
    log = (home / "qlcplus.log").open("w")
    cmd = [
        exe,
        "--nowm",
        "--nogui",
        "--debug",
        "0",
        "--open",
        str(folder / "lights.qxw"),
        "-w",
        "-wp",
        str(port),
    ]
    proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT)
    try:
        ws = None
        deadline = time.monotonic() + 60
        while ws is None and time.monotonic() < deadline and proc.poll() is None:
            try:
                ws = websocket.create_connection(f"ws://127.0.0.1:{port}/qlcplusWS", timeout=10)
            except OSError:
                time.sleep(0.5)
        if ws is None:
            pytest.fail(f"QLC+ did not open its web API (exit {proc.poll()}); see {home / 'qlcplus.log'}")

        def api(*args: str, reply: bool = True) -> list[str]:
            ws.send("|".join(("QLC+API", *args)))
            if not reply:  # setFunctionStatus answers nothing
                return []
            return ws.recv().split("|")[2:]

        yield api, home / "qlcplus.log"
        ws.close()
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
        log.close()


def test_qlcplus_opens_the_workspace_without_an_error(qlcplus) -> None:  # noqa: ANN001
    api, log = qlcplus
    listing = api("getFunctionsList")
    names = dict(zip(listing[0::2], listing[1::2], strict=True))
    assert len(names) == 21  # ten bound scenes, ten sequences, one show
    assert sorted(n for n in names.values() if n.endswith(" cues")) == sorted(
        f"Spot {k} cues" for k in range(1, 11)
    )
    show_id = next(i for i, n in names.items() if n == "Gunbu show")
    assert api("getFunctionType", show_id) == ["Show"]
    text = log.read_text(errors="replace")
    for complaint in ("Unknown", "not found", "Invalid", "Unable to load", "doesn't have"):
        assert complaint not in text, [line for line in text.splitlines() if complaint in line]
    assert "Loading fixture definition now" in text


def test_qlcplus_plays_the_first_cues_on_the_spots_addresses(qlcplus, tracks) -> None:  # noqa: ANN001
    api, _ = qlcplus
    listing = api("getFunctionsList")
    show_id = next(i for i, n in zip(listing[0::2], listing[1::2], strict=True) if n == "Gunbu show")
    started = time.monotonic()
    api("setFunctionStatus", show_id, "1", reply=False)
    time.sleep(0.6)
    reply = api("getChannelsValues", "1", "1", str(11 * 10))
    elapsed = time.monotonic() - started
    api("setFunctionStatus", show_id, "0", reply=False)
    dmx = np.array([int(v) for v in reply[1::3]])
    for tr in tracks:
        # the spot's dimmer and colour at some moment of the first second played (QLC+ ran them)
        a = address_of(tr.id) - 1
        window = np.linspace(0.0, elapsed + 0.3, 60)
        state = tr.state_at(window)
        want_dim = np.round(255 * state["intensity"])
        assert want_dim.min() - 2 <= dmx[a + 4] <= want_dim.max() + 2, f"spot {tr.id} dimmer {dmx[a + 4]}"
        for i, ch in enumerate((5, 6, 7)):
            lo, hi = state["rgb"][:, i].min(), state["rgb"][:, i].max()
            assert lo - 2 <= dmx[a + ch] <= hi + 2, f"spot {tr.id} channel {ch + 1}: QLC+ {dmx[a : a + 11]}"


def test_a_missing_folder_is_one_error(tmp_path: Path, tracks) -> None:  # noqa: ANN001
    with pytest.raises(InputError, match="no such folder"):
        export_qxw(tracks, tmp_path / "nowhere" / "lights.qxw", DURATION_S)


def test_the_same_cues_give_the_same_workspace_bytes(tmp_path: Path, tracks) -> None:  # noqa: ANN001
    a = export_qxw(tracks, tmp_path / "a.qxw", DURATION_S).read_bytes()
    b = export_qxw(tracks, tmp_path / "b.qxw", DURATION_S).read_bytes()
    assert a == b
