"""The output folder of a run (issue 17): which folders are earlier Gunbu shows, the lock that keeps
two runs out of one folder, the leftovers of killed runs, and moving a finished show into place.

A run writes into a temporary folder ``.<name>.tmp-XXXXXXXX`` beside the destination and moves it into
place only when every step succeeded. The names Gunbu writes into a show folder are listed here and
nowhere else (:func:`is_gunbu_name`); a destination is replaced whole only when it is an earlier show
(a ``show.json`` of format ``gunbu.show/1`` and nothing but those names) or when the user asked for it
(``--replace``). ``--force`` writes the show's files into any folder and leaves every other file alone.
"""

from __future__ import annotations

import json
import mmap
import os
import re
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from gunbu.errors import InputError
from gunbu.formats import AUDIO_SUFFIXES

SHOW_FORMAT = "gunbu.show/1"
# Every file of a show folder (README "Outputs"); build.py writes them, tests check the two agree.
SHOW_FILES = frozenset(
    {"show.json", "show.html", "scene.glb", "formations.pdf", "formations.png", "lights.csv", "counts.pdf"}
    | {"lights.qxw", "camera.vmd", "show.mp4"}
    | {f"audio{suffix}" for suffix in AUDIO_SUFFIXES}
)
DANCERS_DIR = "dancers"
_DANCER_FILE = re.compile(r"[0-9]{2}\.(bvh|vmd|vrma)|[0-9]{2}_counts\.pdf|README\.txt")
# tempfile.mkdtemp's random part: 8 of lower-case letters, digits and "_".
_TEMP_SUFFIX = r"\.tmp-[a-z0-9_]{8}"
_OLD_SUFFIX = r"\.old-[0-9]+"
_MAX_LISTED = 3  # foreign names quoted in a message
_PARSE_SHOW_BYTES = 16 * 2**20


def is_gunbu_name(relative: str) -> bool:
    """A path inside a show folder (``show.json``, ``dancers/03.bvh``, ``dancers``) that Gunbu writes."""
    parts = relative.split("/")
    if len(parts) == 1:
        return parts[0] in SHOW_FILES or parts[0] == DANCERS_DIR
    return len(parts) == 2 and parts[0] == DANCERS_DIR and bool(_DANCER_FILE.fullmatch(parts[1]))


@dataclass(frozen=True)
class FolderContents:
    """What an existing folder holds, seen from Gunbu: its own files and everything else."""

    gunbu: tuple[str, ...]  # files Gunbu writes (relative paths), the dancers folder last
    foreign: tuple[str, ...]  # entries Gunbu did not write, at the level where they are found
    blocking: tuple[str, ...]  # Gunbu's names as the wrong kind (a folder called show.json)
    is_show: bool  # an earlier show: show.json of gunbu.show/1 and nothing foreign

    @property
    def empty(self) -> bool:
        return not (self.gunbu or self.foreign or self.blocking)


def examine(folder: Path) -> FolderContents:
    """Sort the entries of ``folder`` (which exists) into Gunbu's and the others; never follows links."""
    gunbu: list[str] = []
    foreign: list[str] = []
    blocking: list[str] = []
    for entry in sorted(os.scandir(folder), key=lambda e: e.name):
        name = entry.name
        if name == DANCERS_DIR and entry.is_dir(follow_symlinks=False):
            for sub in sorted(os.scandir(entry.path), key=lambda e: e.name):
                rel = f"{DANCERS_DIR}/{sub.name}"
                ok = is_gunbu_name(rel) and sub.is_file(follow_symlinks=False)
                (gunbu if ok else foreign).append(rel)
            gunbu.append(DANCERS_DIR)
        elif name in SHOW_FILES and entry.is_file(follow_symlinks=False):
            gunbu.append(name)
        elif is_gunbu_name(name):
            blocking.append(name)
        else:
            foreign.append(name)
    is_show = not foreign and not blocking and _is_show_json(folder / "show.json")
    return FolderContents(tuple(gunbu), tuple(foreign), tuple(blocking), is_show)


def _is_show_json(path: Path) -> bool:
    """show.json is a gunbu.show/1 document: parsed when small; a long show's (hundreds of MB) is
    searched for the key Gunbu's canonical writer puts in it, without reading it into memory."""
    try:
        if path.stat().st_size <= _PARSE_SHOW_BYTES:
            with path.open("rb") as f:
                doc = json.load(f)
            return isinstance(doc, dict) and doc.get("format") == SHOW_FORMAT
        with path.open("rb") as f, mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as m:
            return m[:1] == b"{" and m.find(b'"format":"' + SHOW_FORMAT.encode() + b'"') >= 0
    except (OSError, ValueError, RecursionError):
        return False


