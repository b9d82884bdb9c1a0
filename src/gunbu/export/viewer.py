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
from typing import TextIO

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


def template_parts(template: str) -> list[str]:
    """The template cut at its placeholders: text, placeholder, text, … (each placeholder exactly once)."""
    for p in PLACEHOLDERS:
        n = template.count(p)
        if n != 1:
            raise DataError(
                f"the viewer template has {n} copies of {p} (expected one); rebuild the viewer "
                "with 'make demo'"
            )
    return re.split("(" + "|".join(re.escape(p) for p in PLACEHOLDERS) + ")", template)


B64_CHUNK = 3 * (1 << 20)  # a multiple of 3 bytes: the chunks' base64 texts join into the file's


def _write_base64(out: TextIO, path: Path, what: str) -> None:
    """``path``'s bytes as base64, a chunk at a time: a 20-minute show's scene is hundreds of MB, and
    holding it, its base64 text and the whole page at once took more than 2 GB (issue 17)."""
    try:
        with open(path, "rb") as f:
            for chunk in iter(lambda: f.read(B64_CHUNK), b""):
                out.write(base64.b64encode(chunk).decode("ascii"))
    except OSError as e:
        raise InputError(f"{path}: cannot read the {what} ({e.strerror})") from None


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
    lang: str = "en",
) -> Path:
    """Write the self-contained show.html; ``template`` overrides the built viewer (tests).

    ``characters``: VRM files the dancers wear instead of the mannequin (one for everyone, or one per
    dancer, cycled over the ``n_dancers``), checked and embedded by :mod:`gunbu.export.characters`.
    """
    show_json_path, glb_path, html_path = Path(show_json_path), Path(glb_path), Path(html_path)
    page = template if template is not None else viewer_template()
    show_json = _read_bytes(show_json_path, "show.json").decode("utf-8").strip()
    mime = ""
    if audio_path is not None:
        audio_path = Path(audio_path)
        suffix = audio_path.suffix.lower()
        if suffix not in BROWSER_AUDIO_SUFFIXES:
            raise InputError(
                f"{audio_path}: unsupported audio type {audio_path.suffix!r}; "
                f"use one of {', '.join(sorted(BROWSER_AUDIO_SUFFIXES))}"
            )
        mime = AUDIO_MIME[suffix]
    # The page's own text takes the language and the characters; what fills the placeholders can hold
    # neither '<html ' nor '</body>' (escaped JSON, base64), so doing it first changes nothing.
    if lang != "en":  # --lang: the page speaks it whatever the browser's language (viewer/src/i18n.ts)
        page = page.replace("<html ", f'<html data-gunbu-lang="{lang}" ', 1)
    if characters:
        page = embed_characters(page, characters, n_dancers)
    try:
        with open(html_path, "w", encoding="utf-8") as out:
            for part in template_parts(page):
                if part == SHOW_PLACEHOLDER:
                    out.write(script_safe_json(show_json))
                elif part == GLB_PLACEHOLDER:
                    _write_base64(out, glb_path, "scene")
                elif part == AUDIO_PLACEHOLDER:
                    if audio_path is not None:
                        _write_base64(out, audio_path, "audio")
                elif part == MIME_PLACEHOLDER:
                    out.write(mime)
                else:
                    out.write(part)
    except OSError as e:
        raise InputError(f"{html_path}: cannot write the viewer page ({e.strerror})") from None
    return html_path
