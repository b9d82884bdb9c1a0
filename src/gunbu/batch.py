"""``gunbu batch``: the shows of many songs, one Ray task per song (issue 16; ``pip install 'gunbu[batch]'``).

A local Ray is started on this machine unless ``--address`` names an existing cluster. Each song's
show goes to ``DIR/<song name>/``; ``DIR/manifest.json`` (``gunbu.batch/1``,
``schemas/batch.schema.json``, ``docs/BATCH_FORMAT.md``) records every finished song and is replaced
atomically after each one, so it is consistent whenever the run stops. A rerun skips the songs whose
show is there and was made from the same song file, options and Gunbu (the entry's ``key``).
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Iterable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from gunbu.about import version_text
from gunbu.errors import GunbuError, InputError
from gunbu.options import ShowOptions
from gunbu.progress import Progress

FORMAT = "gunbu.batch/1"
MANIFEST = "manifest.json"
RAY_HINT = "gunbu batch runs on Ray: pip install 'gunbu[batch]'"


@dataclass(frozen=True)
class Song:
    path: Path  # as given (relative paths are taken from where the command runs, or the --list's folder)
    out: str  # its folder inside DIR


def read_song_list(list_file: Path) -> list[Path]:
    """One song path a line; blank lines and ``#`` comments skipped; relative to the list's folder."""
    try:
        lines = Path(list_file).read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"--list {list_file}: cannot read the song list ({e.__class__.__name__})") from None
    base = Path(list_file).parent
    paths = [line.strip() for line in lines if line.strip() and not line.lstrip().startswith("#")]
    return [p if p.is_absolute() else base / p for p in map(Path, paths)]


def plan_songs(paths: Iterable[Path]) -> list[Song]:
    """Each song's output folder: its file name without the suffix, ``-2``, ``-3`` … when repeated."""
    songs: list[Song] = []
    used: set[str] = set()
    for p in paths:
        name, k = p.stem or "song", 1
        while (name if k == 1 else f"{name}-{k}") in used:
            k += 1
        out = name if k == 1 else f"{name}-{k}"
        used.add(out)
        songs.append(Song(Path(p), out))
    return songs


def options_dict(opts: ShowOptions) -> dict[str, Any]:
    """The options that shape a show, as JSON values (the manifest's ``options``)."""
    d = asdict(opts)
    d = {k: (str(v) if isinstance(v, Path) else v) for k, v in d.items()}
    d["stage"] = list(opts.stage) if opts.stage is not None else None
    return d


def song_key(song: Path, opts: ShowOptions) -> str:
    """SHA-256 over the song file's bytes, the options and the Gunbu version and data: what a show is made from."""
    h = hashlib.sha256()
    try:
        with open(song, "rb") as f:
            for chunk in iter(lambda: f.read(1 << 20), b""):
                h.update(chunk)
    except OSError:
        h.update(b"unreadable")
    h.update(json.dumps(options_dict(opts), sort_keys=True).encode())
    h.update(version_text().encode())
    return h.hexdigest()


def load_manifest(folder: Path) -> dict[str, Any]:
    """The manifest in ``folder`` (a fresh one when there is none); InputError when it is not ours."""
    path = folder / MANIFEST
    if not path.exists():
        return {"format": FORMAT, "songs": []}
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        raise InputError(f"{path}: not a readable gunbu batch manifest; choose another --out") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or not isinstance(doc.get("songs"), list):
        raise InputError(f"{path}: not a {FORMAT} manifest; choose another --out")
    return doc


