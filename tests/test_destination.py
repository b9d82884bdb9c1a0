"""The output folder (issue 17): a user's files are never lost, two runs never share a folder, and a
killed run's temporary folder goes on the next run."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gunbu.demo import write_demo_song
from gunbu.destination import (
    Destination,
    DestinationLock,
    check_destination,
    examine,
    is_gunbu_name,
    remove_leftovers,
    show_folder,
)
from gunbu.errors import InputError
from gunbu.pipeline import ShowOptions, generate

FAST = ShowOptions(dancers=3, seed=0, render_audio=False, no_audio=True)


@pytest.fixture(scope="module")
def song(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_demo_song("paper1", tmp_path_factory.mktemp("song") / "paper1.mid")


def user_folder(root: Path) -> Path:
    """The folder of the issue: a show.json that is not Gunbu's, a thesis and a photo."""
    folder = root / "mine"
    (folder / "photos").mkdir(parents=True)
    (folder / "show.json").write_text('{"not": "gunbu"}')
    (folder / "thesis.txt").write_text("four years of work")
    (folder / "photos" / "a.jpg").write_bytes(b"\xff\xd8 a photo")
    return folder


def write(dest: Destination, dancers: int, audio: bool = True) -> None:
    """What a run writes, without running one: the files of a show for ``dancers`` dancers."""
    with show_folder(dest) as tmp:
        (tmp / "show.json").write_text('{"format": "gunbu.show/1"}')
        (tmp / "scene.glb").write_bytes(b"glTF")
        if audio:
            (tmp / "audio.mp3").write_bytes(b"ID3")
        (tmp / "dancers").mkdir()
        for k in range(dancers):
            (tmp / "dancers" / f"{k + 1:02d}.bvh").write_text("HIERARCHY")


def names(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def test_the_names_gunbu_writes() -> None:
    for name in (
        "show.json",
        "scene.glb",
        "show.html",
        "lights.csv",
        "audio.mp3",
        "dancers",
        "dancers/07.bvh",
    ):
        assert is_gunbu_name(name), name
    for name in ("thesis.txt", "photos", "dancers/notes.txt", "dancers/7.bvh", "audio.txt", "x/show.json"):
        assert not is_gunbu_name(name), name


def test_every_file_of_a_generated_show_is_a_name_gunbu_writes(song: Path, tmp_path: Path) -> None:
    out = generate(song, tmp_path / "show", ShowOptions(dancers=3, render_audio=False))
    contents = examine(out)
    assert contents.is_show and not contents.foreign and not contents.blocking
    assert {"show.json", "show.html", "scene.glb", "formations.pdf", "lights.csv"} <= set(contents.gunbu)


def test_a_folder_that_is_not_a_show_is_refused_and_kept(song: Path, tmp_path: Path) -> None:
    folder = user_folder(tmp_path)
    with pytest.raises(InputError, match="files Gunbu did not write .*--force.*--replace"):
        generate(song, folder, FAST)
    assert (folder / "show.json").read_text() == '{"not": "gunbu"}'
    assert (folder / "thesis.txt").read_text() == "four years of work"
    assert (folder / "photos" / "a.jpg").read_bytes() == b"\xff\xd8 a photo"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]  # no lock, no temporary folder


def test_only_gunbu_names_but_a_foreign_show_json_is_refused(song: Path, tmp_path: Path) -> None:
    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "show.json").write_text('{"format": "someone.else/2"}')
    with pytest.raises(InputError, match="a show.json that is not a Gunbu show"):
        generate(song, tmp_path / "x", FAST)


def test_force_writes_the_show_and_keeps_every_other_file(song: Path, tmp_path: Path) -> None:
    folder = user_folder(tmp_path)
    generate(song, folder, ShowOptions(dancers=3, render_audio=False, no_audio=True, force=True))
    assert (folder / "thesis.txt").read_text() == "four years of work"
    assert (folder / "photos" / "a.jpg").read_bytes() == b"\xff\xd8 a photo"
    assert json.loads((folder / "show.json").read_text())["format"] == "gunbu.show/1"
    assert sorted(p.name for p in (folder / "dancers").iterdir()) == ["01.bvh", "02.bvh", "03.bvh"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]


def test_force_again_with_fewer_dancers_leaves_one_show_and_the_user_files(tmp_path: Path) -> None:
    folder = user_folder(tmp_path)
    (folder / "dancers").mkdir()
    (folder / "dancers" / "notes.txt").write_text("who is who")
    write(check_destination(folder, force=True), dancers=3)
    write(check_destination(folder, force=True), dancers=2, audio=False)
    assert names(folder) == [
        "dancers", "dancers/01.bvh", "dancers/02.bvh", "dancers/notes.txt",
        "photos", "photos/a.jpg", "scene.glb", "show.json", "thesis.txt",
    ]  # fmt: skip
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]


def test_replace_replaces_the_whole_folder(tmp_path: Path) -> None:
    folder = user_folder(tmp_path)
    write(check_destination(folder, replace=True), dancers=1)
    assert names(folder) == ["audio.mp3", "dancers", "dancers/01.bvh", "scene.glb", "show.json"]
    assert examine(folder).is_show


def test_an_earlier_show_is_replaced_without_asking(tmp_path: Path) -> None:
    write(check_destination(tmp_path / "show"), dancers=4)
    dest = check_destination(tmp_path / "show")
    assert dest.mode == "replace"
    write(dest, dancers=2, audio=False)
    assert names(tmp_path / "show") == [
        "dancers",
        "dancers/01.bvh",
        "dancers/02.bvh",
        "scene.glb",
        "show.json",
    ]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["show"]


