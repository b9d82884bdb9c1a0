"""The gunbu.show/1 document: canonical, rounded, validated on write and on read."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from gunbu.errors import DataError, InputError
from gunbu.show import dancer_color, dumps_canonical, read_show_json, validate_document, write_show_json


def test_canonical_json_sorts_keys_and_rounds_floats() -> None:
    text = dumps_canonical({"b": 1.234567891, "a": [np.float32(0.1), -0.00001], "c": np.arange(2)})
    assert text == '{"a":[0.1,0.0],"b":1.2346,"c":[0,1]}'


def test_canonical_json_refuses_nan() -> None:
    with pytest.raises(DataError):
        dumps_canonical({"x": float("nan")})


def test_dancer_colours_are_distinct_for_64_dancers() -> None:
    colours = [dancer_color(k) for k in range(64)]
    assert len(set(colours)) == 64
    assert all(len(c) == 7 and c.startswith("#") for c in colours)


def test_validation_rejects_a_document_missing_keys() -> None:
    with pytest.raises(DataError) as exc:
        validate_document({"format": "gunbu.show/1"})
    assert "\n" not in str(exc.value)


def test_write_refuses_invalid_documents(tmp_path: Path) -> None:
    with pytest.raises(DataError):
        write_show_json({"format": "gunbu.show/1", "seed": "x"}, tmp_path / "show.json")


def test_read_rejects_non_show_files(tmp_path: Path) -> None:
    p = tmp_path / "show.json"
    p.write_text("{not json")
    with pytest.raises(InputError):
        read_show_json(p)
    p.write_text(json.dumps({"format": "something/else"}))
    with pytest.raises(InputError):
        read_show_json(p)
    with pytest.raises(InputError):
        read_show_json(tmp_path / "missing.json")


def test_formation_names_drop_the_placement_suffixes() -> None:
    from gunbu.stage.model import pattern_name as formation_name

    assert formation_name("v~shift(+0.30,+0.00)") == "v"
    assert formation_name("hachi_point~mirror~shift(+0.00,-0.30)") == "hachi_point"
    assert formation_name("circle-12") == "circle-12"


def test_the_compiled_validator_is_kept_and_a_damaged_copy_made_again(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import fastjsonschema

    from gunbu.show import document

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv("GUNBU_NO_CACHE", raising=False)
    reference = fastjsonschema.compile(document._schema())
    bad = {"format": "gunbu.show/1", "seed": "x"}
    document._compiled_validator.cache_clear()
    try:
        made = document._compiled_validator()
        (kept,) = (tmp_path / "gunbu").glob("show-validator-*.marshal")
        document._compiled_validator.cache_clear()
        assert document._compiled_validator() is not made  # read back from the kept file
        document._compiled_validator.cache_clear()
        kept.write_bytes(b"not marshal data")
        again = document._compiled_validator()  # made again from the schema
        assert kept.read_bytes() != b"not marshal data"
        for check in (made, again, reference):
            with pytest.raises(fastjsonschema.JsonSchemaException) as exc:
                check(bad)
            assert exc.value.message == _message(reference, bad)
    finally:
        document._compiled_validator.cache_clear()


def _message(check: object, doc: dict[str, object]) -> str:
    import fastjsonschema

    try:
        check(doc)  # type: ignore[operator]
    except fastjsonschema.JsonSchemaException as e:
        return str(e.message)
    return ""