def write_manifest(folder: Path, doc: dict[str, Any]) -> None:
    """Replace ``folder/manifest.json`` atomically (a temporary file renamed over it)."""
    fd, tmp = tempfile.mkstemp(prefix=".manifest.", suffix=".json", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(doc, f, indent=2, sort_keys=False)
            f.write("\n")
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; the manifest is an ordinary file
        os.replace(tmp, folder / MANIFEST)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def run_song(song: str, out: str, opts: dict[str, Any]) -> dict[str, Any]:
    """One song's show (the Ray task, also run in-process by tests): the manifest fields it knows."""
    # The show pipeline (2 s to import) is loaded by the process that runs a song, not by the CLI.
    import gunbu.build  # noqa: F401
    from gunbu import forked
    from gunbu.export import sheet_file
    from gunbu.pipeline import generate

    # A Ray worker is a long-lived process: the formation sheet is drawn here (matplotlib is
    # imported once per worker) rather than in a second process spawned for every song.
    sheet_file.IN_SECOND_PROCESS = False
    d = dict(opts)
    d["stage"] = tuple(d["stage"]) if d.get("stage") else None
    for k in ("library_dir", "audio", "midi"):
        d[k] = _path(d.get(k))
    options = ShowOptions(**d)
    t0 = time.perf_counter()
    could_fork, forked.FORK_ALLOWED = forked.FORK_ALLOWED, False  # a Ray worker's gRPC threads
    try:
        generate(Path(song), Path(out), options, Progress(quiet=True))
        status, error = "ok", None
    except GunbuError as e:
        status, error = "failed", str(e)
    except Exception as e:  # a bug: reported for this song, the others go on
        status, error = "failed", f"internal error: {type(e).__name__}: {' '.join(str(e).split())[:300]}"
    finally:
        forked.FORK_ALLOWED = could_fork
    return {"status": status, "seconds": round(time.perf_counter() - t0, 3), "error": error}


def _path(value: object) -> Path | None:
    return Path(str(value)) if value is not None else None


class Batch:
    """The songs still to make, the manifest, and its updates as results arrive."""

    def __init__(self, songs: list[Song], out_dir: Path, opts: ShowOptions) -> None:
        self.out_dir, self.opts = out_dir, opts
        old = load_manifest(out_dir)
        self.doc: dict[str, Any] = {"format": FORMAT, "options": options_dict(opts), "songs": old["songs"]}
        self.entries: dict[str, dict[str, Any]] = {e.get("out"): e for e in self.doc["songs"]}
        self.keys = {s.out: song_key(s.path, opts) for s in songs}
        self.todo = [s for s in songs if not self.done_before(s)]
        self.skipped = len(songs) - len(self.todo)
        self.failed = 0

    def done_before(self, song: Song) -> bool:
        e = self.entries.get(song.out)
        return (
            e is not None
            and e.get("status") == "ok"
            and e.get("key") == self.keys[song.out]
            and (self.out_dir / song.out / "show.json").is_file()
        )

    def record(self, song: Song, result: dict[str, Any]) -> None:
        entry = {"song": str(song.path), "out": song.out, **result, "key": self.keys[song.out]}
        self.entries[song.out] = entry
        self.doc["songs"] = sorted(self.entries.values(), key=lambda e: str(e.get("out")))
        self.failed += result["status"] != "ok"
        write_manifest(self.out_dir, self.doc)

    def clean_unfinished(self, songs: Iterable[Song]) -> None:
        """Remove the temporary folders a stopped task may have left (``generate`` writes into
        ``.<name>.tmp-*`` beside the show and renames it when done)."""
        for s in songs:
            for tmp in self.out_dir.glob(f".{s.out}.tmp-*"):
                shutil.rmtree(tmp, ignore_errors=True)


def start_ray(address: str | None, workers: int | None) -> Any:
    try:
        import ray  # the optional dependency of gunbu[batch], loaded only to run a batch
    except ImportError:
        raise InputError(RAY_HINT) from None
    kw: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False, "logging_level": "error"}
    try:
        if address:
            ray.init(address=address, **kw)
        else:
            ray.init(num_cpus=workers or os.cpu_count() or 1, **kw)
    except (ConnectionError, RuntimeError, ValueError) as e:
        raise InputError(
            f"--address {address}: cannot join the Ray cluster ({e})" if address else str(e)
        ) from None
    return ray


def run_batch(
    songs: list[Song],
    out_dir: Path,
    opts: ShowOptions,
    progress: Progress,
    address: str | None = None,
    workers: int | None = None,
) -> Batch:
    """Make every song's show into ``out_dir`` on Ray; return the batch (its manifest is written)."""
    if not songs:
        raise InputError("no songs to make: give song files or a --list")
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise InputError(f"{out_dir}: cannot write there ({e.strerror or e}); choose another --out") from None
    batch = Batch(songs, out_dir.resolve(), opts)
    write_manifest(batch.out_dir, batch.doc)
    if batch.skipped:
        progress.info(f"{batch.skipped} of {len(songs)} songs already made with these options: skipped")
    if not batch.todo:
        return batch
    ray = start_ray(address, workers)
    try:
        _dispatch(ray, batch, progress, workers)
    finally:
        ray.shutdown()
    return batch


def _dispatch(ray: Any, batch: Batch, progress: Progress, workers: int | None) -> None:
    from tqdm import tqdm  # with ray, of gunbu[batch]

    # No tqdm monitor thread (it only tunes a bar that updates rarely; ours moves once a song): a
    # thread left running in the process would stop gunbu.forked from forking later in it.
    tqdm.monitor_interval = 0
    task = ray.remote(num_cpus=1, max_retries=0)(run_song)
    opts = options_dict(batch.opts)
    # At most this many tasks in flight, so a cluster's queue does not hold the whole catalogue.
    window = max(1, 2 * (workers or int(ray.cluster_resources().get("CPU", 1))))
    waiting = list(batch.todo)
    running: dict[Any, Song] = {}
    bar = tqdm(
        total=len(batch.todo), unit="song", disable=progress.quiet, file=sys.stderr, dynamic_ncols=True
    )
    try:
        while waiting or running:
            while waiting and len(running) < window:
                s = waiting.pop(0)
                song = s.path if s.path.is_absolute() else s.path.resolve()
                running[task.remote(str(song), str(batch.out_dir / s.out), opts)] = s
            ready, _ = ray.wait(list(running), num_returns=1, timeout=1.0)
            for ref in ready:
                s = running.pop(ref)
                try:
                    result = ray.get(ref)
                except Exception as e:  # the worker died (out of memory, killed): this song only
                    result = {"status": "failed", "seconds": None, "error": f"task lost: {type(e).__name__}"}
                batch.record(s, result)
                bar.update(1)
                bar.set_postfix_str(f"{batch.failed} failed" if batch.failed else s.out)
    except KeyboardInterrupt:
        for ref in running:
            ray.cancel(ref, force=True)
        batch.clean_unfinished(running.values())
        bar.close()
        raise
    bar.close()


def summary(batch: Batch) -> str:
    ok = sum(e.get("status") == "ok" for e in batch.doc["songs"])
    return (
        f"{ok} shows made, {batch.failed} failed, {batch.skipped} skipped; "
        f"manifest: {batch.out_dir / MANIFEST}"
    )
