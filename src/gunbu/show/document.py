"""The ``gunbu.show/1`` document (show.json): build, write deterministically, read and validate.

Determinism (DESIGN.md): keys sorted, floats rounded to a fixed precision, lists in a meaningful
order, no timestamps — the same input, options and seed give byte-identical files.
"""

from __future__ import annotations

import hashlib
import json
import marshal
import os
import re
import sys
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import fastjsonschema
import numpy as np

from gunbu import __version__
from gunbu.canonical import rounded
from gunbu.choreo.model import Plan
from gunbu.errors import DataError, InputError
from gunbu.lighting.cues import LightTrack
from gunbu.move_labels import move_label
from gunbu.show.bake import BakedShow
from gunbu.show.colors import dancer_color
from gunbu.stage import Transition
from gunbu.stage.timing import own_counts

FORMAT = "gunbu.show/1"


@lru_cache(maxsize=1)
def _schema() -> dict[str, Any]:
    text = resources.files("gunbu.schemas").joinpath("show.schema.json").read_text(encoding="utf-8")
    return json.loads(text)


@lru_cache(maxsize=1)
def _compiled_validator() -> Any:
    """fastjsonschema's validator of the show schema. Generating and compiling its code is 0.07 s of
    every run (issue 16): the compiled code is kept in the cache folder as a ``marshal`` file under
    a SHA-256 of the schema and the fastjsonschema and Python versions (a damaged file is made
    again; ``GUNBU_NO_CACHE=1`` turns it off)."""
    schema_text = resources.files("gunbu.schemas").joinpath("show.schema.json").read_bytes()
    key = hashlib.sha256(
        b"\0".join([schema_text, fastjsonschema.VERSION.encode(), sys.version.encode()])
    ).hexdigest()
    kept = _cache_dir() / f"show-validator-{key[:24]}.marshal"
    if not os.environ.get("GUNBU_NO_CACHE"):
        try:
            return _validator_from(marshal.loads(kept.read_bytes()))
        except (OSError, ValueError, EOFError, TypeError, KeyError):
            pass
    source = fastjsonschema.compile_to_code(_schema())
    first = re.search(r"^def (\w+)\(", source, re.MULTILINE)
    if first is None:  # not the code fastjsonschema writes: its own compiled function
        return fastjsonschema.compile(_schema())
    code = compile(source + f"\n_VALIDATE = {first.group(1)}\n", "<show.schema.json>", "exec")
    if not os.environ.get("GUNBU_NO_CACHE"):
        _keep(kept, marshal.dumps(code))
    return _validator_from(code)


def _validator_from(code: Any) -> Any:
    space: dict[str, Any] = {}
    exec(code, space)  # noqa: S102 - fastjsonschema's code for our own schema, compiled above
    return space["_VALIDATE"]


def _cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "gunbu"


def _keep(path: Path, data: bytes) -> None:
    """Write ``path`` whole (a temporary file moved into place); a cache that cannot be written is skipped."""
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_bytes(data)
        os.replace(tmp, path)
        kept = sorted(path.parent.glob("show-validator-*.marshal"), key=lambda p: p.stat().st_mtime)
        for old in kept[:-4]:  # other schemas' or versions' validators: the four newest stay
            old.unlink(missing_ok=True)
    except OSError:
        tmp.unlink(missing_ok=True)


def validate_document(doc: dict[str, Any]) -> None:
    """Raise DataError (one line) when ``doc`` does not follow gunbu/schemas/show.schema.json.

    A compiled validator (fastjsonschema) checks every document in a few tens of milliseconds;
    jsonschema, ten times slower, runs only on a failure, for its clearer message.
    """
    try:
        _compiled_validator()(doc)
        return
    except fastjsonschema.JsonSchemaException:
        pass
    import jsonschema  # 0.25 s to import: only when a document is invalid, to say why

    validator = jsonschema.Draft202012Validator(_schema())
    error = jsonschema.exceptions.best_match(validator.iter_errors(doc))
    if error is None:  # the two validators disagree: trust the stricter one
        raise DataError("show document is not valid gunbu.show/1 (schema check failed)")
    where = "/".join(str(p) for p in error.absolute_path) or "(top level)"
    raise DataError(f"show document is not valid gunbu.show/1 at {where}: {error.message[:200]}")


