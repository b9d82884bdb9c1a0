"""The GLB container of scene.glb written straight from the scene buffer's pieces.

A GLB file (glTF 2.0 specification, "Binary glTF Layout") is a 12-byte header (``glTF``, version 2,
total length), a JSON chunk (padded with spaces to 4 bytes) and a BIN chunk (padded with zeros).
pygltflib makes the JSON; its own ``save_binary`` copies every buffer view into a new buffer and
deep-copies the document first, which for a 20-minute show with 64 dancers is hundreds of
megabytes held twice more (issue 17). Here the buffer's pieces, already laid out with their
offsets, are written one after the other.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable
from pathlib import Path

import pygltflib as g

from gunbu.errors import InputError

GLB_MAGIC = b"glTF"
GLB_VERSION = 2


def save_glb(gltf: g.GLTF2, blob: bytes, path: str | Path, what: str) -> Path:
    """Write ``gltf`` with its binary ``blob`` as one .glb file; InputError naming ``what`` if it cannot."""
    path = Path(path)
    gltf.set_binary_blob(blob)
    try:
        gltf.save_binary(str(path))
    except OSError as e:
        raise InputError(f"{path}: cannot write {what} ({e.strerror})") from None
    return path


def save_glb_pieces(gltf: g.GLTF2, pieces: Iterable[bytes], length: int, path: str | Path, what: str) -> Path:
    """Write ``gltf`` whose one buffer is ``pieces`` (``length`` bytes in all, a multiple of 4, every
    buffer view's offset already into it); InputError naming ``what`` if it cannot."""
    path = Path(path)
    if length % 4:
        raise ValueError("the GLB binary chunk must be padded to 4 bytes")
    text = gltf.gltf_to_json(separators=(",", ":"), indent=None).encode("utf-8")
    text += b" " * ((-len(text)) % 4)
    total = 12 + 8 + len(text) + 8 + length
    try:
        with open(path, "wb") as f:
            f.write(GLB_MAGIC + struct.pack("<II", GLB_VERSION, total))
            f.write(struct.pack("<I", len(text)) + b"JSON" + text)
            f.write(struct.pack("<I", length) + b"BIN\0")
            written = 0
            for piece in pieces:
                f.write(piece)
                written += len(piece)
            f.write(b"\0" * (length - written))
    except OSError as e:
        raise InputError(f"{path}: cannot write {what} ({e.strerror})") from None
    return path
