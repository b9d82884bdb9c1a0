"""show.html: the built viewer template with show.json, scene.glb and the audio inlined.

docs/SHOW_FORMAT.md: the template (``gunbu/viewer_dist/viewer.html``, built by ``npm run build`` in
``viewer/``) holds three placeholders, each exactly once; the page then works from ``file://`` and
can be e-mailed as one file.
"""

from __future__ import annotations

import base64
import re
from collections.abc import Sequence
from importlib import resources
from pathlib import Path

from gunbu.errors import DataError, GunbuError, InputError
from gunbu.export.characters import embed_characters
from gunbu.formats import AUDIO_MIME, BROWSER_AUDIO_SUFFIXES

SHOW_PLACEHOLDER = "__GUNBU_SHOW_JSON__"
GLB_PLACEHOLDER = "__GUNBU_GLB_BASE64__"
AUDIO_PLACEHOLDER = "__GUNBU_AUDIO_BASE64__"
MIME_PLACEHOLDER = "__GUNBU_AUDIO_MIME__"
PLACEHOLDERS = (SHOW_PLACEHOLDER, GLB_PLACEHOLDER, AUDIO_PLACEHOLDER, MIME_PLACEHOLDER)


def viewer_template() -> str:
    """The built viewer page; GunbuError when the viewer has not been built."""
    try:
        return resources.files("gunbu").joinpath("viewer_dist/viewer.html").read_text(encoding="utf-8")
    except (FileNotFoundError, NotADirectoryError, ModuleNotFoundError):
        raise GunbuError(
            "the viewer is not built; run 'make demo' (or 'cd viewer && npm ci && npm run build') "
            "to build gunbu/viewer_dist/viewer.html"
        ) from None


def script_safe_json(text: str) -> str:
    """JSON text that cannot end its <script> element: every ``<`` becomes ``\\u003c`` (still the same JSON)."""
    return text.replace("<", "\\u003c")


def fill_template(template: str, show_json: str, glb: bytes, audio: bytes | None, audio_mime: str) -> str:
    """Replace each placeholder (which must appear exactly once) in one pass, so inserted text is never rescanned."""
    for p in PLACEHOLDERS:
        n = template.count(p)
        if n != 1:
            raise DataError(
                f"the viewer template has {n} copies of {p} (expected one); rebuild the viewer "
                "with 'make demo'"
            )
    values = {
        SHOW_PLACEHOLDER: script_safe_json(show_json),
        GLB_PLACEHOLDER: base64.b64encode(glb).decode("ascii"),
        AUDIO_PLACEHOLDER: base64.b64encode(audio).decode("ascii") if audio else "",
        MIME_PLACEHOLDER: audio_mime if audio else "",
    }
    pattern = re.compile("|".join(re.escape(p) for p in PLACEHOLDERS))
    return pattern.sub(lambda m: values[m.group(0)], template)


def _read_bytes(path: Path, what: str) -> bytes:
    try:
        return path.read_bytes()
    except OSError as e:
        raise InputError(f"{path}: cannot read the {what} ({e.strerror})") from None


def write_viewer(
    show_json_path: str | Path,
    glb_path: str | Path,
    audio_path: str | Path | None,
    html_path: str | Path,
    template: str | None = None,
    characters: Sequence[Path] = (),
    n_dancers: int = 0,
) -> Path:
    """Write the self-contained show.html; ``template`` overrides the built viewer (tests).

    ``characters``: VRM files the dancers wear instead of the mannequin (one for everyone, or one per
    dancer, cycled over the ``n_dancers``), checked and embedded by :mod:`gunbu.export.characters`.
    """
    show_json_path, glb_path, html_path = Path(show_json_path), Path(glb_path), Path(html_path)
    page = template if template is not None else viewer_template()
    show_json = _read_bytes(show_json_path, "show.json").decode("utf-8").strip()
    glb = _read_bytes(glb_path, "scene")
    audio, mime = None, ""
    if audio_path is not None:
        audio_path = Path(audio_path)
        suffix = audio_path.suffix.lower()
        if suffix not in BROWSER_AUDIO_SUFFIXES:
            raise InputError(
                f"{audio_path}: unsupported audio type {audio_path.suffix!r}; "
                f"use one of {', '.join(sorted(BROWSER_AUDIO_SUFFIXES))}"
            )
        mime = AUDIO_MIME[suffix]
        audio = _read_bytes(audio_path, "audio")
    html = fill_template(page, show_json, glb, audio, mime)
    if characters:
        html = embed_characters(html, characters, n_dancers)
    try:
        html_path.write_text(html, encoding="utf-8")
    except OSError as e:
        raise InputError(f"{html_path}: cannot write the viewer page ({e.strerror})") from None
    return html_path