def write_show_json(doc: dict[str, Any], path: str | Path) -> Path:
    """Validate and write ``doc`` canonically; returns the path."""
    doc = rounded(doc)
    validate_document(doc)
    path = Path(path)
    text = json.dumps(doc, sort_keys=True, ensure_ascii=False, separators=(",", ":"), allow_nan=False)
    path.write_text(text + "\n", encoding="utf-8")  # doc is already rounded: same text as dumps_canonical
    return path


def read_show_json(path: str | Path) -> dict[str, Any]:
    """Read and validate a show.json (InputError when it is not one)."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"{path}: no such file; give a folder written by 'gunbu generate'") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: not a JSON file ({exc.__class__.__name__}); is it a show.json?") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputError(f"{path}: not a {FORMAT} document")
    try:
        validate_document(doc)
    except DataError as exc:
        raise InputError(f"{path}: {exc}") from None
    return doc


def _transition_paths(transition: Transition, counts: int) -> list[list[list[float]]]:
    """Each dancer's path as a polyline sampled evenly in time over the whole transition (every half
    count, at least 9 points), so a dancer who waits for their turn shows as repeated points."""
    us = np.linspace(0.0, 1.0, max(9, 2 * int(counts) + 1))
    pts = np.asarray(transition.position(us))  # (samples, N, 2)
    return [pts[:, k, :].tolist() for k in range(pts.shape[1])]


def build_document(
    plan: Plan,
    baked: BakedShow,
    lights: list[LightTrack],
    files: dict[str, str],
    audio_offset_s: float = 0.0,
    options: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The ``gunbu.show/1`` dict of a plan, its baked animation and its light tracks; ``options``:
    what shaped the show beyond the plan (:func:`gunbu.build.show_options_entry`), so the studio
    re-plans and saves it the same way."""
    music = plan.music
    stage = plan.stage
    return {
        "format": FORMAT,
        "generator": f"gunbu {__version__}",
        "seed": int(plan.seed),
        "fps": int(baked.fps),
        "n_frames": int(baked.n_frames),
        "duration_s": float(music.duration_s),
        "song": {
            "title": music.title,
            "source": Path(music.source).name if music.source else "",
            "duration_s": float(music.duration_s),
            "tempo_bpm": float(music.tempo_bpm),
        },
        "music": music.to_dict(),
        "stage": {
            "width_m": stage.width_m,
            "depth_m": stage.depth_m,
            "min_spacing_m": stage.min_spacing_m,
            "body_radius_m": stage.body_radius_m,
        },
        "dancers": [
            {
                "id": k + 1,
                "label": f"{k + 1:02d}",
                "color": dancer_color(k),
                "node": f"dancer_{k + 1:02d}",
                "bvh": f"dancers/{k + 1:02d}.bvh",
                **({"name": plan.names[k]} if k in plan.names else {}),
            }
            for k in range(plan.n_dancers)
        ],
        **_plan_entries(plan, str((options or {}).get("lang", "en"))),
        **pin_entries(plan),
        "lights": [_light_entry(t) for t in lights],
        "audio": ({"file": files["audio"], "offset_s": float(audio_offset_s)} if "audio" in files else None),
        "files": dict(sorted(files.items())),
        **({"options": options} if options is not None else {}),
    }


