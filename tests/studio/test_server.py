"""The studio's server, through an HTTP client: the token, the JSON it accepts, the files it serves,
re-plan and save."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from starlette.testclient import TestClient

from gunbu.demo import write_demo_song
from gunbu.pipeline import ShowOptions, generate
from gunbu.show.document import read_show_json, validate_document
from gunbu.studio.app import create_app
from gunbu.studio.session import open_session

TOKEN = "test-token-123"
LOCAL = "http://127.0.0.1:8765"  # the Host the studio answers (it refuses any other)


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:  # noqa: ANN001
    root = tmp_path_factory.mktemp("studio")
    song = write_demo_song("paper2", root / "paper2.mid")
    return generate(song, root / "show", ShowOptions(dancers=4, no_audio=True, render_audio=False))


@pytest.fixture
def client(folder: Path, tmp_path: Path) -> TestClient:
    session = open_session(folder, tmp_path / "edits.json")
    return TestClient(create_app(session, TOKEN), base_url=LOCAL, headers={"x-gunbu-token": TOKEN})


def test_no_token_no_answer(client: TestClient):
    for path in ("/", "/api/show", "/api/edits", "/files/show.json"):
        assert client.get(path, headers={"x-gunbu-token": ""}).status_code == 403
        assert client.get(path + "?token=wrong", headers={"x-gunbu-token": ""}).status_code == 403
    assert (
        client.post(
            "/api/replan", json={"format": "gunbu.edits/1"}, headers={"x-gunbu-token": "x"}
        ).status_code
        == 403
    )
    assert client.get(f"/api/show?token={TOKEN}", headers={"x-gunbu-token": ""}).status_code == 200


def test_only_the_loopback_host_is_answered(client: TestClient):
    assert client.get("/api/show", headers={"host": "evil.example"}).status_code == 400
    assert client.get("/api/show", headers={"host": "testserver"}).status_code == 400
    assert client.get("/api/show", headers={"host": "localhost:8765"}).status_code == 200


def test_bad_json_is_refused_naming_the_field(client: TestClient):
    r = client.post(
        "/api/replan",
        json={"format": "gunbu.edits/1", "moves": [{"dancer": 1, "start_count": -4, "move": "x"}]},
    )
    assert r.status_code == 400
    assert "moves/0/start_count" in r.json()["error"]
    r = client.post("/api/replan", content=b"{not json", headers={"content-type": "application/json"})
    assert r.status_code == 400 and "not JSON" in r.json()["error"]
    r = client.post(
        "/api/replan", content=b"format=1", headers={"content-type": "application/x-www-form-urlencoded"}
    )
    assert r.status_code == 400
    r = client.post(
        "/api/replan", json={"format": "gunbu.edits/1", "unison": [{"start_count": 0, "end_count": 9999}]}
    )
    assert r.status_code == 400 and "unison[0]" in r.json()["error"]


def test_paths_outside_the_folder_are_refused(client: TestClient, folder: Path):
    assert client.get("/files/show.json").status_code == 200
    for bad in (
        "/files/..%2F..%2Fetc%2Fpasswd",
        "/files/%2Fetc%2Fpasswd",
        "/files/dancers/..%2F..%2Fpaper2.mid",
    ):
        assert client.get(bad).status_code == 403, bad
    (folder.parent / "secret.txt").write_text("no")
    (folder / "link").symlink_to(folder.parent / "secret.txt")
    try:
        assert client.get("/files/link").status_code == 403
    finally:
        (folder / "link").unlink()


def test_replan_moves_a_dancer_and_save_writes_edits_and_show(
    client: TestClient, folder: Path, tmp_path: Path
):
    show = client.get("/api/show").json()
    f = show["formations"][1]
    x, z = f["positions"][0]
    edits = {
        "format": "gunbu.edits/1",
        "dancers": [{"dancer": 2, "name": "Mio"}],
        "formations": [
            {
                "start_count": f["start_count"],
                "shape": f["name"],
                "positions": [{"dancer": 1, "x": x + 0.25, "z": z}],
            }
        ],
    }
    r = client.post("/api/replan", json=edits)
    assert r.status_code == 200, r.text
    new = r.json()
    validate_document(new)
    held = next(g for g in new["formations"] if g["start_count"] == f["start_count"])
    assert held["positions"][0] == pytest.approx([x + 0.25, z])
    assert held["pin"] == "formations[0]" and new["dancers"][1]["name"] == "Mio"
    assert client.get("/api/edits").json() == edits
    r = client.post("/api/save", json=edits)
    assert r.status_code == 200, r.text
    assert json.loads((tmp_path / "edits.json").read_text()) == edits
    saved = read_show_json(folder / "show.json")
    held = next(g for g in saved["formations"] if g["start_count"] == f["start_count"])
    assert held["positions"][0] == pytest.approx([x + 0.25, z])
    assert not (folder / ".studio-save").exists()
    assert (folder / "scene.glb").stat().st_size > 0 and (folder / "show.html").stat().st_size > 0
    # A new session on the saved folder starts from the saved edits.
    again = TestClient(
        create_app(open_session(folder, tmp_path / "edits.json"), TOKEN),
        base_url=LOCAL,
        headers={"x-gunbu-token": TOKEN},
    )
    assert again.get("/api/edits").json() == edits


def test_library_lists_moves_and_shapes(client: TestClient):
    lib = client.get("/api/library").json()
    assert lib["moves"] and all(not m["name"].startswith(("walk_", "jump_", "slide_")) for m in lib["moves"])
    assert {"name", "shape", "positions"} <= set(lib["shapes"][0])
    assert len(lib["shapes"][0]["positions"]) == 4


def test_a_japanese_show_is_saved_in_japanese(tmp_path: Path):
    from pypdf import PdfReader

    song = write_demo_song("paper1", tmp_path / "paper1.mid")
    opts = ShowOptions(dancers=3, no_audio=True, render_audio=False, lang="ja")
    folder = generate(song, tmp_path / "show", opts)
    session = open_session(folder, tmp_path / "edits.json")
    assert session.lang == "ja"  # read from the page generate --lang ja wrote
    app = TestClient(create_app(session, TOKEN), base_url=LOCAL, headers={"x-gunbu-token": TOKEN})
    edits = {"format": "gunbu.edits/1", "dancers": [{"dancer": 1, "name": "あき"}]}
    assert app.post("/api/save", json=edits).status_code == 200
    assert 'data-gunbu-lang="ja"' in (folder / "show.html").read_text(encoding="utf-8")[:4096]
    sheet = "".join(page.extract_text() for page in PdfReader(folder / "formations.pdf").pages)
    assert "あき" in sheet and "客席" in sheet  # the audience side, in Japanese
    assert open_session(folder, tmp_path / "edits.json", lang="en").lang == "en"  # --lang wins


def _moved_first_dancer(show: dict) -> dict:
    f = show["formations"][1]
    x, z = f["positions"][0]
    pin = {
        "start_count": f["start_count"],
        "shape": f["name"],
        "positions": [{"dancer": 1, "x": x + 0.5, "z": z}],
    }
    return {"format": "gunbu.edits/1", "formations": [pin]}


def test_a_re_plan_dances_the_shows_library_and_style_and_save_rewrites_its_exports(tmp_path: Path):
    """show.json's options carry --library, --style and --export: the studio re-plans with the same
    moves and writes the VMD files and the QLC+ workspace again (none is left from the old plan)."""
    from gunbu.motion import Library

    song = write_demo_song("paper2", tmp_path / "paper2.mid")
    opts = ShowOptions(dancers=3, no_audio=True, render_audio=False, style="lock", exports=("mmd",))
    folder = generate(song, tmp_path / "show", opts)
    show = read_show_json(folder / "show.json")
    assert show["options"]["style"] == "lock" and show["options"]["genres"] == ["lock"]
    session = open_session(folder, tmp_path / "edits.json")
    assert session.style == "lock" and session.exports == ("mmd",)
    before = {p: (folder / p).read_bytes() for p in ("dancers/01.vmd", "lights.qxw", "show.json")}
    app = TestClient(create_app(session, TOKEN), base_url=LOCAL, headers={"x-gunbu-token": TOKEN})
    edits = _moved_first_dancer(show)
    r = app.post("/api/replan", json=edits)
    assert r.status_code == 200, r.text
    assert session._plan.style == ("lock",)  # not the genres --style auto would choose
    assert app.post("/api/save", json=edits).status_code == 200
    for p, old in before.items():
        assert (folder / p).read_bytes() != old, f"{p} was not written again"
    assert read_show_json(folder / "show.json")["options"] == show["options"]

    keyframed = generate(
        song, tmp_path / "kf", ShowOptions(dancers=3, no_audio=True, render_audio=False, library="keyframed")
    )
    kf = open_session(keyframed, tmp_path / "kf-edits.json")
    assert set(kf.library.names()) == set(Library.vocabulary("keyframed").names())


def test_a_show_whose_moves_folder_is_gone_is_one_clear_error(folder: Path, tmp_path: Path):
    from gunbu.errors import InputError

    copy = tmp_path / "show"
    copy.mkdir()
    doc = read_show_json(folder / "show.json")
    doc["options"]["moves_dir"] = str(tmp_path / "gone")
    (copy / "show.json").write_text(json.dumps(doc))
    with pytest.raises(InputError, match="gone.*not there any more"):
        open_session(copy, None)