def _listed(names: tuple[str, ...]) -> str:
    shown = ", ".join(names[:_MAX_LISTED])
    return shown + (f" and {len(names) - _MAX_LISTED} more" if len(names) > _MAX_LISTED else "")


@dataclass(frozen=True)
class Destination:
    """A checked output folder: ``path`` as given, ``real`` resolved, and how the show goes in."""

    path: Path
    real: Path
    mode: str  # "new" (absent or empty), "replace" (the whole folder) or "merge" (Gunbu's files only)
    force: bool = False
    replace: bool = False
    inputs: tuple[Path, ...] = ()

    def checked_again(self) -> Destination:
        """The same check now (under the lock, and before the move: the folder may have changed)."""
        return check_destination(self.path, self.force, self.replace, self.inputs)


def check_destination(
    out_dir: Path, force: bool = False, replace: bool = False, inputs: tuple[Path, ...] = ()
) -> Destination:
    """Refuse an output folder the show must not go into (one-line InputError), before any work."""
    mode = _mode(out_dir, force, replace, inputs)
    return Destination(out_dir, Path(mode[0]), mode[1], force, replace, inputs)


def _mode(out_dir: Path, force: bool, replace: bool, inputs: tuple[Path, ...]) -> tuple[Path, str]:
    if str(out_dir) == "":
        raise InputError("--out is empty; give the folder to write the show into")
    real = Path(os.path.abspath(out_dir))
    real = real.parent.resolve() / real.name if real.name else real
    if real.is_symlink() or real.exists():
        real = real.resolve()
    if real.parent == real:
        raise InputError(f"--out {out_dir}: is the root of the file system; give a folder for the show")
    if not real.exists():
        if real.parent.exists() and not real.parent.is_dir():
            raise InputError(f"--out {out_dir}: {real.parent} is a file, not a folder; choose another --out")
        return real, "new"
    if not real.is_dir():
        raise InputError(f"--out {out_dir}: exists and is not a folder; choose another --out")
    try:
        contents = examine(real)
    except OSError as exc:
        raise InputError(f"--out {out_dir}: cannot read the folder ({exc.strerror or exc})") from None
    holds_cwd = _contains(real, Path.cwd())
    if replace:
        _check_replace(out_dir, real, holds_cwd, inputs)
        return real, "replace"
    if contents.empty:
        return real, "merge" if holds_cwd else "new"
    if contents.is_show:
        return real, "merge" if holds_cwd else "replace"
    if contents.blocking:
        raise InputError(
            f"--out {out_dir}: {_listed(contents.blocking)} there is not a file Gunbu wrote; "
            "choose another --out, or add --replace to replace the whole folder"
        )
    if not force:
        what = "a show.json that is not a Gunbu show" if not contents.foreign else "files Gunbu did not write"
        raise InputError(
            f"--out {out_dir}: holds {what} ({_listed(contents.foreign or ('show.json',))}); choose "
            "another --out, add --force to write the show's files into it and keep the others, "
            "or --replace to replace the whole folder"
        )
    return real, "merge"


def _contains(folder: Path, path: Path) -> bool:
    try:
        path.resolve().relative_to(folder)
    except (ValueError, OSError):
        return False
    return True


def _check_replace(out_dir: Path, real: Path, holds_cwd: bool, inputs: tuple[Path, ...]) -> None:
    """--replace deletes the whole folder: never the home folder, the one you are in, or an input's."""
    if real == Path.home().resolve():
        raise InputError(f"--out {out_dir} --replace: would delete your home folder; choose another --out")
    if holds_cwd:
        raise InputError(
            f"--out {out_dir} --replace: would delete the folder you are working in; choose another --out"
        )
    for given in inputs:
        if _contains(real, given):
            raise InputError(
                f"--out {out_dir} --replace: would delete {given}, an input of this run; choose another --out"
            )