def _plan_entries(plan: Plan, lang: str = "en") -> dict[str, list[dict[str, Any]]]:
    """The formations, transitions and moves of the document (``pin``: the pin that decided it;
    ``label``: the move's name as dancers read it, in ``lang``)."""
    pinned_formations, pinned_moves = _pin_refs(plan)
    return {
        "formations": [
            {
                "start_count": int(f.start_count),
                "end_count": int(f.end_count),
                "shape": f.formation.shape,
                "name": f.formation.pattern,
                "positions": [[float(x), float(z)] for x, z in f.formation.positions],
                "featured": [int(k) + 1 for k in f.featured],
                **({"pin": pinned_formations[f.start_count]} if f.start_count in pinned_formations else {}),
            }
            for f in plan.formations
        ],
        "transitions": [
            {
                "start_count": int(t.start_count),
                "end_count": int(t.end_count),
                "travel_move": t.travel_move,
                "travel_label": move_label(t.travel_move, lang),
                "travel_kind": t.kind,
                "crossings": int(t.transition.crossings),
                "total_distance_m": float(t.transition.total_distance_m),
                "longest_distance_m": float(t.transition.longest_distance_m),
                "min_clearance_m": float(t.transition.min_clearance_m),
                "fix": str(t.transition.fix),
                "paths": _transition_paths(t.transition, t.end_count - t.start_count),
                "departure_counts": own_counts(t.transition, t.start_count, t.end_count)[0],
                "arrival_counts": own_counts(t.transition, t.start_count, t.end_count)[1],
            }
            for t in plan.transitions
        ],
        "moves": [
            {
                "dancer": int(s.dancer) + 1,
                "move": s.move,
                "label": move_label(s.move, lang),
                "start_count": int(s.start_count),
                "end_count": int(s.end_count),
                "role": s.role,
                "reason": s.reason,
                **({"level": s.level} if s.level != "standing" else {}),
                **(
                    {"pin": pinned_moves[(s.dancer, s.start_count)]}
                    if (s.dancer, s.start_count) in pinned_moves
                    else {}
                ),
            }
            for s in sorted(plan.slots, key=lambda s: (s.dancer, s.start_count))
        ],
    }


def replanned_document(doc: dict[str, Any], plan: Plan) -> dict[str, Any]:
    """``doc`` (a show of the same song and group) with the plan's music, formations, transitions,
    moves, pins and names put in; the baked parts (frames, lights, files) stay as they were. What the
    studio sends after a re-plan, before the show is baked again on save."""
    out = {k: v for k, v in doc.items() if k != "pins"}
    out["music"] = plan.music.to_dict()
    out["dancers"] = [
        {
            **{k: v for k, v in d.items() if k != "name"},
            **({"name": plan.names[i]} if i in plan.names else {}),
        }
        for i, d in enumerate(doc["dancers"])
    ]
    out.update(_plan_entries(plan, str((doc.get("options") or {}).get("lang", "en"))))
    out.update(pin_entries(plan))
    # Not validated here (a tenth of a second of every re-plan): the same entries are validated when
    # the show is saved (write_show_json), and tests/studio check re-planned documents.
    return rounded(out)


def pin_entries(plan: Plan) -> dict[str, list[dict[str, Any]]]:
    """The user's pins and what each decided (only in a show planned with edits)."""
    if not plan.pins:
        return {}
    by_ref: dict[str, dict[str, Any]] = {}
    for p in plan.pins:
        e = by_ref.setdefault(
            p.ref,
            {
                "pin": p.ref,
                "kind": p.kind,
                "start_count": p.start_count,
                "end_count": p.end_count,
                "dancers": [],
                "what": [],
            },
        )
        e["start_count"] = min(e["start_count"], p.start_count)
        e["end_count"] = max(e["end_count"], p.end_count)
        e["dancers"] = sorted(set(e["dancers"]) | {k + 1 for k in p.dancers})
        e["what"].append(p.what)
    return {"pins": [{**e, "what": "; ".join(e["what"])} for e in by_ref.values()]}


def _pin_refs(plan: Plan) -> tuple[dict[int, str], dict[tuple[int, int], str]]:
    formations: dict[int, str] = {}
    moves: dict[tuple[int, int], str] = {}
    for p in plan.pins:
        formations.update({c: p.ref for c in p.formations})
        moves.update({m: p.ref for m in p.moves})
    return formations, moves


def _light_entry(t: LightTrack) -> dict[str, Any]:
    return {
        "id": int(t.id),
        "node": f"spot_{int(t.id):02d}",
        "position": [float(v) for v in t.position_m],
        "beam_angle_deg": float(t.beam_angle_deg),
        "cues": [
            {
                "t_s": float(c.t_s),
                "color": c.color,
                "intensity": float(c.intensity),
                "pan_deg": float(c.pan_deg),
                "tilt_deg": float(c.tilt_deg),
                "effect": c.effect,
            }
            for c in t.cues
        ],
    }
