"""The ``gunbu.edits/1`` document: a user's pins on a show (docs/EDITS_FORMAT.md), Gunbu's addition.

A generated show is a draft; a choreographer corrects it. The edits document lists what must hold —
dancers' names, formations (a shape, or where some or all dancers stand from a count), a dancer's
move at a count, featured dancers and unison spans, and corrections of the song's sections — and the
planner plans everything else around them (:mod:`gunbu.choreo.pins`). Here the document is read and
checked against ``gunbu/schemas/edits.schema.json``; every bad field is named in one line.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from gunbu.errors import InputError

FORMAT = "gunbu.edits/1"
MAX_EDITS_BYTES = 4_000_000


@dataclass(frozen=True)
class FormationPin:
    """From ``start_count`` the group stands in ``shape`` and/or with ``positions[dancer] = (x, z)``."""

    ref: str  # how messages name the pin: formations[2]
    start_count: int
    shape: str | None = None
    positions: tuple[tuple[int, float, float], ...] = ()  # (dancer 0-based, x, z)


@dataclass(frozen=True)
class MovePin:
    ref: str
    dancer: int  # 0-based
    start_count: int
    move: str


@dataclass(frozen=True)
class SpanPin:
    """``featured`` (dancers front and centre, their own moves) or ``unison`` (everyone the same)."""

    ref: str
    start_count: int
    end_count: int  # exclusive
    dancers: tuple[int, ...] = ()  # 0-based; the featured dancers


@dataclass(frozen=True)
class SectionPin:
    """A section starts at ``start_count`` (``boundary`` true or a ``label``), or stops starting there
    (``boundary`` false: it joins the section before)."""

    ref: str
    start_count: int
    label: str | None = None
    boundary: bool | None = None


@dataclass(frozen=True)
class Edits:
    names: dict[int, str] = field(default_factory=dict)  # dancer 0-based -> name
    formations: tuple[FormationPin, ...] = ()
    moves: tuple[MovePin, ...] = ()
    featured: tuple[SpanPin, ...] = ()
    unison: tuple[SpanPin, ...] = ()
    sections: tuple[SectionPin, ...] = ()
    song: str = ""

    @property
    def pins_planning(self) -> bool:
        """True when a pin changes the plan (names alone do not)."""
        return bool(self.formations or self.moves or self.featured or self.unison or self.sections)


@lru_cache(maxsize=1)
def edits_schema() -> dict[str, Any]:
    text = resources.files("gunbu.schemas").joinpath("edits.schema.json").read_text(encoding="utf-8")
    schema: dict[str, Any] = json.loads(text)
    return schema


def schema_errors(doc: object) -> list[str]:
    """Every field of ``doc`` that breaks the schema, as ``where: what`` (empty when valid)."""
    import jsonschema  # only to explain a file that fails the quick checks (jsonschema ~0.3 s)

    validator = jsonschema.Draft202012Validator(edits_schema())
    out = []
    for e in sorted(validator.iter_errors(doc), key=lambda e: [str(p) for p in e.absolute_path]):
        where = "/".join(str(p) for p in e.absolute_path) or "(top level)"
        out.append(f"{where}: {e.message[:120]}")
    return out


def parse_edits(doc: object, where: str = "edits") -> Edits:
    """The :class:`Edits` of a ``gunbu.edits/1`` dict; InputError naming each bad field in one line."""
    errors = schema_errors(doc)
    if errors:
        shown = "; ".join(errors[:6]) + (f"; and {len(errors) - 6} more" if len(errors) > 6 else "")
        raise InputError(f"{where}: not a valid {FORMAT} document: {shown}")
    assert isinstance(doc, dict)
    names: dict[int, str] = {}
    for i, d in enumerate(doc.get("dancers", [])):
        if d["dancer"] - 1 in names:
            raise InputError(f"{where}: dancers/{i}: dancer {d['dancer']} is named twice")
        if "name" in d:
            names[d["dancer"] - 1] = d["name"]
    formations = tuple(
        FormationPin(
            f"formations[{i}]",
            f["start_count"],
            f.get("shape"),
            tuple((p["dancer"] - 1, float(p["x"]), float(p["z"])) for p in f.get("positions", [])),
        )
        for i, f in enumerate(doc.get("formations", []))
    )
    moves = tuple(
        MovePin(f"moves[{i}]", m["dancer"] - 1, m["start_count"], m["move"])
        for i, m in enumerate(doc.get("moves", []))
    )
    featured = tuple(
        SpanPin(
            f"featured[{i}]", f["start_count"], f["end_count"], tuple(sorted({d - 1 for d in f["dancers"]}))
        )
        for i, f in enumerate(doc.get("featured", []))
    )
    unison = tuple(
        SpanPin(f"unison[{i}]", u["start_count"], u["end_count"]) for i, u in enumerate(doc.get("unison", []))
    )
    sections = tuple(
        SectionPin(f"sections[{i}]", s["start_count"], s.get("label"), s.get("boundary"))
        for i, s in enumerate(doc.get("sections", []))
    )
    edits = Edits(names, formations, moves, featured, unison, sections, str(doc.get("song", "")))
    _check_shapes(edits, where)
    return edits


def _check_shapes(edits: Edits, where: str) -> None:
    """What the schema cannot say: spans end after they start, a dancer is placed once per formation."""
    for span in (*edits.featured, *edits.unison):
        if span.end_count <= span.start_count:
            raise InputError(
                f"{where}: {span.ref}: end_count {span.end_count} must be after start_count {span.start_count}"
            )
    for f in edits.formations:
        dancers = [p[0] for p in f.positions]
        twice = sorted({d + 1 for d in dancers if dancers.count(d) > 1})
        if twice:
            raise InputError(f"{where}: {f.ref}: dancer {twice[0]} is placed twice")
    seen: dict[int, str] = {}
    for f in edits.formations:
        if f.start_count in seen:
            raise InputError(
                f"{where}: {seen[f.start_count]} and {f.ref} both pin the formation at count {f.start_count}"
            )
        seen[f.start_count] = f.ref
    for s in edits.sections:
        if s.boundary is False and s.label is not None:
            raise InputError(f"{where}: {s.ref}: a removed boundary (boundary false) cannot take a label")


def read_edits(path: str | Path) -> Edits:
    """Read an edits file (InputError, one line, when it is missing, not JSON or not valid)."""
    path = Path(path)
    try:
        if path.stat().st_size > MAX_EDITS_BYTES:
            raise InputError(f"{path}: larger than {MAX_EDITS_BYTES // 1_000_000} MB; not an edits file")
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"{path}: no such file; give a {FORMAT} JSON file") from None
    except IsADirectoryError:
        raise InputError(f"{path}: is a folder; give a {FORMAT} JSON file") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(
            f"{path}: not a JSON file ({exc.__class__.__name__}); give a {FORMAT} file"
        ) from None
    return parse_edits(doc, str(path))


def edits_to_dict(edits: Edits) -> dict[str, Any]:
    """The document of ``edits`` (dancers 1-based; only the lists that hold pins)."""
    doc: dict[str, Any] = {"format": FORMAT}
    if edits.song:
        doc["song"] = edits.song
    if edits.names:
        doc["dancers"] = [{"dancer": k + 1, "name": v} for k, v in sorted(edits.names.items())]
    if edits.formations:
        doc["formations"] = [_formation_dict(f) for f in edits.formations]
    if edits.moves:
        doc["moves"] = [
            {"dancer": m.dancer + 1, "start_count": m.start_count, "move": m.move} for m in edits.moves
        ]
    if edits.featured:
        doc["featured"] = [
            {"start_count": f.start_count, "end_count": f.end_count, "dancers": [d + 1 for d in f.dancers]}
            for f in edits.featured
        ]
    if edits.unison:
        doc["unison"] = [{"start_count": u.start_count, "end_count": u.end_count} for u in edits.unison]
    if edits.sections:
        doc["sections"] = [_section_dict(s) for s in edits.sections]
    return doc


def _formation_dict(f: FormationPin) -> dict[str, Any]:
    out: dict[str, Any] = {"start_count": f.start_count}
    if f.shape is not None:
        out["shape"] = f.shape
    if f.positions:
        out["positions"] = [{"dancer": d + 1, "x": x, "z": z} for d, x, z in f.positions]
    return out


def _section_dict(s: SectionPin) -> dict[str, Any]:
    out: dict[str, Any] = {"start_count": s.start_count}
    if s.label is not None:
        out["label"] = s.label
    if s.boundary is not None:
        out["boundary"] = s.boundary
    return out
