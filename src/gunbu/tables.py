"""Data files read into frozen, typed objects: every key checked once, when the file is read.

A table of a TOML or JSON file becomes the frozen dataclass that describes it (:func:`from_table`):
a missing key, an unknown key (a typo) or a value of the wrong kind is a :class:`DataError` naming
the file and the key, and the code reads ``rules.travel.min_counts`` instead of casting
``rules["travel"]["min_counts"]`` at every use. Field types: ``bool``, ``int``, ``float`` (an integer
is taken), ``str``, ``tuple[T, ...]`` and fixed tuples (from arrays), ``Mapping[str, T]`` (a
sub-table, read-only) and nested dataclasses.
"""

from __future__ import annotations

import dataclasses
import tomllib
import types
import typing
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any, TypeVar

from gunbu.errors import DataError

T = TypeVar("T")


def from_table(cls: type[T], table: object, where: str) -> T:
    """``table`` (a dict from a data file) as the frozen dataclass ``cls``; ``where`` names it in errors."""
    if not isinstance(table, dict):
        raise DataError(f"{where}: expected a table of keys, got {type(table).__name__}")
    assert dataclasses.is_dataclass(cls)
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(table) - set(fields))
    if unknown:
        raise DataError(f"{where}: unknown key {unknown[0]!r} (known: {', '.join(fields)})")
    values: dict[str, Any] = {}
    for name, f in fields.items():
        if name not in table:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise DataError(f"{where}: missing key {name!r}")
            continue
        values[name] = _value(hints[name], table[name], f"{where}.{name}")
    try:
        return cls(**values)
    except (ValueError, TypeError) as exc:  # a dataclass's own check of its values
        raise DataError(f"{where}: {exc}") from None


def _value(tp: Any, value: object, where: str) -> Any:
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if dataclasses.is_dataclass(tp):
        return from_table(tp, value, where)  # type: ignore[arg-type]
    if tp is bool:
        if isinstance(value, bool):
            return value
    elif tp is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
    elif tp is float:
        if isinstance(value, int | float) and not isinstance(value, bool):
            return float(value)
    elif tp is str:
        if isinstance(value, str):
            return value
    elif origin is tuple:
        if isinstance(value, list):
            if len(args) == 2 and args[1] is Ellipsis:
                return tuple(_value(args[0], v, f"{where}[{i}]") for i, v in enumerate(value))
            if len(value) == len(args):
                return tuple(
                    _value(a, v, f"{where}[{i}]") for i, (a, v) in enumerate(zip(args, value, strict=True))
                )
            raise DataError(f"{where}: expected {len(args)} values, got {len(value)}")
    elif origin in (Mapping, dict):
        if isinstance(value, dict):
            return types.MappingProxyType(
                {str(k): _value(args[1], v, f"{where}.{k}") for k, v in value.items()}
            )
    else:
        raise TypeError(f"{where}: no reader for fields of type {tp!r}")
    raise DataError(f"{where}: expected {getattr(tp, '__name__', tp)}, got {value!r}")


def read_toml(path: str | Path) -> dict[str, Any]:
    """A TOML file's tables; DataError naming the file when it cannot be read."""
    path = Path(path)
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise DataError(f"{path}: cannot read the file ({exc})") from None


def packaged_table(cls: type[T], name: str) -> T:
    """A TOML file of ``gunbu/data`` (``name`` like ``lighting/design.toml``) as the dataclass ``cls``."""
    return from_table(cls, packaged_toml(name), f"gunbu/data/{name}")


def packaged_toml(name: str) -> dict[str, Any]:
    """A TOML file of ``gunbu/data`` (``name`` like ``choreo/rules.toml``)."""
    text = resources.files("gunbu").joinpath(f"data/{name}").read_text(encoding="utf-8")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DataError(f"gunbu/data/{name}: cannot read the file ({exc})") from None
