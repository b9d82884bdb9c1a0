"""What an installation of Gunbu reads and writes, for ``gunbu --version``: the document formats and
a fingerprint of the built-in data (reading a few small files; nothing is built or imported)."""

from __future__ import annotations

import hashlib
import json
from importlib import resources
from importlib.resources.abc import Traversable


def _fingerprint(files: list[Traversable]) -> str:
    """The first 8 hex digits of SHA-256 over the files' names and bytes."""
    h = hashlib.sha256()
    for f in sorted(files, key=lambda f: f.name):
        data = f.read_bytes()
        h.update(f"{f.name}\0{len(data)}\0".encode())
        h.update(data)
    return h.hexdigest()[:8]


def data_versions() -> list[tuple[str, str]]:
    """(what, version) of the show and music documents, the keyframed and the captured (AIST++) move
    libraries, the rules and the rig."""
    root = resources.files("gunbu")
    schema = json.loads(root.joinpath("schemas/show.schema.json").read_text(encoding="utf-8"))
    music = schema["$defs"]["music"]["properties"]["format"]["const"]
    moves = [f for f in root.joinpath("data/moves").iterdir() if f.name.endswith(".toml")]
    n_moves = sum(
        line.strip() == "[[move]]" for f in moves for line in f.read_text(encoding="utf-8").splitlines()
    )
    data = root.joinpath("data")
    store = data.joinpath("moves/aist/moves.json")
    table = json.loads(store.read_text(encoding="utf-8"))
    return [
        ("show document", f"{schema['title']} (schemas/show.schema.json)"),
        ("music document", music),
        ("move library", f"{n_moves} built-in moves, data {_fingerprint(moves)}"),
        (
            "captured moves",
            f"{len(table['moves']['name'])} AIST++ moves ({table['format']}), data {_fingerprint([store])}",
        ),
        (
            "choreography rules",
            f"data/choreo/rules.toml {_fingerprint([data.joinpath('choreo/rules.toml')])}",
        ),
        (
            "lighting",
            f"data/lighting {_fingerprint([f for f in data.joinpath('lighting').iterdir() if f.is_file()])}",
        ),
    ]


def version_text() -> str:
    from gunbu import __version__

    lines = [f"gunbu {__version__}"]
    lines += [f"  {what:<19} {version}" for what, version in data_versions()]
    return "\n".join(lines)
