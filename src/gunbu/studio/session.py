"""One studio run: the show folder, the edits file, and what a re-plan needs kept in memory (the
analysed song, the move library and its network, the stage), so a re-plan is only the plan."""

from __future__ import annotations

import json
import re
import shutil
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gunbu.build import SheetWriter, _write_scene
from gunbu.choreo import Plan, plan
from gunbu.edits import Edits, edits_to_dict, parse_edits, read_edits
from gunbu.errors import InputError
from gunbu.export import write_viewer
from gunbu.lighting import design_lights, export_cues
from gunbu.lighting.qxw import export_qxw
from gunbu.motion import Library
from gunbu.move_labels import move_label
from gunbu.music.model import MusicAnalysis
from gunbu.show import bake, build_document, write_show_json
from gunbu.show.document import read_show_json, replanned_document
from gunbu.stage import Stage, patterns

SAVE_DIR = ".studio-save"  # inside the show folder: the studio writes nowhere else
PREVIEW_DIR = ".studio-preview"


@dataclass
class Session:
    folder: Path
    edits_path: Path
    show: dict[str, Any]  # the current document (after the last re-plan)
    music: MusicAnalysis  # the song as analysed, before any section pin
    library: Library
    stage: Stage
    edits: Edits = field(default_factory=Edits)
    lock: threading.Lock = field(default_factory=threading.Lock)
    revision: int = 0  # re-plans so far
    saved_revision: int = 0  # the revision the show folder holds
    preview: tuple[int, str] | None = None  # (revision, show.html of that plan, baked but not saved)
    lang: str = "en"  # the language of the sheets and the page it writes (generate --lang)

    @property
    def n_dancers(self) -> int:
        return len(self.show["dancers"])

    @property
    def seed(self) -> int:
        return int(self.show.get("seed", 0))

    @property
    def style(self) -> str:
        """The show's --style (show.json ``options``; absent in older shows: auto), danced again by
        every re-plan."""
        return str((self.show.get("options") or {}).get("style", "auto"))

    @property
    def exports(self) -> tuple[str, ...]:
        """The show's --export files (show.json ``options``), written again on save."""
        return tuple((self.show.get("options") or {}).get("exports", ()))

    def edits_document(self) -> dict[str, Any]:
        return edits_to_dict(self.edits)

    def moves(self) -> list[dict[str, Any]]:
        """The library's moves a pin may name (not the travels), for the page's searchable list."""
        out = []
        for name in self.library.names():
            tags = self.library.tags_of(name)
            if not tags.travels:
                counts = self.library.counts_of(name)
                out.append(
                    {
                        "name": name,
                        "label": move_label(name, self.lang),
                        "counts": counts,
                        "category": tags.category,
                        "energy": round(tags.energy, 2),
                    }
                )
        return out

    def shapes(self) -> list[dict[str, Any]]:
        """The formation patterns for this group (name, shape, places), for the page's thumbnails."""
        return [
            {
                "name": f.pattern,
                "shape": f.shape,
                "positions": [[round(float(x), 3), round(float(z), 3)] for x, z in f.positions],
            }
            for f in patterns(self.n_dancers, self.stage)
        ]

    def replan(self, doc: object) -> dict[str, Any]:
        """The show planned again around the pins of ``doc`` (InputError naming a bad field or pin)."""
        edits = parse_edits(doc, "edits")
        with self.lock:
            p = plan(
                self.music, self.n_dancers, self.library, self.stage, self.seed, style=self.style, edits=edits
            )
            self.show = replanned_document(self.show, p)
            self.edits = edits
            self._plan = p
            self.revision += 1
        return self.show

    def page(self) -> str:
        """The page to serve: the saved show.html, or the preview of the last re-plan when one was made."""
        with self.lock:
            if (
                self.preview is not None
                and self.preview[0] == self.revision
                and self.revision != self.saved_revision
            ):
                return self.preview[1]
        return (self.folder / "show.html").read_text(encoding="utf-8")

    def make_preview(self) -> None:
        """Bake the last re-plan into a page (scene, lights, show.html) held in memory, not saved."""
        with self.lock:
            if self.revision == self.saved_revision or (self.preview and self.preview[0] == self.revision):
                return
            tmp = self.folder / PREVIEW_DIR
            try:
                write_folder(
                    tmp,
                    self._plan,
                    self.library,
                    self.show,
                    audio_from=self.folder,
                    sheets=False,
                    lang=self.lang,
                )
                self.preview = (self.revision, (tmp / "show.html").read_text(encoding="utf-8"))
            finally:
                shutil.rmtree(tmp, ignore_errors=True)

    def save(self, doc: object) -> dict[str, Any]:
        """Re-plan, then write the edits file and the whole show folder (baked, lit, drawn)."""
        show = self.replan(doc)
        with self.lock:
            text = json.dumps(edits_to_dict(self.edits), ensure_ascii=False, indent=2, sort_keys=False)
            try:
                self.edits_path.write_text(text + "\n", encoding="utf-8")
            except OSError as exc:
                raise InputError(f"{self.edits_path}: cannot write the edits ({exc.strerror})") from None
            self.show = write_folder(
                self.folder, self._plan, self.library, show, lang=self.lang, exports=self.exports
            )
            self.saved_revision = self.revision
            self.preview = None
        return self.show


