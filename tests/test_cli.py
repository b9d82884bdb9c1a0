"""The command-line contract of DESIGN.md: help, version, one-line errors with exit status 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from gunbu.cli import main


def run_cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "gunbu", *args], capture_output=True, text=True, cwd=cwd, timeout=300
    )


def assert_one_line_error(proc: subprocess.CompletedProcess[str]) -> None:
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("gunbu: error: ")
    assert "Traceback" not in proc.stderr


def test_help_lists_subcommands_and_examples(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for command in ("analyze", "generate", "demo", "formations", "moves", "import-bvh", "evaluate"):
        assert command in out
    assert "examples:" in out and "gunbu generate song.mid --dancers 7" in out


@pytest.mark.parametrize("command", ["generate", "formations"])
def test_the_stage_size_the_help_gives_is_the_stage_default(
    command: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from gunbu.stage import Stage

    with pytest.raises(SystemExit):
        main([command, "--help"])
    default = f"{Stage().width_m:g}x{Stage().depth_m:g}"
    assert f"(default {default})" in " ".join(capsys.readouterr().out.split())


def test_version_prints_package_version(capsys: pytest.CaptureFixture[str]) -> None:
    from gunbu import __version__

    with pytest.raises(SystemExit):
        main(["--version"])
    assert capsys.readouterr().out.splitlines()[0] == f"gunbu {__version__}"


def test_version_names_the_data_versions(capsys: pytest.CaptureFixture[str]) -> None:
    from gunbu.motion.builder import load_specs
    from gunbu.motion.library import aist_store_dir
    from gunbu.motion.movestore import read_store
    from gunbu.show import FORMAT

    with pytest.raises(SystemExit):
        main(["--version"])
    out = capsys.readouterr().out
    assert FORMAT in out and "gunbu.music/1" in out
    assert f"{len(load_specs())} built-in moves" in out
    assert f"{len(read_store(aist_store_dir()).moves)} AIST++ moves (gunbu.move-store/1)" in out


def _demo(*options: str, out: Path) -> list[str]:
    return [
        "demo",
        "--song",
        "paper1",
        "--dancers",
        "2",
        "--no-audio",
        "--lights",
        "off",
        "--out",
        str(out),
        *options,
    ]


def test_quiet_and_verbose_are_accepted_after_the_command_too(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main([*_demo("--quiet", out=tmp_path / "q")]) == 0
    quiet = capsys.readouterr()
    assert quiet.err == "" and "show.html" in quiet.out  # results still print
    assert main([*_demo("--verbose", out=tmp_path / "v")]) == 0
    verbose = capsys.readouterr().err
    steps = [line for line in verbose.splitlines() if line.startswith("[")]
    assert len(steps) == 8 and all(line.endswith(" s)") for line in steps), verbose
    assert "dancer-counts by role" in verbose


def test_quiet_and_verbose_together_are_a_one_line_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["--quiet", *_demo("--verbose", out=tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("gunbu: error: ") and "--verbose" in err[0]
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("dancers", ["0", "-3", "abc", "65"])
def test_bad_dancer_count_is_a_one_line_error(tmp_path: Path, dancers: str) -> None:
    song = tmp_path / "song.mid"
    song.write_bytes(b"MThd")
    proc = run_cli("generate", str(song), "--dancers", dancers, "--out", str(tmp_path / "show"))
    assert_one_line_error(proc)
    assert "dancers" in proc.stderr
    assert not (tmp_path / "show").exists()


def test_unknown_option_is_a_one_line_error() -> None:
    assert_one_line_error(run_cli("generate", "--no-such-option"))


def test_missing_song_file_is_a_one_line_error(tmp_path: Path) -> None:
    proc = run_cli("generate", str(tmp_path / "nope.mid"), "--out", str(tmp_path / "show"))
    assert_one_line_error(proc)
    assert "no such file" in proc.stderr
    assert not (tmp_path / "show").exists()


def test_folder_as_song_is_a_one_line_error(tmp_path: Path) -> None:
    empty = tmp_path / "empty"
    empty.mkdir()
    proc = run_cli("generate", str(empty), "--out", str(tmp_path / "show"))
    assert_one_line_error(proc)
    assert "folder" in proc.stderr
    assert not (tmp_path / "show").exists()


def test_not_a_midi_file_leaves_no_output_folder(tmp_path: Path) -> None:
    song = tmp_path / "notes.mid"
    song.write_text("these are not the notes you are looking for\n")
    proc = run_cli("generate", str(song), "--dancers", "3", "--out", str(tmp_path / "show"))
    assert_one_line_error(proc)
    assert not (tmp_path / "show").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["notes.mid"]  # no temporary folder left behind


def test_truncated_midi_leaves_no_output_folder(tmp_path: Path) -> None:
    from gunbu.demo import write_demo_song

    full = write_demo_song("paper1", tmp_path / "full.mid").read_bytes()
    song = tmp_path / "cut.mid"
    song.write_bytes(full[: len(full) // 3])
    proc = run_cli("generate", str(song), "--dancers", "3", "--out", str(tmp_path / "show"))
    assert_one_line_error(proc)
    assert not (tmp_path / "show").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cut.mid", "full.mid"]


def test_existing_foreign_folder_is_not_overwritten(tmp_path: Path) -> None:
    from gunbu.demo import write_demo_song

    song = write_demo_song("paper1", tmp_path / "song.mid")
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.txt").write_text("precious")
    proc = run_cli("generate", str(song), "--out", str(out))
    assert_one_line_error(proc)
    assert (out / "thesis.txt").read_text() == "precious"


def test_bad_stage_option_is_a_one_line_error(tmp_path: Path) -> None:
    assert_one_line_error(run_cli("generate", "x.mid", "--stage", "big"))


@pytest.mark.parametrize(
    "option",
    [
        ["--audio", "notes.txt"],
        ["--audio", "missing.mp3"],
        ["--library", "no_such_library"],
        ["--style", "polka"],
        ["--style", "pop,tango"],
        ["--midi", "missing.mid"],
        ["--stage", "1000x1000"],
        ["--stage", "0.5x8"],
    ],
)
def test_bad_option_files_fail_before_any_work(tmp_path: Path, option: list[str]) -> None:
    from gunbu.demo import write_demo_song

    song = write_demo_song("paper1", tmp_path / "song.mid")
    (tmp_path / "notes.txt").write_text("not audio")
    proc = run_cli("generate", str(song), "--out", str(tmp_path / "show"), *option, cwd=tmp_path)
    assert_one_line_error(proc)
    assert not (tmp_path / "show").exists()
    assert "[" not in proc.stderr  # failed before the first progress step


def test_unwritable_output_location_is_a_one_line_error(tmp_path: Path) -> None:
    from gunbu.demo import write_demo_song

    song = write_demo_song("paper1", tmp_path / "song.mid")
    blocker = tmp_path / "file"
    blocker.write_text("a file, not a folder")
    proc = run_cli("generate", str(song), "--out", str(blocker / "show"))
    assert_one_line_error(proc)
