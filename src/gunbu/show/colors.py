"""One distinct colour per dancer, shared by the GLB mannequins, the sheets and show.json.

Defined in :mod:`gunbu.export.palette` (issue 16): the formation sheet's process reads them without
loading this package, whose ``__init__`` loads the bake.
"""

from __future__ import annotations

from gunbu.export.palette import BASE_PALETTE, dancer_color, dancer_colors

__all__ = ["BASE_PALETTE", "dancer_color", "dancer_colors"]