def test_an_earlier_show_with_a_user_file_needs_force(tmp_path: Path) -> None:
    write(check_destination(tmp_path / "show"), dancers=2)
    (tmp_path / "show" / "notes.txt").write_text("rehearsal notes")
    with pytest.raises(InputError, match=r"notes\.txt"):
        check_destination(tmp_path / "show")
    write(check_destination(tmp_path / "show", force=True), dancers=1)
    assert (tmp_path / "show" / "notes.txt").read_text() == "rehearsal notes"


def test_a_folder_that_changes_during_the_run_is_checked_again(tmp_path: Path) -> None:
    dest = check_destination(tmp_path / "show")
    with pytest.raises(InputError, match="files Gunbu did not write"):
        with show_folder(dest) as tmp:
            (tmp / "show.json").write_text('{"format": "gunbu.show/1"}')
            (tmp_path / "show").mkdir()
            (tmp_path / "show" / "thesis.txt").write_text("written meanwhile")
    assert names(tmp_path) == ["show", "show/thesis.txt"]


def test_out_dot_inside_a_show_folder_rewrites_it_in_place(
    song: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    write(check_destination(tmp_path / "show"), dancers=3)
    monkeypatch.chdir(tmp_path / "show")
    dest = check_destination(Path("."))
    assert dest.mode == "merge"  # the folder you are in is not renamed away
    write(dest, dancers=2)
    assert names(tmp_path) == [
        "show", "show/audio.mp3", "show/dancers", "show/dancers/01.bvh", "show/dancers/02.bvh",
        "show/scene.glb", "show/show.json",
    ]  # fmt: skip


def test_replace_refuses_the_folder_you_are_in_and_an_input_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = user_folder(tmp_path)
    monkeypatch.chdir(folder)
    with pytest.raises(InputError, match="folder you are working in"):
        check_destination(Path("."), replace=True)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(InputError, match="an input of this run"):
        check_destination(folder, replace=True, inputs=(folder / "thesis.txt",))
    with pytest.raises(InputError, match="root of the file system"):
        check_destination(Path("/"), replace=True)


def test_a_folder_named_like_a_gunbu_file_blocks_even_force(tmp_path: Path) -> None:
    (tmp_path / "x" / "show.json").mkdir(parents=True)
    with pytest.raises(InputError, match="--replace"):
        check_destination(tmp_path / "x", force=True)


def test_a_second_lock_of_one_destination_fails_at_once(tmp_path: Path) -> None:
    dest = check_destination(tmp_path / "show")
    first = DestinationLock(dest)
    first.acquire()
    t0 = time.monotonic()
    with pytest.raises(InputError, match=rf"another gunbu run \(process {os.getpid()}\) is writing"):
        DestinationLock(dest).acquire()
    assert time.monotonic() - t0 < 1.0
    first.release()
    assert list(tmp_path.iterdir()) == []  # the lock file goes with the lock
    again = DestinationLock(dest)
    again.acquire()
    again.release()


def test_leftovers_with_only_gunbu_files_are_removed_and_others_kept(tmp_path: Path) -> None:
    dead = tmp_path / ".show.tmp-ab12_xyz"
    (dead / "dancers").mkdir(parents=True)
    (dead / "scene.glb").write_bytes(b"glTF")
    (dead / "dancers" / "01.bvh").write_text("HIERARCHY")
    empty = tmp_path / ".show.tmp-00000000"
    empty.mkdir()
    old = tmp_path / ".show.old-12345"
    old.mkdir()
    users = tmp_path / ".show.tmp-zzzzzzzz"
    users.mkdir()
    (users / "thesis.txt").write_text("mine")
    other = tmp_path / ".other.tmp-abcdefgh"
    other.mkdir()
    removed = remove_leftovers(check_destination(tmp_path / "show"))
    assert sorted(p.name for p in removed) == [".show.old-12345", ".show.tmp-00000000", ".show.tmp-ab12_xyz"]
    assert users.exists() and other.exists()


def _gunbu(*args: str) -> list[str]:
    return [
        sys.executable,
        "-c",
        "import sys; from gunbu.cli import main; sys.exit(main(sys.argv[1:]))",
        *args,
    ]


def test_kill_9_then_a_second_run_leaves_no_temporary_folder(tmp_path: Path) -> None:
    song = write_demo_song("long", tmp_path / "long.mid")  # 3 minutes: the first run is still working
    out = tmp_path / "show"
    cmd = ["generate", str(song), "--dancers", "2", "--out", str(out), "--no-audio", "--lights", "off", "-q"]
    proc = subprocess.Popen(_gunbu(*cmd), stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while not list(tmp_path.glob(".show.tmp-*")) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert list(tmp_path.glob(".show.tmp-*")), "the run never started writing"
        # A second run while the first works: refused at once, one line, the first one's folder kept.
        second = subprocess.run(_gunbu(*cmd), capture_output=True, text=True, timeout=60)
        assert proc.poll() is None, "the first run ended before the second tried"
        assert second.returncode == 2
        assert second.stderr.count("\n") == 1 and "another gunbu run" in second.stderr
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert list(tmp_path.glob(".show.tmp-*")) and not out.exists()
    third = subprocess.run(_gunbu(*cmd), capture_output=True, text=True, timeout=300)
    assert third.returncode == 0, third.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long.mid", "show"]


def test_a_long_show_json_is_recognised_without_parsing_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import gunbu.destination as destination

    monkeypatch.setattr(destination, "_PARSE_SHOW_BYTES", 10)
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "show.json").write_text('{"counts":[1,2,3],"format":"gunbu.show/1","moves":[]}\n')
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "show.json").write_text('{"counts":[1,2,3],"format":"other/1","moves":[]}\n')
    assert examine(tmp_path / "a").is_show and not examine(tmp_path / "b").is_show
