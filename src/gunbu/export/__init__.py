"""Everything a show is written as: scene.glb, dancers/NN.bvh, formations.pdf/png, audio, show.html.

The writers are imported when first used (PEP 562), so a command imports only the ones it needs:
``gunbu generate`` starts the song's sound (:mod:`gunbu.export.audio`) before any stage is loaded,
and matplotlib is loaded only by the process that draws a formation sheet.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from gunbu.lazy import lazy_getattr

if TYPE_CHECKING:
    from gunbu.export.audio import MidiRender, recording_for_viewer, render_audio
    from gunbu.export.dancer_bvh import write_dancer_bvh, write_dancer_bvhs
    from gunbu.export.folder import write_show_folder
    from gunbu.export.glb import write_glb
    from gunbu.export.sheet import write_formation_sheet
    from gunbu.export.viewer import write_viewer

_WHERE = {
    "MidiRender": "audio",
    "recording_for_viewer": "audio",
    "render_audio": "audio",
    "write_dancer_bvh": "dancer_bvh",
    "write_dancer_bvhs": "dancer_bvh",
    "write_formation_sheet": "sheet",
    "write_glb": "glb",
    "write_show_folder": "folder",
    "write_viewer": "viewer",
}

__all__ = [
    "MidiRender",
    "recording_for_viewer",
    "render_audio",
    "write_dancer_bvh",
    "write_dancer_bvhs",
    "write_formation_sheet",
    "write_glb",
    "write_show_folder",
    "write_viewer",
]


__getattr__ = lazy_getattr(__name__, _WHERE, globals())
