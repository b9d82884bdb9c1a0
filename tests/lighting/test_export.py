"""The CSV cue list with DMX values, checked by parsing it back."""

from __future__ import annotations

import csv

import pytest
from lighting_helpers import make_energy, make_plan

from gunbu.errors import InputError
from gunbu.lighting import design_lights, export_cues
from gunbu.lighting.export import COLUMNS, PAN_RANGE_DEG, TILT_RANGE_DEG, from_16bit


@pytest.fixture(scope="module")
def tracks():  # noqa: ANN201
    return design_lights(make_plan(), make_energy(), seed=1)


def test_cue_list_parses_back_to_the_cues(tmp_path, tracks) -> None:  # noqa: ANN001
    path = export_cues(tracks, tmp_path)
    assert path.name == "lights.csv"
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert tuple(rows[0].keys()) == COLUMNS
    assert len(rows) == sum(len(t.cues) for t in tracks)
    assert [int(r["cue"]) for r in rows] == list(range(1, len(rows) + 1))
    times = [float(r["t_s"]) for r in rows]
    assert times == sorted(times)
    by_spot = {t.id: t for t in tracks}
    seen: dict[int, int] = {}
    for r in rows:
        spot = int(r["spot"])
        cue = by_spot[spot].cues[seen.get(spot, 0)]
        seen[spot] = seen.get(spot, 0) + 1
        assert int(r["address"]) == 1 + 11 * (spot - 1) and int(r["universe"]) == 1
        for ch in ("pan_coarse", "pan_fine", "tilt_coarse", "tilt_fine", "dimmer", "red", "green", "blue"):
            assert 0 <= int(r[ch]) <= 255
        pan = from_16bit(int(r["pan_coarse"]) * 256 + int(r["pan_fine"]), PAN_RANGE_DEG)
        tilt = from_16bit(int(r["tilt_coarse"]) * 256 + int(r["tilt_fine"]), TILT_RANGE_DEG)
        assert pan == pytest.approx(cue.pan_deg, abs=PAN_RANGE_DEG / 65535)
        assert tilt == pytest.approx(cue.tilt_deg, abs=TILT_RANGE_DEG / 65535)
        assert int(r["dimmer"]) == round(255 * cue.intensity)
        assert f"#{int(r['red']):02x}{int(r['green']):02x}{int(r['blue']):02x}" == cue.color
        assert r["effect"] == cue.effect


def test_cue_list_into_a_missing_folder_is_refused(tmp_path, tracks) -> None:  # noqa: ANN001
    with pytest.raises(InputError, match="no such folder"):
        export_cues(tracks, tmp_path / "nope" / "lights.csv")