class DestinationLock:
    """An exclusive lock of one destination: the file ``.<name>.lock`` beside it, held with flock.

    A second run into the same folder fails at once; the lock file goes when the run ends (a killed
    run's stays, unlocked, and the next run takes it over and removes it).
    """

    def __init__(self, dest: Destination | Path, option: str = "--out") -> None:
        real = dest.real if isinstance(dest, Destination) else Path(os.path.abspath(dest))
        self.shown = f"{option} {dest.path if isinstance(dest, Destination) else dest}"
        self.path = real.parent / f".{real.name}.lock"
        self.fd: int | None = None

    def __enter__(self) -> DestinationLock:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()

    def acquire(self) -> None:
        import fcntl  # POSIX; Gunbu runs on Linux and macOS

        while self.fd is None:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
            except OSError as exc:
                raise InputError(f"{self.shown}: cannot write there ({exc.strerror or exc})") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                owner = os.read(fd, 32).decode("ascii", "replace").strip()
                os.close(fd)
                raise InputError(
                    f"{self.shown}: another gunbu run{f' (process {owner})' if owner else ''} "
                    "is writing this folder; wait for it to finish or choose another folder"
                ) from None
            # The file may have been removed by the run that held it just before: lock the new one.
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(self.path, follow_symlinks=False))
            except FileNotFoundError:
                same = False
            if not same:
                os.close(fd)
                continue
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode("ascii"))
            self.fd = fd

    def release(self) -> None:
        if self.fd is not None:
            self.path.unlink(missing_ok=True)  # while still holding it: see acquire
            os.close(self.fd)
            self.fd = None


def remove_leftovers(dest: Destination) -> list[Path]:
    """Temporary folders of killed runs into ``dest``; call only while holding its lock, which proves
    that their runs are gone. Only folders holding nothing but Gunbu's names are removed."""
    pattern = re.compile(re.escape(f".{dest.real.name}") + f"(?:{_TEMP_SUFFIX}|{_OLD_SUFFIX})")
    removed: list[Path] = []
    try:
        entries = list(os.scandir(dest.real.parent))
    except OSError:
        return removed
    for entry in entries:
        if not pattern.fullmatch(entry.name) or not entry.is_dir(follow_symlinks=False):
            continue
        try:
            contents = examine(Path(entry.path))
        except OSError:
            continue
        if not contents.foreign and not contents.blocking:
            shutil.rmtree(entry.path, ignore_errors=True)
            removed.append(Path(entry.path))
    return removed


@contextmanager
def show_folder(dest: Destination) -> Iterator[Path]:
    """Lock ``dest``, clear leftovers of killed runs, and give a temporary folder to write the show
    into; it is moved into place when the block ends without an error, and removed when it fails."""
    lock = DestinationLock(dest)
    try:
        dest.real.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(
            f"--out {dest.path}: cannot write the show there ({exc.strerror or exc}); choose another --out"
        ) from None
    lock.acquire()
    tmp: Path | None = None
    try:
        dest = dest.checked_again()
        remove_leftovers(dest)
        tmp = Path(tempfile.mkdtemp(prefix=f".{dest.real.name}.tmp-", dir=dest.real.parent))
        umask = os.umask(0)
        os.umask(umask)
        tmp.chmod(0o777 & ~umask)  # mkdtemp makes 0700; the show folder is an ordinary folder
        yield tmp
        _move_into_place(tmp, dest)
    except BaseException:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        raise
    finally:
        lock.release()


def _move_into_place(tmp: Path, dest: Destination) -> None:
    dest = dest.checked_again()
    out = dest.real
    if dest.mode == "merge":
        _merge(tmp, out)
    elif out.exists():
        old = out.with_name(f".{out.name}.old-{os.getpid()}")
        out.rename(old)
        tmp.rename(out)
        shutil.rmtree(old, ignore_errors=True)
    else:
        tmp.rename(out)


def _merge(tmp: Path, out: Path) -> None:
    """The new show's files into ``out``; Gunbu's files of an earlier show there that the new one
    does not have go (so the folder holds one show); nothing else is touched."""
    out.mkdir(exist_ok=True)
    new = examine(tmp)
    old = examine(out) if out.exists() else None
    for rel in old.gunbu if old else ():
        if rel != DANCERS_DIR and rel not in new.gunbu:
            (out / rel).unlink(missing_ok=True)
    for rel in new.gunbu:
        if rel == DANCERS_DIR:
            (out / DANCERS_DIR).mkdir(exist_ok=True)
    for rel in new.gunbu:
        if rel != DANCERS_DIR:
            os.replace(tmp / rel, out / rel)
    dancers = out / DANCERS_DIR
    if dancers.is_dir() and not any(dancers.iterdir()):
        dancers.rmdir()
    shutil.rmtree(tmp, ignore_errors=True)
