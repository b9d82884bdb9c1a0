"""--names: the dancers' names in show.json (and on the viewer's tags), only when given."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from gunbu.errors import InputError
from gunbu.pipeline import ShowOptions, generate_demo


def test_names_go_to_show_json_in_dancer_order_and_are_left_out_without_them(tmp_path: Path) -> None:
    opts = dict(dancers=3, render_audio=False)
    named = generate_demo("paper1", tmp_path / "a", ShowOptions(**opts, names=("Aki", "Ren")))
    dancers = json.loads((named / "show.json").read_text())["dancers"]
    assert [d.get("name") for d in dancers] == ["Aki", "Ren", None]
    plain = generate_demo("paper1", tmp_path / "b", ShowOptions(**opts))
    assert all("name" not in d for d in json.loads((plain / "show.json").read_text())["dancers"])


@pytest.mark.parametrize("names", [("A", "B", "C", "D"), ("",), ("x" * 25,)])
def test_more_names_than_dancers_or_empty_or_long_names_are_refused(names, tmp_path: Path) -> None:
    with pytest.raises(InputError, match="--names"):
        generate_demo("paper1", tmp_path / "c", ShowOptions(dancers=3, names=names))
    assert not (tmp_path / "c").exists()