def write_folder(
    folder: Path,
    plan: Plan,
    library: Library,
    show: dict[str, Any],
    audio_from: Path | None = None,
    sheets: bool = True,
    lang: str = "en",
    exports: tuple[str, ...] = (),
) -> dict[str, Any]:
    """Bake, light and write the show of ``plan`` over ``folder``'s files, through a scratch folder
    inside it (each file replaced whole, so a failure leaves the last saved show). ``audio_from``: the
    folder holding the show's audio (default ``folder``); ``sheets=False`` skips the sheets (a
    preview). Every file generate wrote is written again — the QLC+ workspace and the ``exports``
    (``--export``: VMD, VRMA, count sheets) too — so none is left from the plan before."""
    tmp = folder / SAVE_DIR
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    try:
        files: dict[str, str] = {}
        audio = show.get("audio")
        source = audio_from or folder
        audio_path = source / audio["file"] if audio and (source / audio["file"]).is_file() else None
        if audio_path is not None:
            files["audio"] = audio_path.name
        counts = tmp if sheets and "counts" in exports else None
        sheet = (
            SheetWriter(plan, tmp / "formations.pdf", tmp / "formations.png", lang, counts)
            if sheets
            else None
        )
        baked = bake(plan, library, fps=int(show["fps"]))
        lights = design_lights(plan, baked.energy_per_count, plan.seed) if show.get("lights") else []
        _write_scene(plan, baked, lights, tmp, files, exports if sheets else ())
        if sheet is not None:
            sheet.finish()
            files["formations"] = "formations.pdf"
            if counts is not None:
                files["counts"] = "counts.pdf"
        if lights:
            files["lights"] = export_cues(lights, tmp).name
            if sheets:
                files["lights_qlc"] = export_qxw(lights, tmp, plan.music.duration_s).name
        offset = float(audio["offset_s"]) if audio else 0.0
        doc = build_document(plan, baked, lights, files, audio_offset_s=offset, options=show.get("options"))
        write_show_json(doc, tmp / "show.json")
        write_viewer(tmp / "show.json", tmp / "scene.glb", audio_path, tmp / "show.html", lang=lang)
        for path in sorted(tmp.rglob("*")):
            if path.is_file():
                dest = folder / path.relative_to(tmp)
                dest.parent.mkdir(exist_ok=True)
                path.replace(dest)
        return read_show_json(folder / "show.json")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def show_lang(page: Path) -> str:
    """The language a show folder's page was written in (``generate --lang``; en when none)."""
    try:
        with open(page, encoding="utf-8") as f:
            head = f.read(4096)
    except OSError:
        return "en"
    m = re.search(r'<html [^>]*data-gunbu-lang="([a-z]+)"', head)
    return m.group(1) if m else "en"


def open_session(
    folder: Path, edits_path: Path | None, song: Path | None = None, lang: str | None = None
) -> Session:
    """The session of a show folder written by ``gunbu generate`` (and its edits file, if any). The
    song is analysed once here when given (and not a recording with a separate MIDI); else the analysis
    is show.json's, whose sections already hold the show's section pins."""
    folder = Path(folder)
    show = read_show_json(folder / "show.json")
    path = Path(edits_path) if edits_path is not None else folder / "edits.json"
    edits = read_edits(path) if path.exists() else Edits(song=str(show["song"].get("source", "")))
    st = show["stage"]
    stage = Stage(
        width_m=float(st["width_m"]),
        depth_m=float(st["depth_m"]),
        min_spacing_m=float(st["min_spacing_m"]),
        body_radius_m=float(st["body_radius_m"]),
    )
    opts = show.get("options") or {}  # absent in shows of Gunbu before 0.x: generate's defaults
    library = _show_library(opts, folder)
    library.move_graph()  # built once here, not on the first re-plan
    music = MusicAnalysis.from_dict(show["music"])
    if song is not None:
        from gunbu.music import analyze

        music = analyze(song)
    s = Session(
        folder,
        path,
        show,
        music,
        library,
        stage,
        edits,
        lang=lang or show_lang(folder / "show.html"),
    )
    if edits.pins_planning or edits.names:
        s.replan(edits_to_dict(edits))
    return s


def _show_library(opts: dict[str, Any], folder: Path) -> Library:
    """The moves the show was danced with (show.json ``options``): its built-in library and the
    user's moves folder added to it, which must still be there."""
    library = Library.vocabulary(str(opts.get("library", "aist")))
    moves_dir = opts.get("moves_dir")
    if moves_dir:
        where = Path(moves_dir)
        if not where.is_dir():
            raise InputError(
                f"{folder / 'show.json'}: the show was danced with the moves in {where}, which is not "
                "there any more; put it back or make the show again with gunbu generate"
            )
        library = library.merged(Library.from_dir(where))
    return library
