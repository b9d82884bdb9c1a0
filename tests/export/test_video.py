"""gunbu render: the show's viewer, frame by frame in headless Chromium, encoded by ffmpeg.

The video is read back by ffprobe (not our writer): its duration (±1 frame), size and streams.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from gunbu.cli import main
from gunbu.errors import GunbuError, InputError
from gunbu.export import video
from gunbu.export.video import RenderOptions, ffmpeg_command, parse_camera, render_video
from gunbu.pipeline import ShowOptions, generate_demo

VIEWER_HTML = Path(video.__file__).resolve().parents[1] / "viewer_dist" / "viewer.html"


def _can_render() -> str | None:
    if not shutil.which("ffmpeg") or not shutil.which("ffprobe"):
        return "needs ffmpeg and ffprobe (scripts/sysdeps.sh test)"
    if not shutil.which("chromium"):
        return "needs Debian's chromium (scripts/sysdeps.sh test)"
    if not VIEWER_HTML.is_file():
        return "needs the built viewer (make viewer)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "needs playwright (pip install '.[video]')"
    return None


needs_render = pytest.mark.skipif(_can_render() is not None, reason=_can_render() or "")


@pytest.fixture(scope="module")
def show_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("video") / "show"
    return generate_demo("paper1", out, ShowOptions(dancers=3))


def _probe(path: Path) -> dict:
    res = subprocess.run(
        ["ffprobe", "-v", "error", "-show_streams", "-show_format", "-of", "json", str(path)],
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(res.stdout)


@pytest.mark.browser
@needs_render
def test_the_video_has_the_shows_length_size_and_sound(show_dir: Path, tmp_path: Path) -> None:
    out = tmp_path / "clip.mp4"
    fps = 5  # a test-sized frame rate: the length check is in frames, so it holds at any rate
    render_video(show_dir, out, RenderOptions(size=(1280, 720), camera="follow:2", fps=fps))
    probe = _probe(out)
    streams = {s["codec_type"]: s for s in probe["streams"]}
    assert streams["video"]["codec_name"] == "h264"
    assert (streams["video"]["width"], streams["video"]["height"]) == (1280, 720)
    # 8-bit 4:2:0; the page's encoder keeps the canvas's full range and says so (yuvj420p, BT.709).
    assert streams["video"]["pix_fmt"] in ("yuv420p", "yuvj420p")
    assert streams["audio"]["codec_name"] == "aac"
    duration_s = json.loads((show_dir / "show.json").read_text())["duration_s"]
    assert abs(float(probe["format"]["duration"]) - duration_s) <= 1 / fps + 1e-3
    assert abs(int(streams["video"]["nb_frames"]) - duration_s * fps) <= 1
    assert abs(float(streams["audio"]["duration"]) - duration_s) <= 1 / fps + 0.03
    assert not list(tmp_path.glob(".*"))  # the hidden partial file is gone


@pytest.mark.browser
@needs_render
def test_frames_show_the_dancers_lit_on_the_stage(show_dir: Path, tmp_path: Path) -> None:
    from PIL import Image, ImageStat

    out = render_video(show_dir, tmp_path / "top.mp4", RenderOptions(size=(320, 180), camera="top", fps=2))
    png = tmp_path / "frame.png"
    subprocess.run(
        ["ffmpeg", "-v", "error", "-ss", "10", "-i", str(out), "-frames:v", "1", str(png)], check=True
    )
    img = Image.open(png).convert("RGB")
    assert img.size == (320, 180)
    # Not a blank or black frame: the floor, the dancers in their colours and the pools of light.
    stat = ImageStat.Stat(img)
    assert max(stat.stddev) > 10 and max(stat.mean) > 15


def test_a_failed_render_leaves_no_video(
    show_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    if _can_render():
        pytest.skip(_can_render() or "")

    def broken(pages, proc, frames_wanted, bar) -> None:
        assert proc.stdin is not None
        proc.stdin.write(b"\xff\xd8 not a jpeg")
        raise GunbuError("the browser stopped")

    monkeypatch.setattr(video, "_frames_to_ffmpeg", broken)
    out = tmp_path / "broken.mp4"
    with pytest.raises(GunbuError, match="browser stopped"):
        render_video(show_dir, out, RenderOptions(size=(160, 90), fps=2))
    assert list(tmp_path.iterdir()) == []


@pytest.mark.browser
@needs_render
def test_a_page_that_fails_mid_render_is_one_error_line_and_no_video(
    show_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    monkeypatch.setattr(video, "FINISH", "() => { throw new Error('the encoder broke'); }")
    out = tmp_path / "v.mp4"
    code = main(["render", str(show_dir), "--out", str(out), "--fps", "2"])
    err = [line for line in capsys.readouterr().err.splitlines() if "error" in line]  # not the bar
    assert code == 2 and len(err) == 1
    assert err[0] == "gunbu: error: Chromium stopped rendering: Error: the encoder broke"
    assert list(tmp_path.iterdir()) == []


def test_missing_ffmpeg_is_one_error_line_saying_how_to_install(
    show_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    monkeypatch.setattr(video.shutil, "which", lambda name: None)
    code = main(["render", str(show_dir), "--out", str(tmp_path / "v.mp4")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0].startswith("gunbu: error: ffmpeg") and "apt-get install ffmpeg" in err[0]
    assert not (tmp_path / "v.mp4").exists()


def test_missing_chromium_is_one_error_line_saying_how_to_install(
    show_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    monkeypatch.setattr(video.shutil, "which", lambda name: "/usr/bin/ffmpeg" if name == "ffmpeg" else None)
    monkeypatch.delenv("GUNBU_CHROMIUM", raising=False)
    code = main(["render", str(show_dir), "--out", str(tmp_path / "v.mp4")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "apt-get install chromium" in err[0]
    # A GUNBU_CHROMIUM that names no file is that error, not a missing Chromium.
    monkeypatch.setenv("GUNBU_CHROMIUM", str(tmp_path / "no-such-chromium"))
    assert main(["render", str(show_dir), "--out", str(tmp_path / "v.mp4")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(
        f"gunbu: error: GUNBU_CHROMIUM={tmp_path / 'no-such-chromium'}"
    )
    assert not (tmp_path / "v.mp4").exists()


def test_a_folder_without_a_show_is_refused(tmp_path: Path, capsys) -> None:
    assert main(["render", str(tmp_path)]) == 2
    assert "not a Gunbu show folder" in capsys.readouterr().err


@pytest.mark.parametrize("bad", ["side", "follow:0", "follow:x", "follow:9"])
def test_cameras_are_audience_top_orbit_or_follow_a_dancer(bad: str) -> None:
    assert parse_camera("follow:3", 3) == "follow:3" and parse_camera("orbit") == "orbit"
    with pytest.raises(InputError):
        parse_camera(bad, 3)


def test_the_sound_starts_where_the_show_starts_and_is_cut_to_the_frames(tmp_path: Path) -> None:
    (tmp_path / "audio.mp3").write_bytes(b"x")
    show = {"audio": {"file": "audio.mp3", "offset_s": 0.25}}
    cmd = ffmpeg_command("ffmpeg", 30, 90, video._audio_args(tmp_path, show), tmp_path / "v.mp4")
    assert cmd[cmd.index("-ss") + 1] == "0.2500"  # show time 0 is 0.25 s into the recording
    assert cmd[cmd.index("-t") + 1] == "3.000000"
    assert "aac" in cmd and "libx264" in cmd
    late = video._audio_args(tmp_path, {"audio": {"file": "audio.mp3", "offset_s": -0.5}})
    assert late[:2] == ["-itsoffset", "0.5000"]
    assert video._audio_args(tmp_path, {"audio": None}) == []


def test_generate_with_video_renders_show_mp4_into_the_show_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    calls = []
    monkeypatch.setattr(video, "render_video", lambda *a: calls.append(a))
    out = tmp_path / "show"
    args = [
        "--quiet",
        "demo",
        "--song",
        "paper1",
        "--dancers",
        "2",
        "--no-audio",
        "--video",
        "--out",
        str(out),
    ]
    assert main(args) == 0
    (show_dir, mp4, opts, _progress) = calls[0]
    assert Path(show_dir) == out and Path(mp4) == out / "show.mp4" and (out / "show.json").is_file()
    assert opts == RenderOptions(size=(1280, 720), camera="audience", fps=30)


@pytest.mark.browser
@needs_render
def test_two_browsers_taking_turns_give_the_same_frames_as_one(show_dir: Path, tmp_path: Path) -> None:
    """The follow camera is smoothed frame to frame: a page that skips frames still poses them. One
    browser encodes H.264 in the page, two hand JPEGs to x264: the same pictures either way."""
    import numpy as np

    def frames(workers: int) -> np.ndarray:
        opts = RenderOptions(
            size=(320, 180), camera="follow:1", fps=10, start_s=4, length_s=2.5, workers=workers
        )
        out = render_video(show_dir, tmp_path / f"w{workers}.mp4", opts)
        raw = subprocess.run(
            ["ffmpeg", "-v", "error", "-i", str(out), "-f", "rawvideo", "-pix_fmt", "gray", "-"],
            capture_output=True,
            check=True,
        ).stdout
        return np.frombuffer(raw, np.uint8).reshape(-1, 180, 320).astype(float)

    one, two = frames(1), frames(2)
    assert one.shape == two.shape == (25, 180, 320)
    assert np.abs(one - two).mean() < 1.0  # the same pictures, up to the encoder
    assert np.abs(one[0] - one[-1]).mean() > 1.0  # and they do change over the 2.5 s
