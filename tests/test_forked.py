"""Work written beside the show's process by a forked child (issue 16): same files, errors as usual."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from gunbu import forked
from gunbu.demo import write_demo_song
from gunbu.forked import Forked
from gunbu.pipeline import ShowOptions, generate

FAST = ShowOptions(dancers=4, seed=2, render_audio=False, no_audio=True, exports=("mmd",))


def test_the_child_returns_its_value_and_does_its_work_there(tmp_path: Path) -> None:
    marker = tmp_path / "pid"

    def work() -> dict[str, int]:
        marker.write_text(str(os.getpid()))
        return {"n": 3}

    job = Forked(work)
    assert job.pid is not None  # a test process has no other thread
    assert job.result() == {"n": 3}
    assert int(marker.read_text()) != os.getpid()


def test_a_failing_child_leaves_the_work_and_its_error_to_this_process() -> None:
    calls: list[int] = []

    def work() -> None:
        calls.append(os.getpid())
        raise ValueError("bad")

    job = Forked(work)
    with pytest.raises(ValueError, match="bad"):
        job.result()
    assert calls == [os.getpid()]  # the child's own call was in its copy of the list


def test_cancel_stops_the_child() -> None:
    job = Forked(lambda: __import__("time").sleep(30))
    pid = job.pid
    job.cancel()
    assert job.pid is None and pid is not None
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, 0)


def test_a_show_forked_and_one_not_have_the_same_bytes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    song = write_demo_song("paper1", tmp_path / "paper1.mid")
    a = generate(song, tmp_path / "a", FAST)
    monkeypatch.setattr(forked, "FORK_ALLOWED", False)
    b = generate(song, tmp_path / "b", FAST)
    names = sorted(p.relative_to(a).as_posix() for p in a.rglob("*") if p.is_file())
    assert "dancers/01.bvh" in names and "lights.qxw" in names and "camera.vmd" in names
    assert names == sorted(p.relative_to(b).as_posix() for p in b.rglob("*") if p.is_file())
    for name in names:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
