"""Every bad argument is refused before any work (issue 17): one ``gunbu: error:`` line, exit 2."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from gunbu.cli import main
from gunbu.demo import write_demo_song


@pytest.fixture(scope="module")
def song(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_demo_song("paper1", tmp_path_factory.mktemp("song") / "paper1.mid")


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--seed", "-1"], "--seed: must be from 0 to 4294967295"),
        (["--seed", str(2**32)], "--seed: must be from 0"),
        (["--seed", "1.5"], "--seed: expected a whole number"),
        (["--out", ""], "--out: is empty"),
        (["--out", "/"], "root of the file system"),
        (["--audio-offset", "nan"], "--audio-offset must be a number"),
        (["--audio-offset", "1e9"], "--audio-offset must be a number"),
        (["--dancers", "65"], "at most 64 dancers"),
        (["--fps", "29"], "fps must be one of"),
        (["--stage", "infx8"], "--stage"),
        (["--midi", "nowhere.mid"], "no such file"),
    ],
)
def test_bad_values_are_one_line_and_exit_2_before_any_work(
    song: Path, tmp_path: Path, capfd: pytest.CaptureFixture[str], args: list[str], fragment: str
) -> None:
    t0 = time.process_time()
    code = main(["generate", str(song), "--out", str(tmp_path / "out"), *args])
    err = capfd.readouterr().err
    assert code == 2 and err.startswith("gunbu: error: ") and err.count("\n") == 1, err
    assert fragment in err, err
    assert time.process_time() - t0 < 2.0
    assert not (tmp_path / "out").exists() and list(tmp_path.iterdir()) == []


def test_out_that_is_a_file_or_under_a_file_is_refused(
    song: Path, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "f").write_text("a file")
    for out in (tmp_path / "f", tmp_path / "f" / "show"):
        assert main(["generate", str(song), "--out", str(out)]) == 2
        err = capfd.readouterr().err
        assert err.count("\n") == 1 and ("not a folder" in err or "is a file" in err), err
    assert (tmp_path / "f").read_text() == "a file"
