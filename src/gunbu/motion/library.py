"""A named collection of moves: the built-in library (data files) and user libraries (.npz folders)."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
from collections.abc import Iterable
from functools import lru_cache
from importlib import resources
from importlib.util import find_spec
from pathlib import Path

import numpy as np
import scipy

from gunbu.errors import InputError
from gunbu.motion.clip import Clip, MoveTags
from gunbu.motion.graph import MoveGraph
from gunbu.motion.movestore import read_store
from gunbu.motion.movestore_table import MoveStore

# The built-in libraries by name (Library.load): the authored keyframed moves and the motion-captured
# AIST++ moves (issue 19; gunbu/data/moves/aist, built by scripts/build_move_library.py).
BUILTIN_LIBRARIES = ("keyframed", "aist")
DEFAULT_LIBRARY = "aist"  # what a show dances unless --library says otherwise


class Library:
    """Moves by name. Built-in names look like ``step_touch`` / ``step_touch_mirror``."""

    def __init__(
        self, clips: Iterable[Clip] = (), store: MoveStore | None = None, only: Iterable[str] | None = None
    ) -> None:
        self._clips: dict[str, Clip] = {}
        for c in clips:
            self._clips[c.name] = c
        # A store of captured moves decodes each clip the first time it is asked for (a library of
        # a thousand moves loads in milliseconds, and a show decodes the moves it dances).
        self._store = store
        stored = set(store.names() if store is not None else ())
        if only is not None:  # a part of the store (a style's moves): the others are not this library's
            stored &= set(only)
        self._stored = stored
        self._names = sorted(set(self._clips) | stored)
        self._graph: MoveGraph | None = None
        self._subsets: dict[tuple[str, ...], Library] = {}

    def move_graph(self) -> MoveGraph:
        """The transition network of these moves (METHOD §3.6), built on first use and kept: a library
        is not changed after it is made, so every plan of it shares one network."""
        if self._graph is None:
            self._graph = MoveGraph(self)
        return self._graph

    def without(self, names: Iterable[str]) -> Library:
        """These moves except ``names``."""
        drop = set(names)
        return self.subset(n for n in self._names if n not in drop)

    def subset(self, names: Iterable[str]) -> Library:
        """A library of only ``names`` (of this one), sharing its decoded moves and its store, so a
        style's part of the captured library is made without decoding a frame. Kept: asking for the
        same part again gives the same library (and its transition network)."""
        key = tuple(sorted(set(names)))
        missing = [n for n in key if n not in self]
        if missing:
            raise InputError(
                f"unknown move {missing[0]!r}; run 'gunbu moves --sheet moves.png' to see the library"
            )
        if key not in self._subsets:
            own = [self._clips[n] for n in key if n in self._clips]
            stored = [n for n in key if n not in self._clips]
            self._subsets[key] = Library(own, self._store if stored else None, stored)
        return self._subsets[key]

    def join_frames(self, names: list[str]) -> list[tuple[np.ndarray, np.ndarray, float]]:
        """Each move's first two and last two frames (root (4, 3), rotations (4, J, 4)) and its counts
        per frame: what the transition network compares, without decoding a stored move's other frames."""
        out: dict[str, tuple[np.ndarray, np.ndarray, float]] = {}
        stored = [n for n in names if n not in self._clips and n in self._stored]
        if stored and self._store is not None:
            root, rot, cpf = self._store.join_frames(stored)
            out.update({n: (root[k], rot[k], float(cpf[k])) for k, n in enumerate(stored)})
        for n in names:
            if n not in out:
                c = self.get(n)
                idx = [0, 1, c.n_frames - 2, c.n_frames - 1]
                out[n] = (c.root_pos[idx], c.rotations[idx], c.counts / (c.n_frames - 1))
        return [out[n] for n in names]

    def genres(self) -> list[str]:
        """The genres of the captured moves (empty for a library of authored moves)."""
        return sorted({g for n in self._names if (g := self.tags_of(n).genre) is not None})

    def names(self) -> list[str]:
        return list(self._names)

    def get(self, name: str) -> Clip:
        clip = self._clips.get(name)
        if clip is not None:
            return clip
        if self._store is not None and name in self._stored:
            clip = self._store.clip(name)
            clip.root_pos.flags.writeable = False
            clip.rotations.flags.writeable = False
            self._clips[name] = clip
            return clip
        raise InputError(f"unknown move {name!r}; run 'gunbu moves --sheet moves.png' to see the library")

    def __contains__(self, name: object) -> bool:
        return name in self._clips or name in self._stored

    def __len__(self) -> int:
        return len(self._names)

    def clips(self) -> list[Clip]:
        if (
            self._store is not None
            and len(self._stored) > len(self._names) // 4
            and len(self._clips) < len(self._names)
        ):
            self._store.decoded()  # one vectorised pass over every frame instead of one per move
        return [self.get(n) for n in self._names]

    def counts_of(self, name: str) -> int:
        """A move's length in counts, without decoding its frames."""
        return self._entry(name)[0]

    def tags_of(self, name: str) -> MoveTags:
        """A move's tags, without decoding its frames."""
        return self._entry(name)[1]

    def hits_of(self, name: str) -> tuple[float, ...]:
        """A move's hits (counts inside it), without decoding its frames."""
        return self._entry(name)[2]

    def _entry(self, name: str) -> tuple[int, MoveTags, tuple[float, ...]]:
        clip = self._clips.get(name)
        if clip is not None:
            return clip.counts, clip.tags, clip.hits
        if self._store is not None and name in self._stored:
            m = self._store.entry(name)
            return m.counts, m.tags, m.hits
        raise InputError(f"unknown move {name!r}; run 'gunbu moves --sheet moves.png' to see the library")

    def source_span(self, name: str) -> tuple[str, int, int, bool] | None:
        """Where a captured move lies in its take: (take, first frame, frames, mirrored), without
        decoding it; None for an authored or a user's move."""
        if name in self._clips or self._store is None or name not in self._stored:
            return None
        m = self._store.entry(name)
        return m.take, m.start, m.n_frames, name.endswith("_mirror")

    def contacts(self, name: str) -> np.ndarray | None:
        """Planted feet (T, 2) bool, left then right, of a captured move; None when not known."""
        if name not in self:
            self.get(name)  # the one-line unknown-move error
        if self._store is not None and name in self._stored:
            return self._store.contacts(name)
        return None

    def select(
        self,
        category: str | None = None,
        focus: str | None = None,
        counts: int | None = None,
        travels: bool | None = None,
        genre: str | None = None,
        level: str | None = None,
    ) -> list[str]:
        """Sorted names of the moves matching every given filter."""
        out = []
        for n in self._names:
            n_counts, t, _hits = self._entry(n)
            if genre is not None and t.genre != genre:
                continue
            if level is not None and t.level != level:
                continue
            if category is not None and t.category != category:
                continue
            if focus is not None and t.focus != focus:
                continue
            if counts is not None and n_counts != counts:
                continue
            if travels is not None and t.travels != travels:
                continue
            out.append(n)
        return out

    def merged(self, other: Library) -> Library:
        """This library plus ``other``; on a name clash ``other``'s move wins."""
        if other._store is None and not (set(other._names) & set(self._names)):
            # The common case (built-in + a user folder): keep this library's store undecoded.
            return Library([*self._clips.values(), *other.clips()], self._store, self._stored)
        return Library([*self.clips(), *other.clips()])

    @classmethod
    def from_dir(cls, path: str | Path) -> Library:
        """A user library: every ``*.npz`` written by ``gunbu import-bvh`` in ``path``."""
        path = Path(path)
        if not path.is_dir():
            raise InputError(
                f"{path}: the move library folder does not exist; create it with gunbu import-bvh"
            )
        files = sorted(path.glob("*.npz"))
        if not files:
            raise InputError(f"{path}: no .npz moves in the folder; create them with gunbu import-bvh")
        return cls(Clip.load_npz(f) for f in files)

    @classmethod
    def load_builtin(cls) -> Library:
        """The built-in moves (``gunbu/data/moves``) plus their mirrored variants."""
        return _builtin()

    @classmethod
    def vocabulary(cls, name: str = DEFAULT_LIBRARY) -> Library:
        """The moves a show of built-in library ``name`` dances: for ``aist`` the captured moves with
        their mirrors plus the keyframed finishing poses (the captured takes end mid-dance); for
        ``keyframed`` the keyframed library. Loaded once per process."""
        if name not in BUILTIN_LIBRARIES:
            raise InputError(
                f"unknown move library {name!r}; the built-in ones are {', '.join(BUILTIN_LIBRARIES)}"
            )
        return _vocabulary(name)

    @classmethod
    def load(cls, name: str = "keyframed", mirrors: bool = False) -> Library:
        """A built-in library by name (``BUILTIN_LIBRARIES``).

        ``keyframed``: the authored moves and their mirrors (:meth:`load_builtin`). ``aist``: the
        motion-captured AIST++ moves (``gunbu/data/moves/aist``, CC BY 4.0, see its ATTRIBUTION.md);
        with ``mirrors`` also ``<name>_mirror`` for every mirrorable move. Loaded once per process.
        """
        if name == "keyframed":
            return _builtin()
        if name == "aist":
            return _aist(bool(mirrors))
        raise InputError(
            f"unknown move library {name!r}; the built-in ones are {', '.join(BUILTIN_LIBRARIES)}"
        )


