"""gunbu batch: song lists, the manifest and its schema, resuming, a bad song, Ctrl-C — on a local Ray."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from importlib import resources
from pathlib import Path

import jsonschema
import pytest

from gunbu import batch
from gunbu.options import ShowOptions

FAST = ShowOptions(dancers=3, no_audio=True, lights=False)
SCHEMA = json.loads(resources.files("gunbu").joinpath("schemas/batch.schema.json").read_text())


@pytest.fixture(scope="module")
def songs(tmp_path_factory) -> list[Path]:
    from gunbu.demo import write_demo_song

    d = tmp_path_factory.mktemp("songs")
    bad = d / "broken.mid"
    bad.write_bytes(b"not a MIDI file")
    return [write_demo_song("paper1", d / "one.mid"), write_demo_song("paper2", d / "two.mid"), bad]


def _manifest(folder: Path) -> dict:
    doc = json.loads((folder / "manifest.json").read_text())
    jsonschema.validate(doc, SCHEMA)
    return doc


def test_song_lists_and_output_names(tmp_path: Path) -> None:
    (tmp_path / "list.txt").write_text("# my catalogue\na/song.mid\n\n  b/song.mid \n/abs/x.mid\n")
    paths = batch.read_song_list(tmp_path / "list.txt")
    assert paths == [tmp_path / "a/song.mid", tmp_path / "b/song.mid", Path("/abs/x.mid")]
    assert [s.out for s in batch.plan_songs(paths)] == ["song", "song-2", "x"]


def test_the_manifest_is_replaced_whole_and_checked(tmp_path: Path) -> None:
    doc = {
        "format": batch.FORMAT,
        "songs": [{"song": "a.mid", "out": "a", "status": "ok", "seconds": 1.0, "error": None}],
    }
    batch.write_manifest(tmp_path, doc)
    assert _manifest(tmp_path) == doc
    assert [p.name for p in tmp_path.iterdir()] == ["manifest.json"]  # no temporary file left
    with pytest.raises(jsonschema.ValidationError):  # a failure must say why
        jsonschema.validate({**doc, "songs": [{**doc["songs"][0], "status": "failed"}]}, SCHEMA)
    (tmp_path / "manifest.json").write_text('{"format": "something/2", "songs": []}')
    with pytest.raises(batch.InputError, match="not a gunbu.batch/1 manifest"):
        batch.load_manifest(tmp_path)


def test_a_batch_on_local_ray_reports_the_bad_song_and_a_rerun_skips_the_made_ones(
    songs: list[Path], tmp_path: Path, monkeypatch
) -> None:
    pytest.importorskip("ray", reason="gunbu[batch] is not installed (make setup installs it)")
    from gunbu.progress import Progress

    out = tmp_path / "shows"
    b = batch.run_batch(batch.plan_songs(songs), out, FAST, Progress(quiet=True), workers=2)
    doc = _manifest(out)
    by_out = {e["out"]: e for e in doc["songs"]}
    assert {k: e["status"] for k, e in by_out.items()} == {"one": "ok", "two": "ok", "broken": "failed"}
    assert "MIDI" in by_out["broken"]["error"] and by_out["one"]["error"] is None
    assert (out / "one" / "show.json").is_file() and (out / "two" / "show.html").is_file()
    assert not (out / "broken").exists() and not list(out.glob(".*tmp-*"))
    assert b.failed == 1 and doc["options"]["dancers"] == 3

    # The same songs and options again: nothing to do, Ray is not even started.
    monkeypatch.setattr(batch, "start_ray", lambda *a: pytest.fail("Ray started for nothing"))
    again = batch.run_batch(batch.plan_songs(songs[:2]), out, FAST, Progress(quiet=True))
    assert again.skipped == 2 and not again.todo
    # Other options, or a changed song file, make the show again.
    assert len(batch.Batch(batch.plan_songs(songs[:2]), out, ShowOptions(dancers=4)).todo) == 2
    assert _manifest(out)["songs"] == doc["songs"]  # reading it changed nothing


def test_ctrl_c_stops_the_batch_with_a_consistent_manifest(songs: list[Path], tmp_path: Path) -> None:
    pytest.importorskip("ray", reason="gunbu[batch] is not installed (make setup installs it)")
    from gunbu.demo import write_demo_song

    # Four long songs after the first, so the batch is still busy when the signal comes however
    # slowly the machine lets this test see the first manifest entry.
    longs = [write_demo_song("long", tmp_path / f"long{i}.mid") for i in range(4)]
    out = tmp_path / "shows"
    order = [songs[0], *longs, songs[1]]
    cmd = [sys.executable, "-m", "gunbu.cli", "-q", "batch", *map(str, order)]
    proc = subprocess.Popen(
        cmd + ["--out", str(out), "--workers", "1", "--no-audio", "--dancers", "3"],
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
        # As in a terminal: a suite started in the background (make test &) ignores SIGINT, and a
        # child inherits that, so the batch would never see the Ctrl-C this test sends.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and proc.poll() is None:
        if (out / "manifest.json").exists() and _manifest(out)["songs"]:
            break
        time.sleep(0.2)
    assert proc.poll() is None, proc.stderr.read() if proc.stderr else ""
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    done = [e["out"] for e in _manifest(out)["songs"]]
    names = [p.stem for p in order]
    assert done and done == names[: len(done)] and len(done) < len(names)  # stopped, in order
    assert not list(out.glob(".*tmp-*"))
    assert not any((out / n).exists() for n in names[len(done) :])  # unfinished shows left nothing


def test_without_ray_the_command_says_what_to_install(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)
    with pytest.raises(batch.InputError, match=r"gunbu\[batch\]"):
        batch.start_ray(None, 1)


def test_batch_takes_the_generate_options_that_shape_a_show(tmp_path: Path, monkeypatch) -> None:
    from gunbu.cli import main

    seen: list[ShowOptions] = []

    def fake_run_batch(songs, out_dir, opts, progress, address, workers):  # noqa: ANN001
        seen.append(opts)
        raise KeyboardInterrupt  # stop before any Ray work

    monkeypatch.setattr(batch, "run_batch", fake_run_batch)
    song = tmp_path / "a.mid"
    song.write_bytes(b"MThd")
    argv = ["batch", str(song), "--out", str(tmp_path / "o"), "--library", "keyframed"]
    with pytest.raises(SystemExit):
        main([*argv, "--style", "hiphop,house", "--export", "mmd"])
    assert seen[0].library == "keyframed" and seen[0].library_dir is None
    assert seen[0].style == "hiphop,house" and seen[0].exports == ("mmd",)


def test_a_bad_batch_option_is_one_line_before_ray_starts(tmp_path: Path) -> None:
    cmd = [sys.executable, "-m", "gunbu", "batch", "x.mid", "--out", str(tmp_path / "o"), "--style", "polka"]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and run.stderr.startswith("gunbu: error:") and "polka" in run.stderr
    assert not (tmp_path / "o").exists()


def test_a_batch_task_does_not_fork(tmp_path: Path, monkeypatch) -> None:
    # A Ray worker runs gRPC threads Python's threading cannot see: no fork inside a task, and the
    # process's setting is back afterwards (tests run tasks in this process).
    from gunbu import forked, pipeline

    seen = []
    monkeypatch.setattr(pipeline, "generate", lambda *a, **k: seen.append(forked.FORK_ALLOWED))
    before = forked.FORK_ALLOWED
    row = batch.run_song(str(tmp_path / "song.mid"), str(tmp_path / "out"), batch.options_dict(ShowOptions()))
    assert row["status"] == "ok" and seen == [False] and forked.FORK_ALLOWED == before
