"""``gunbu generate --edits FILE`` end to end: the pins in show.json, byte-identical runs, and one-line
errors before any work (nothing written)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from gunbu.demo import write_demo_song


def run(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "gunbu", *args], capture_output=True, text=True, cwd=cwd, timeout=600
    )


@pytest.fixture(scope="module")
def song(tmp_path_factory) -> Path:  # noqa: ANN001
    return write_demo_song("paper1", tmp_path_factory.mktemp("song") / "paper1.mid")


EDITS = {
    "format": "gunbu.edits/1",
    "dancers": [{"dancer": 1, "name": "Aki"}, {"dancer": 3, "name": "美緒"}],
    "formations": [{"start_count": 24, "shape": "line"}],
    "moves": [{"dancer": 2, "start_count": 44, "move": "box_step"}],
    "sections": [{"start_count": 19, "label": "chorus"}],
}


def test_generate_with_edits_records_the_pins_byte_identically(song: Path, tmp_path: Path):
    edits = tmp_path / "edits.json"
    edits.write_text(json.dumps(EDITS, ensure_ascii=False), encoding="utf-8")
    texts = []
    for out in ("a", "b"):
        proc = run(
            "-q",
            "generate",
            str(song),
            "--dancers",
            "5",
            "--no-audio",
            "--library",
            "keyframed",  # the pinned move is one of the keyframed library's
            "--edits",
            str(edits),
            "--out",
            out,
            "--explain",
            cwd=tmp_path,
        )
        assert proc.returncode == 0, proc.stderr
        texts.append((tmp_path / out / "show.json").read_bytes())
    assert texts[0] == texts[1]
    assert "why pin: moves[0]" in proc.stdout and "pinned by formations[0]" in proc.stdout
    doc = json.loads(texts[0])
    assert [d.get("name") for d in doc["dancers"]][:3] == ["Aki", None, "美緒"]
    assert {p["pin"] for p in doc["pins"]} == {"formations[0]", "moves[0]", "sections[0]"}
    assert next(f for f in doc["formations"] if f["start_count"] == 24)["pin"] == "formations[0]"
    move = next(m for m in doc["moves"] if m["dancer"] == 2 and m["start_count"] == 44)
    assert (move["move"], move["pin"]) == ("box_step", "moves[0]")
    assert any(s["label"] == "chorus" and s["start_count"] == 19 for s in doc["music"]["sections"])


def test_bad_edits_fail_in_one_line_before_any_work(song: Path, tmp_path: Path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"format": "gunbu.edits/1", "featured": [{"start_count": 8, "dancers": []}]}))
    proc = run("generate", str(song), "--edits", str(bad), "--out", "show", cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gunbu: error: "), proc.stderr
    assert "featured/0" in lines[0] and "end_count" in lines[0]
    assert not (tmp_path / "show").exists()
    pinned = tmp_path / "conflict.json"
    pinned.write_text(
        json.dumps(
            {"format": "gunbu.edits/1", "moves": [{"dancer": 9, "start_count": 8, "move": "box_step"}]}
        )
    )
    proc = run(
        "-q",
        "generate",
        str(song),
        "--dancers",
        "5",
        "--no-audio",
        "--edits",
        str(pinned),
        "--out",
        "show",
        cwd=tmp_path,
    )
    assert proc.returncode == 2 and "moves[0]" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "show").exists()
