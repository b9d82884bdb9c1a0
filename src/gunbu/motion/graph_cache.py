"""The transition network's weights kept on disk (issue 16).

Building the weights of a style's moves (about 1,500 captured moves: forward kinematics of their
join frames and two 1,500 x 1,500 distance matrices) took 0.43 s of CPU of every ``gunbu generate``.
They depend only on the moves' join frames, energies and styles, the skeleton and the code that
computes them, so they are kept in the user's cache folder under a SHA-256 of exactly those: a
changed library (another move, another frame, another tag) or changed code gives another key and the
weights are computed again. ``GUNBU_NO_CACHE=1`` turns it off; a damaged file is recomputed.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
from collections.abc import Callable
from importlib.util import find_spec
from pathlib import Path

import numpy as np
import scipy

from gunbu.motion.skeleton import Skeleton

CACHE_FORMAT = "gunbu.move-graph/1"
KEEP_CACHES = 4  # the networks of the styles used last (each ~20 MB for 1,500 moves)
_SOURCES = ("graph", "graph_cache", "skeleton")


def weights_key(arrays: list[np.ndarray], styles: list[str], names: list[str], skeleton: Skeleton) -> str:
    """SHA-256 of everything the weights are computed from."""
    h = hashlib.sha256(f"{CACHE_FORMAT}\0numpy {np.__version__}\0scipy {scipy.__version__}".encode())
    for a in [*arrays, skeleton.parents, skeleton.offsets_m]:
        arr = np.ascontiguousarray(a)
        h.update(f"{arr.dtype}{arr.shape}\0".encode())
        h.update(arr.tobytes())
    for words in (styles, names, list(skeleton.joint_names)):
        h.update(("\0".join(words) + "\1").encode())
    for m in _SOURCES:
        spec = find_spec(f"gunbu.motion.{m}")
        if spec is None or spec.origin is None:
            raise OSError(f"cannot find the source of gunbu.motion.{m}")
        h.update(Path(spec.origin).read_bytes())
    return h.hexdigest()


def cached_weights(key_of: Callable[[], str], n: int, compute: Callable[[], np.ndarray]) -> np.ndarray:
    """The (n, n) weights from the cache, else ``compute()`` (then kept for the next run)."""
    if os.environ.get("GUNBU_NO_CACHE"):
        return compute()
    from gunbu.motion.library import cache_dir

    try:
        path = cache_dir() / f"move-graph-{key_of()[:24]}.npy"
    except OSError:
        return compute()
    if path.is_file():
        try:
            w = np.load(path, allow_pickle=False)
        except Exception:  # noqa: BLE001 - a damaged or foreign cache file is recomputed, never trusted
            w = None
        if w is not None and w.shape == (n, n) and w.dtype == np.float64:
            with contextlib.suppress(OSError):
                os.utime(path)  # in use: pruning keeps the most recent
            return np.asarray(w)
    w = compute()
    with contextlib.suppress(OSError):  # a read-only home still works, only without the cache
        _save(path, w)
    return w


def _save(path: Path, w: np.ndarray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        with open(tmp, "wb") as f:
            np.save(f, w, allow_pickle=False)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    others = sorted(
        (p for p in path.parent.glob("move-graph-*.npy") if p != path),
        key=lambda p: p.stat().st_mtime,
        reverse=True,
    )
    for old in others[KEEP_CACHES - 1 :]:
        old.unlink(missing_ok=True)
