"""--character / --characters: VRM avatars (written by the test) instead of the mannequins.

The files are checked before any work (one error line naming the file); in the viewer,
@pixiv/three-vrm dances them by humanoid bone name with the heights respected.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from vrm_helpers import write_test_vrm

from gunbu.cli import main
from gunbu.errors import InputError
from gunbu.export.characters import characters_json, parse_characters, read_character
from gunbu.export.video import CHROMIUM_ARGS
from gunbu.export.viewer import write_viewer
from gunbu.pipeline import ShowOptions, generate_demo

VIEWER_HTML = Path(__file__).resolve().parents[2] / "src" / "gunbu" / "viewer_dist" / "viewer.html"


@pytest.mark.parametrize(
    ("kind", "message"),
    [("text", "not a VRM file"), ("gltf", "not a VRM"), ("no_humanoid", "no humanoid hips")],
)
def test_a_file_that_is_no_vrm_is_one_error_line_naming_it(
    kind: str, message: str, tmp_path: Path, capsys
) -> None:
    bad = tmp_path / f"{kind}.vrm"
    if kind == "text":
        bad.write_text("not a model")
    else:
        write_test_vrm(bad, vrm=kind != "gltf", humanoid=kind != "no_humanoid")
    out = tmp_path / "show"
    code = main(["demo", "--song", "paper1", "--character", str(bad), "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0].startswith(f"gunbu: error: {bad}") and message in err[0]
    assert not out.exists()


def test_vrm_1_and_0_models_are_read(tmp_path: Path) -> None:
    for version in ("1.0", "0.x"):
        path = write_test_vrm(tmp_path / f"{version}.vrm", version=version)
        assert read_character(path)[:4] == b"glTF"


def test_one_character_dresses_everyone_and_a_list_is_cycled(tmp_path: Path) -> None:
    a, b = write_test_vrm(tmp_path / "a.vrm"), write_test_vrm(tmp_path / "b.vrm", scale=1.1)
    assert json.loads(characters_json([a], 3))["dancers"] == [0, 0, 0]
    doc = json.loads(characters_json(parse_characters(None, f"{a},{b}"), 5))
    assert doc["dancers"] == [0, 1, 0, 1, 0] and [f["name"] for f in doc["files"]] == ["a.vrm", "b.vrm"]
    with pytest.raises(InputError, match="not both"):
        parse_characters(a, str(b))


def _chromium_missing() -> str | None:
    if not shutil.which("chromium") or not VIEWER_HTML.is_file():
        return "needs Debian's chromium and the built viewer"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "needs playwright (pip install '.[video]')"
    return None


@pytest.mark.browser
def test_avatars_dance_the_mannequins_moves_at_their_own_height(tmp_path: Path) -> None:
    if _chromium_missing():
        pytest.skip(_chromium_missing() or "")
    from playwright.sync_api import sync_playwright

    show = generate_demo("paper1", tmp_path / "show", ShowOptions(dancers=2, render_audio=False))
    tall = write_test_vrm(tmp_path / "tall.vrm", scale=1.15, version="1.0")
    small = write_test_vrm(tmp_path / "small.vrm", scale=0.85, version="0.x")
    html = write_viewer(
        show / "show.json",
        show / "scene.glb",
        None,
        tmp_path / "page.html",
        characters=[tall, small],
        n_dancers=2,
    )
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=shutil.which("chromium"), args=list(CHROMIUM_ARGS))
        page = browser.new_page()
        page.goto(html.as_uri() + "?render=1&width=320&height=180&fps=30")
        page.wait_for_function("() => window.__gunbuRender", timeout=120_000)
        worn = page.evaluate("() => window.__gunbuCharacters.worn")
        probes = []
        for frame in (90, 400):
            page.evaluate("(f) => window.__gunbuRender.frames(f, 1)", frame)
            probes.append(
                page.evaluate(
                    "() => [0, 1].map((k) => Object.fromEntries(['hips', 'leftHand', 'rightFoot', 'head']"
                    ".map((b) => [b, window.__gunbuCharacters.probe(k, b)])))"
                )
            )
        browser.close()
    assert [w["version"] for w in worn] == ["1", "0"]
    assert [round(w["scale"], 3) for w in worn] == [1.15, 0.85]
    for probe in probes:
        for k, scale in enumerate((1.15, 0.85)):
            hips = np.array(probe[k]["hips"]["mannequin"])
            for bone in ("hips", "leftHand", "rightFoot", "head"):
                m = np.array(probe[k][bone]["mannequin"])
                want = np.array([hips[0], 0.0, hips[2]]) + scale * (m - np.array([hips[0], 0.0, hips[2]]))
                # The same pose, scaled about the dancer's place on the floor: stage positions stay.
                assert np.abs(np.array(probe[k][bone]["avatar"]) - want).max() < 0.02, (k, bone)


def test_the_show_keeps_its_characters_for_gunbu_render(tmp_path: Path) -> None:
    from gunbu.export import video
    from gunbu.export.characters import characters_element_of
    from gunbu.export.video import RenderOptions

    tall = write_test_vrm(tmp_path / "tall.vrm", scale=1.15)
    opts = ShowOptions(dancers=2, render_audio=False, characters=(tall,))
    show = generate_demo("paper1", tmp_path / "show", opts)
    element = characters_element_of(show / "show.html")
    assert element is not None
    doc = json.loads(element.split(">", 1)[1].rsplit("</script>", 1)[0])
    assert doc["dancers"] == [0, 0] and doc["files"][0]["name"] == "tall.vrm"
    # gunbu render without --character dresses them the same; with one, the new one wins.
    page = tmp_path / "render.html"
    page.write_text("<html><body></body></html>")
    video._reuse_characters(show, page, RenderOptions())
    assert characters_element_of(page) == element
    page.write_text("<html><body></body></html>")
    video._reuse_characters(show, page, RenderOptions(characters=(tall,)))
    assert characters_element_of(page) is None
