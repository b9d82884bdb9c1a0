"""One run of every stage of DESIGN.md into a folder: song → music → plan → baked show → lights → files."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from gunbu.choreo import Plan
from gunbu.choreo import plan as make_plan
from gunbu.edits import read_edits
from gunbu.export import (
    MidiRender,
    recording_for_viewer,
    write_glb,
    write_viewer,
)
from gunbu.export.audio import start_render
from gunbu.export.dancer_bvh import background_bvhs
from gunbu.export.sheet_file import write_sheets
from gunbu.export.vmd import write_camera_vmd, write_dancer_vmd, write_mmd_readme
from gunbu.export.vrma import write_vrma
from gunbu.fonts import missing_font_note
from gunbu.formats import is_audio
from gunbu.lighting import LightTrack, design_lights, export_cues
from gunbu.lighting.qxw import export_qxw
from gunbu.motion import Library
from gunbu.music import MusicAnalysis, analyze, analyze_with_midi
from gunbu.options import ShowOptions, check_song_path
from gunbu.progress import Progress
from gunbu.show import BakedShow, bake, build_document, write_show_json
from gunbu.stage import Stage

# False where the process lives on (a batch worker): the sheet is drawn in it, matplotlib loaded once.
SHEET_IN_SECOND_PROCESS = True


class SheetWriter:
    """formations.pdf/png (and the count sheets into ``counts``, when given) drawn in a child process
    (a fresh interpreter running :func:`draw_sheet_file`: multiprocessing's spawn would also import
    the command's ``__main__``, gunbu.cli, into it); when that cannot run, or fails, they are drawn
    here, so errors surface as usual."""

    def __init__(
        self, plan: Plan, pdf: Path, png: Path, lang: str = "en", counts: Path | None = None
    ) -> None:
        self.plan, self.pdf, self.png, self.lang, self.counts = plan, pdf, png, lang, counts
        self.proc: subprocess.Popen[bytes] | None = None
        self.plan_file: Path | None = None
        if not SHEET_IN_SECOND_PROCESS:
            return
        try:
            # The plan goes through a file: given as an argument, it would be written into the
            # child's pipe, and this process would wait until the child has started (a second).
            fd, name = tempfile.mkstemp(prefix="gunbu-plan-", suffix=".pickle")
            self.plan_file = Path(name)
            with os.fdopen(fd, "wb") as f:
                pickle.dump(plan, f, protocol=pickle.HIGHEST_PROTOCOL)
            code = "import sys; from gunbu.export.sheet_file import draw_sheet_file; draw_sheet_file(*sys.argv[1:])"
            args = [name, str(pdf), str(png), lang, str(counts) if counts else ""]
            self.proc = subprocess.Popen([sys.executable, "-c", code, *args], stdin=subprocess.DEVNULL)
        except Exception:  # no second process here (e.g. a restricted sandbox): draw in finish()
            self.proc = None

    def finish(self) -> None:
        try:
            self._finish()
        finally:
            if self.plan_file is not None:
                self.plan_file.unlink(missing_ok=True)

    def _finish(self) -> None:
        if self.proc is not None:
            try:
                self.proc.wait(timeout=300)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
            counted = self.counts is None or (self.counts / "counts.pdf").exists()
            if self.proc.returncode == 0 and self.pdf.exists() and self.png.exists() and counted:
                return
        # matplotlib takes a second to import: only here when the second process could not draw it
        write_sheets(self.plan, self.pdf, self.png, self.lang, self.counts)


def build_show(
    song: Path, folder: Path, opts: ShowOptions, progress: Progress, audio: MidiRender | None = None
) -> list[str]:
    """Run every stage and write the output files into ``folder``; return the summary lines.

    ``audio``: the song's render already started (:func:`gunbu.export.audio.start_render`), else it
    starts here; it is stopped when a stage fails.
    """
    audio = audio or start_render(song, folder, opts)
    try:
        return _build(song, folder, opts, progress, audio)
    except BaseException:
        if audio is not None:
            audio.cancel()
        raise


def _build(
    song: Path, folder: Path, opts: ShowOptions, progress: Progress, audio: MidiRender | None
) -> list[str]:
    progress.start(8)
    music = _analysed(song, opts, progress)
    library = Library.vocabulary(opts.library)
    if opts.library_dir is not None:
        library = library.merged(Library.from_dir(opts.library_dir))
    stage = Stage() if opts.stage is None else Stage(width_m=opts.stage[0], depth_m=opts.stage[1])
    edits = read_edits(opts.edits) if opts.edits is not None else None
    plan = make_plan(music, opts.dancers, library, stage, opts.seed, style=opts.style, edits=edits)
    progress.step(
        f"planned {opts.dancers} dancers: {len(plan.formations)} formations, "
        f"{len(plan.transitions)} transitions"
    )
    progress.detail(
        f"{len(library)} moves ({opts.library}"
        + (f", style {', '.join(plan.style)}" if plan.style else "")
        + f") on a {stage.width_m:g} x {stage.depth_m:g} m stage, seed {opts.seed}"
    )
    roles = plan.summary()["role_counts"]
    progress.detail("dancer-counts by role: " + ", ".join(f"{r} {c}" for r, c in roles.items()))
    if opts.explain:
        progress.result(plan.explain())
    for k, name in enumerate(opts.names):
        plan.names.setdefault(k, name)  # --names on the sheets too; a name in the edits comes first

    # The formation sheet needs only the plan: draw it in a second process on the other core while
    # this one bakes and writes the scene (matplotlib is a second of every generate).
    counts = folder if "counts" in opts.exports else None
    sheet = SheetWriter(plan, folder / "formations.pdf", folder / "formations.png", opts.lang, counts)

    baked = bake(plan, library, fps=opts.fps)
    progress.step(f"baked {baked.n_frames} frames at {opts.fps} fps")

    lights: list[LightTrack] = []
    if opts.lights:
        lights = design_lights(plan, baked.energy_per_count, opts.seed)
    progress.step(f"lighting: {sum(len(t.cues) for t in lights)} cues on {len(lights)} spots")

    files: dict[str, str] = {}
    _write_scene(plan, baked, lights, folder, files, opts.exports)
    extra = {"mmd": ", dancers/*.vmd and camera.vmd", "vrma": ", dancers/*.vrma"}
    progress.step("wrote scene.glb, dancers/*.bvh" + "".join(extra.get(k, "") for k in opts.exports))

    sheet.finish()
    files["formations"] = "formations.pdf"
    if counts is not None:
        files["counts"] = "counts.pdf"
    if lights:
        files["lights"] = export_cues(lights, folder).name
        files["lights_qlc"] = export_qxw(lights, folder, plan.music.duration_s).name
    counted = ", the count sheets" if counts is not None else ""
    progress.step(f"wrote formations.pdf{counted}, the lighting cue list and the QLC+ workspace")

    # The sound is waited for only now: the scene, the dancers' files and the sheets were written
    # while FluidSynth still played (with sound it is the longest of the processes, issue 16).
    audio_path = audio.result(progress) if audio is not None else _audio(song, folder, opts)
    if audio_path is not None:
        files["audio"] = audio_path.name
    progress.step("audio: " + (audio_path.name if audio_path else "none (the viewer plays silently)"))

    doc = build_document(
        plan, baked, lights, files, audio_offset_s=opts.audio_offset_s, options=show_options_entry(opts, plan)
    )
    # The baked show's arrays (0.8 GB for 64 dancers over 20 minutes) are not needed past here:
    # freed before the viewer holds the scene and its base64 text (issue 17).
    del baked
    for dancer, name in zip(doc["dancers"], opts.names, strict=False):
        dancer["name"] = name  # --names: the viewer's tags show them beside the numbers
    write_show_json(doc, folder / "show.json")
    write_viewer(
        folder / "show.json", folder / "scene.glb", audio_path, folder / "show.html",
        characters=opts.characters, n_dancers=plan.n_dancers, lang=opts.lang,
    )  # fmt: skip
    progress.step("wrote show.json and show.html")

    return [
        f"song: {music.title or song.stem}  tempo {music.tempo_bpm:.1f} BPM  {music.duration_s:.0f} s",
        "sections: " + " ".join(s.label for s in music.sections),
        f"dancers: {plan.n_dancers}  formations: {len(plan.formations)}  transitions: {len(plan.transitions)}",
        "outputs: " + ", ".join(sorted(files.values()) + ["show.json", "show.html"]),
    ]


def _analysed(song: Path, opts: ShowOptions, progress: Progress) -> MusicAnalysis:
    """The show's first step: the song's analysis (its features from ``--midi`` for a recording)."""
    music = analyze_with_midi(song, opts.midi) if is_audio(song) and opts.midi is not None else analyze(song)
    progress.step(
        f"analysed {song.name}: {music.tempo_bpm:.0f} BPM, {len(music.sections)} sections, "
        f"{len(music.accents)} accents"
    )
    progress.detail(
        f"{music.n_counts} counts, {len(music.eights)} eights: " + " ".join(s.label for s in music.sections)
    )
    note = missing_font_note(music.title or song.stem)  # the sheets' title in a script without a font
    if note:
        progress.info(note)
    return music


def _audio(song: Path, folder: Path, opts: ShowOptions) -> Path | None:
    """The viewer's sound when it is not rendered: the --audio recording or the song's own recording."""
    if opts.no_audio:
        return None
    if opts.audio is not None:
        return recording_for_viewer(check_song_path(opts.audio), folder)
    if is_audio(song):
        return recording_for_viewer(song, folder)
    return None


def show_options_entry(opts: ShowOptions, plan: Plan) -> dict[str, Any]:
    """show.json's ``options``: the library, style, extra exports and language the show was made with."""
    return {
        "library": opts.library,
        "moves_dir": str(opts.library_dir) if opts.library_dir is not None else None,
        "style": opts.style,
        "genres": list(plan.style),
        "exports": sorted(opts.exports),
        "lang": opts.lang,
    }


def _write_scene(
    plan: Plan,
    baked: BakedShow,
    lights: list[LightTrack],
    folder: Path,
    files: dict[str, str],
    exports: tuple[str, ...] = (),
) -> None:
    dancers = folder / "dancers"
    dancers.mkdir(exist_ok=True)  # the count sheets may be drawn into it already
    # The BVH files are written by a second process while this one writes scene.glb (issue 17).
    with background_bvhs(baked, [dancers / f"{k + 1:02d}.bvh" for k in range(plan.n_dancers)]):
        write_glb(baked, plan, lights, folder / "scene.glb")
    files["scene"] = "scene.glb"
    for k in range(plan.n_dancers):
        if "mmd" in exports:
            write_dancer_vmd(baked, k, dancers / f"{k + 1:02d}.vmd")
        if "vrma" in exports:
            write_vrma(baked, k, dancers / f"{k + 1:02d}.vrma")
    files["dancers"] = "dancers/"
    if "mmd" in exports:
        write_mmd_readme(dancers)
        files["mmd_camera"] = write_camera_vmd(baked, folder / "camera.vmd").name