# -- the built library, cached on disk ---------------------------------------------------------------
# Building the moves (keys, PCHIP, leg IK for ~100 clips) costs a third of a second of every
# ``gunbu generate``; the result depends only on the move data files and the code that builds them,
# so it is kept in the user's cache folder under a hash of exactly those files: editing a data file
# (or the builder) changes the key, and the moves are built again. GUNBU_NO_CACHE=1 turns it off.
CACHE_FORMAT = "gunbu.builtin-moves/1"
_BUILDER_MODULES = ("builder", "clip", "ik", "skeleton", "library")


def cache_dir() -> Path:
    """``$XDG_CACHE_HOME/gunbu`` (``~/.cache/gunbu`` by default)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "gunbu"


def builtin_key(data_dir: Path | None = None) -> str:
    """SHA-256 over the move data files (names and bytes) and the source of the modules that build them.

    The modules are found, not imported: a cache hit never loads the builder (nor scipy.interpolate).
    """
    # The libraries' versions too: their interpolation and rotation code shapes the frames.
    h = hashlib.sha256(f"{CACHE_FORMAT}\0numpy {np.__version__}\0scipy {scipy.__version__}".encode())
    moves = Path(data_dir) if data_dir is not None else Path(str(resources.files("gunbu") / "data" / "moves"))
    files = sorted(moves.glob("*.toml"))
    for m in _BUILDER_MODULES:
        spec = find_spec(f"gunbu.motion.{m}")
        if spec is None or spec.origin is None:
            raise OSError(f"cannot find the source of gunbu.motion.{m}")
        files.append(Path(spec.origin))
    for f in files:
        data = f.read_bytes()
        h.update(f"{f.name}\0{len(data)}\0".encode())
        h.update(data)
    return h.hexdigest()


def _save_clips(path: Path, clips: list[Clip]) -> None:
    meta = [
        {
            "name": c.name,
            "fps": c.fps,
            "counts": c.counts,
            "tempo_bpm": c.tempo_bpm,
            "hits": list(c.hits),
            "tags": c.tags.to_dict(),
        }
        for c in clips
    ]
    arrays = {f"root_{i}": c.root_pos for i, c in enumerate(clips)}
    arrays.update({f"rot_{i}": c.rotations for i, c in enumerate(clips)})
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        with open(tmp, "wb") as f:
            # numpy's stub matches **arrays against savez's allow_pickle keyword too
            np.savez(f, meta=np.array(json.dumps({"format": CACHE_FORMAT, "clips": meta})), **arrays)  # type: ignore[arg-type]
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _load_clips(path: Path) -> list[Clip]:
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        if meta.get("format") != CACHE_FORMAT:
            raise ValueError("not a move cache")
        return [
            Clip(
                name=m["name"],
                root_pos=z[f"root_{i}"],
                rotations=z[f"rot_{i}"],
                fps=m["fps"],
                counts=m["counts"],
                tempo_bpm=m["tempo_bpm"],
                tags=MoveTags.from_dict(m["tags"]),
                hits=tuple(m["hits"]),
            )
            for i, m in enumerate(meta["clips"])
        ]


def _built_clips() -> list[Clip]:
    def build() -> list[Clip]:
        # The builder loads scipy.interpolate and the move data (0.3 s): only on a cache miss.
        from gunbu.motion.builder import build_builtin_clips

        return build_builtin_clips()

    if os.environ.get("GUNBU_NO_CACHE"):
        return build()
    try:
        path = cache_dir() / f"builtin-moves-{builtin_key()[:24]}.npz"
    except OSError:
        return build()
    if path.is_file():
        try:
            clips = _load_clips(path)
        except Exception:  # noqa: BLE001 - a damaged or foreign cache file is rebuilt, never trusted
            pass
        else:
            with contextlib.suppress(OSError):
                os.utime(path)  # in use: the pruning of other installations keeps the recent ones
            return clips
    clips = build()
    try:
        _save_clips(path, clips)
        _prune(path)
    except OSError:
        pass  # a read-only home still works, only without the cache
    return clips


# Caches of other data or code are kept, the most recent few: two installations sharing one cache
# folder (two virtual environments, two checkouts) would otherwise delete each other's cache on every
# run and rebuild the moves each time (1.5 s of CPU per generate measured on a shared machine).
KEEP_CACHES = 4


def _prune(path: Path) -> None:
    """Delete the oldest move caches beside ``path``, keeping ``KEEP_CACHES`` (``path`` among them)."""
    others = [p for p in path.parent.glob("builtin-moves-*.npz") if p != path]
    others.sort(key=lambda p: p.stat().st_mtime, reverse=True)
    for old in others[KEEP_CACHES - 1 :]:
        old.unlink(missing_ok=True)


@lru_cache(maxsize=1)
def _builtin() -> Library:
    # Clips are immutable, so one library is shared by every caller in the process.
    clips = _built_clips()
    for clip in clips:
        # Shared by every caller: make the arrays read-only so nobody edits the library by accident.
        clip.root_pos.flags.writeable = False
        clip.rotations.flags.writeable = False
    return Library(clips)


def aist_store_dir() -> Path:
    """Where the AIST++ move store ships inside the package."""
    return Path(str(resources.files("gunbu") / "data" / "moves" / "aist"))


@lru_cache(maxsize=2)
def _aist(mirrors: bool) -> Library:
    return Library(store=read_store(aist_store_dir(), mirrors=mirrors))


@lru_cache(maxsize=2)
def _vocabulary(name: str) -> Library:
    if name == "keyframed":
        return _builtin()
    keyframed = _builtin()
    finishes = keyframed.subset(n for n in keyframed.names() if keyframed.tags_of(n).finish)
    return _aist(True).merged(finishes)
