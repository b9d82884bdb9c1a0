"""The user's own characters (``--character model.vrm``, ``--characters a.vrm,b.vrm,…``).

A character is a VRM file: a GLB with the ``VRMC_vrm`` extension (VRM 1.0) or ``VRM`` (VRM 0.x) and
a humanoid whose required bones are mapped. The files are checked here, before anything is written,
so that a wrong file is one error line naming it; the viewer loads them with ``@pixiv/three-vrm``
(``viewer/src/characters.ts``), which retargets the dance by humanoid bone name.

In show.html they travel in a script element of their own, ``gunbu-characters`` (JSON: the files
in base64 and, per dancer, which file dances them), added after the template's placeholders.
"""

from __future__ import annotations

import base64
import json
import struct
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from gunbu.errors import InputError

GLB_MAGIC = b"glTF"
JSON_CHUNK = 0x4E4F534A
# The bones VRM requires of every humanoid (VRM 1.0 humanoid spec; VRM 0.x requires the same and more).
REQUIRED_BONES = (
    "hips", "spine", "head",
    "leftUpperArm", "leftLowerArm", "leftHand", "rightUpperArm", "rightLowerArm", "rightHand",
    "leftUpperLeg", "leftLowerLeg", "leftFoot", "rightUpperLeg", "rightLowerLeg", "rightFoot",
)  # fmt: skip
SCRIPT_ID = "gunbu-characters"


def _glb_json(path: Path, data: bytes) -> dict[str, Any]:
    if len(data) < 20 or data[:4] != GLB_MAGIC:
        raise InputError(
            f"{path}: not a VRM file (a VRM is a binary glTF, .vrm); export it from VRoid or UniVRM"
        )
    length, chunk_type = struct.unpack_from("<II", data, 12)
    if chunk_type != JSON_CHUNK or 20 + length > len(data):
        raise InputError(f"{path}: not a valid binary glTF (its first chunk is not the JSON)")
    try:
        doc = json.loads(data[20 : 20 + length].decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        raise InputError(f"{path}: not a valid binary glTF (its JSON chunk does not parse)") from None
    if not isinstance(doc, dict):
        raise InputError(f"{path}: not a valid binary glTF")
    return doc


def humanoid_bones(path: Path, doc: dict[str, Any]) -> tuple[str, dict[str, int]]:
    """The VRM version ("1.0" or "0.x") and its humanoid: bone name → node index."""
    ext = doc.get("extensions") or {}
    n_nodes = len(doc.get("nodes") or [])
    if "VRMC_vrm" in ext:
        version = "1.0"
        human = ((ext["VRMC_vrm"] or {}).get("humanoid") or {}).get("humanBones") or {}
        found = {str(k): v.get("node") for k, v in human.items() if isinstance(v, dict)}
    elif "VRM" in ext:
        version = "0.x"
        human = ((ext["VRM"] or {}).get("humanoid") or {}).get("humanBones") or []
        found = {str(b.get("bone")): b.get("node") for b in human if isinstance(b, dict)}
    else:
        raise InputError(
            f"{path}: a glTF file but not a VRM (no VRMC_vrm or VRM extension); convert it to VRM first"
        )
    bones = {k: int(v) for k, v in found.items() if isinstance(v, int) and 0 <= v < n_nodes}
    missing = [b for b in REQUIRED_BONES if b not in bones]
    if missing:
        raise InputError(
            f"{path}: the VRM has no humanoid {', '.join(missing[:4])}{'…' if len(missing) > 4 else ''} "
            "bone; map the humanoid in VRoid or UniVRM"
        )
    return version, bones


def read_character(path: str | Path) -> bytes:
    """A VRM file's bytes after checking that it is a VRM with a humanoid (InputError otherwise)."""
    path = Path(path)
    if path.suffix.lower() not in (".vrm", ".glb"):
        raise InputError(f"{path}: a character is a .vrm file")
    try:
        data = path.read_bytes()
    except OSError as e:
        raise InputError(f"{path}: cannot read the character ({e.strerror})") from None
    humanoid_bones(path, _glb_json(path, data))
    return data


def parse_characters(character: Path | None, characters: str | None) -> tuple[Path, ...]:
    """``--character FILE`` or ``--characters a.vrm,b.vrm,…`` as a tuple of files (one = everyone)."""
    if character is not None and characters:
        raise InputError(
            "give --character (one model for everyone) or --characters (one per dancer), not both"
        )
    if character is not None:
        return (Path(character),)
    if characters:
        files = tuple(Path(p.strip()) for p in characters.split(",") if p.strip())
        if not files:
            raise InputError("--characters needs a comma-separated list of .vrm files")
        return files
    return ()


def characters_json(files: Sequence[Path], n_dancers: int) -> str:
    """The ``gunbu-characters`` element's JSON: each file once, and which file each dancer wears.

    With fewer files than dancers the list is cycled (dancer k wears file k mod n).
    """
    data = [read_character(p) for p in files]
    doc = {
        "files": [
            {"name": p.name, "base64": base64.b64encode(d).decode("ascii")}
            for p, d in zip(files, data, strict=True)
        ],
        "dancers": [k % len(files) for k in range(n_dancers)],
    }
    # No "<" inside a script element (a file name could hold one): the same JSON with it escaped.
    return json.dumps(doc, separators=(",", ":")).replace("<", "\\u003c")


def embed_characters(html: str, files: Sequence[Path], n_dancers: int) -> str:
    """The page with the characters' script element added just before ``</body>``."""
    if not files:
        return html
    doc = characters_json(files, n_dancers)
    return embed_element(html, f'<script id="{SCRIPT_ID}" type="application/json">{doc}</script>\n')


def embed_element(html: str, element: str) -> str:
    at = html.rfind("</body>")
    return html + element if at < 0 else html[:at] + element + html[at:]


def characters_element_of(page: Path) -> str | None:
    """The characters' script element of a written show.html (``gunbu render`` dresses the dancers as
    ``generate --character`` did), or None."""
    try:
        html = page.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None
    start = html.rfind(f'<script id="{SCRIPT_ID}"')
    end = html.find("</script>", start)
    return html[start : end + len("</script>")] + "\n" if start >= 0 and end >= 0 else None
