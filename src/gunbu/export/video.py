"""show.mp4: the show's viewer rendered frame by frame in headless Chromium, encoded by ffmpeg.

The page is the show's own viewer (the built template filled from show.json and scene.glb, with the
characters of ``--character`` when given) in its render mode (``viewer/src/render.ts``): it draws
nothing by itself; each call steps the show clock to the next frames and renders them at the asked
size and camera, so no frame is dropped however slow the machine. The page encodes them as H.264
itself (WebCodecs, when the browser has an encoder: Debian's Chromium has one) and hands out the
stream, which ffmpeg copies into the MP4 beside the show's audio as AAC, cut to the exact length of
the frames. That spends about a third less CPU a frame than handing out JPEGs for ffmpeg to decode
and encode with x264 (docs/EXPORTS.md, measured); the JPEG way stays for browsers without an
encoder and for several browsers taking turns (``workers``), whose frames meet only in ffmpeg.

Nothing is left behind on failure: the video is written to a hidden file beside the output and
moved into place only when ffmpeg has finished.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import queue
import re
import shutil
import subprocess
import tempfile
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gunbu.errors import GunbuError, InputError
from gunbu.export.characters import characters_element_of, embed_element
from gunbu.export.viewer import write_viewer
from gunbu.progress import Progress

SIZES = {"1280x720": (1280, 720), "1920x1080": (1920, 1080)}
# Frames asked of the page per call: enough to hide the round trip, few enough for a smooth bar.
BATCH = 6
# H.264 settings: 'veryfast' leaves the two cores to Chromium, which is the slow part; CRF 20 keeps
# the dancers' edges and the beams clean at 720p.
X264 = ("-c:v", "libx264", "-preset", "veryfast", "-crf", "20", "-pix_fmt", "yuv420p")
CHROMIUM_ARGS = (
    "--no-sandbox",
    "--disable-gpu",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    # WebGL on the CPU: SwiftShader through ANGLE (the only GL a headless server has).
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-renderer-backgrounding",
    "--disable-background-timer-throttling",
)


@dataclass(frozen=True)
class RenderOptions:
    """What ``gunbu render`` was asked for."""

    size: tuple[int, int] = (1280, 720)
    camera: str = "audience"
    fps: int = 30
    # One VRM for everyone, or one per dancer (cycled); empty: the mannequins of scene.glb.
    characters: tuple[Path, ...] = ()
    # A part of the show only (benchmarks): from start_s, length_s seconds long (None: to the end).
    start_s: float = 0.0
    length_s: float | None = None
    # Browsers rendering in turn, batch by batch, each with its own software GL process (for machines
    # with cores to spare: on the busy 2-core machine two were no faster than one).
    workers: int = 1
    # 'h264': encoded in the page when the browser can (one browser only); 'jpeg': frames for x264.
    capture: str = "h264"


def parse_camera(text: str, n_dancers: int | None = None) -> str:
    """``audience``, ``top``, ``orbit`` or ``follow:N`` (N = 1 … the number of dancers)."""
    if text in ("audience", "top", "orbit"):
        return text
    if text.startswith("follow:") and text[7:].isdigit():
        n = int(text[7:])
        if n >= 1 and (n_dancers is None or n <= n_dancers):
            return text
        raise InputError(f"--camera {text}: the show has dancers 1 to {n_dancers}")
    raise InputError(f"--camera must be audience, top, orbit or follow:N, got {text!r}")


def parse_size(text: str) -> tuple[int, int]:
    if text not in SIZES:
        raise InputError(f"--size must be {' or '.join(SIZES)}, got {text!r}")
    return SIZES[text]


def _tools() -> tuple[str, str, Any]:
    """ffmpeg, Chromium and Playwright, or one error line saying how to install the missing one."""
    ffmpeg = shutil.which("ffmpeg")
    if ffmpeg is None:
        raise InputError("ffmpeg is not installed; install it with 'apt-get install ffmpeg' (Debian/Ubuntu)")
    asked = os.environ.get("GUNBU_CHROMIUM")
    if asked and not Path(asked).is_file():
        raise InputError(f"GUNBU_CHROMIUM={asked}: no such program; point it at a Chromium or Chrome binary")
    chromium = asked or shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        raise InputError(
            "Chromium is not installed; install it with 'apt-get install chromium' (Debian/Ubuntu) "
            "or point GUNBU_CHROMIUM at a Chromium or Chrome binary"
        )
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        raise InputError(
            "rendering needs Playwright for Python; install it with \"pip install 'gunbu[video]'\""
        ) from None
    return ffmpeg, chromium, sync_playwright


def _read_show(show_dir: Path) -> dict[str, Any]:
    if not (show_dir / "show.json").is_file() or not (show_dir / "scene.glb").is_file():
        raise InputError(
            f"{show_dir}: not a Gunbu show folder (no show.json and scene.glb); run 'gunbu generate'"
        )
    try:
        show = json.loads((show_dir / "show.json").read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        raise InputError(f"{show_dir / 'show.json'}: cannot read it ({e})") from None
    if show.get("format") != "gunbu.show/1":
        raise InputError(f"{show_dir / 'show.json'}: not a gunbu.show/1 document")
    return show


def _audio_args(show_dir: Path, show: dict[str, Any], start_s: float = 0.0) -> list[str]:
    """ffmpeg input options for the show's sound: show time 0 is ``offset_s`` into the recording."""
    audio = show.get("audio")
    if not audio or not (show_dir / str(audio.get("file", ""))).is_file():
        return []
    offset = float(audio.get("offset_s", 0.0)) + start_s
    shift = ["-ss", f"{offset:.4f}"] if offset >= 0 else ["-itsoffset", f"{-offset:.4f}"]
    return [*shift, "-i", str(show_dir / str(audio["file"]))]


def ffmpeg_command(
    ffmpeg: str, fps: int, n_frames: int, audio_args: Sequence[str], out: Path, capture: str = "jpeg"
) -> list[str]:
    """Frames on stdin (an H.264 stream, copied, or MJPEG, encoded with x264) and the sound →
    H.264 + AAC MP4, exactly ``n_frames / fps`` long."""
    cmd = [ffmpeg, "-hide_banner", "-loglevel", "error", "-y"]
    if capture == "h264":
        cmd += ["-f", "h264", "-framerate", str(fps), "-i", "-", *audio_args, "-map", "0:v:0", "-c:v", "copy"]
    else:
        cmd += ["-f", "image2pipe", "-framerate", str(fps), "-c:v", "mjpeg", "-i", "-", *audio_args]
        cmd += ["-map", "0:v:0", *X264, "-r", str(fps)]
    if audio_args:
        cmd += ["-map", "1:a:0", "-c:a", "aac", "-b:a", "192k"]
    cmd += ["-t", f"{n_frames / fps:.6f}", "-movflags", "+faststart", "-f", "mp4", str(out)]
    return cmd


class _Bar:
    """One progress line rewritten in place: ``[#####-----] 1200/7200 frames 14.2 fps, 7:02 left``."""

    def __init__(self, progress: Progress, total: int) -> None:
        self.progress, self.total, self.t0, self.last = progress, total, time.perf_counter(), 0.0
        self.tty = progress.stream.isatty()

    def update(self, done: int) -> None:
        now = time.perf_counter()
        if self.progress.quiet or (now - self.last < (0.25 if self.tty else 10.0) and done < self.total):
            return
        self.last = now
        fps = done / max(now - self.t0, 1e-6)
        left = (self.total - done) / max(fps, 1e-6)
        filled = int(20 * done / max(self.total, 1))
        line = (
            f"[{'#' * filled}{'-' * (20 - filled)}] {done}/{self.total} frames {fps:.1f} fps, "
            f"{int(left // 60)}:{int(left % 60):02d} left"
        )
        end = "\r" if self.tty and done < self.total else "\n"
        self.progress.stream.write(line + end)
        self.progress.stream.flush()


# Start a batch in the page without waiting for it (so several pages render at once) …
KICK = "([a, n]) => { window.__gunbuJob = new Promise((r) => setTimeout(() => r(window.__gunbuRender.frames(a, n)), 0)); }"
# … and collect it.
COLLECT = "() => window.__gunbuJob"
# The H.264 stream's last chunks (the JPEG pages give none).
FINISH = "() => window.__gunbuRender.finish()"


def _frames_to_ffmpeg(
    pages: Sequence[Any], proc: subprocess.Popen[bytes], frames_wanted: range, bar: _Bar
) -> None:
    """Ask the pages for every frame, in turn by batches, and feed them in order to ffmpeg from a
    second thread (the browsers, the encoder and this process work at the same time)."""
    frames: queue.Queue[list[bytes] | None] = queue.Queue(maxsize=4)
    failure: list[BaseException] = []

    def feed() -> None:
        assert proc.stdin is not None
        try:
            while (batch := frames.get()) is not None:
                for jpeg in batch:
                    proc.stdin.write(jpeg)
        except (BrokenPipeError, OSError) as e:
            failure.append(e)
            while frames.get() is not None:  # drain, so the producer never blocks
                pass
        finally:
            proc.stdin.close()

    writer = threading.Thread(target=feed, daemon=True)
    writer.start()
    starts = frames_wanted[::BATCH]
    sent = 0
    try:
        for group in range(0, len(starts), len(pages)):
            if failure:
                break
            batches = [
                (p, a, min(BATCH, frames_wanted.stop - a))
                for p, a in zip(pages, starts[group:], strict=False)
            ]
            for page, a, n in batches:
                page.evaluate(KICK, [a, n])
            for page, a, n in batches:
                got = page.evaluate(COLLECT)
                sent += len(got)
                frames.put([base64.b64decode(b) for b in got])
                bar.update(a + n - frames_wanted.start)
        if not failure:
            for page in pages:
                got = page.evaluate(FINISH)
                sent += len(got)
                frames.put([base64.b64decode(b) for b in got])
    finally:
        frames.put(None)
        writer.join()
    if failure:
        raise GunbuError(f"ffmpeg stopped taking frames ({failure[0]})")
    if sent != len(frames_wanted):
        raise GunbuError(f"the browser gave {sent} frames of {len(frames_wanted)}")


def _open_page(context: Any, html: Path, opts: RenderOptions) -> tuple[Any, int]:
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    w, h = opts.size
    capture = opts.capture if opts.workers <= 1 else "jpeg"
    query = f"?render=1&width={w}&height={h}&fps={opts.fps}&camera={opts.camera}&capture={capture}"
    page.goto(html.as_uri() + query)
    page.wait_for_function(
        "() => window.__gunbuRender || !document.getElementById('error').classList.contains('hidden')",
        timeout=180_000,
    )
    if not page.evaluate("() => !!window.__gunbuRender"):
        message = page.evaluate("() => document.getElementById('error').textContent") or "; ".join(errors)
        raise InputError(f"the viewer could not open the show: {message}")
    return page, int(page.evaluate("() => window.__gunbuRender.total"))


def render_video(
    show_dir: str | Path, out: str | Path | None, opts: RenderOptions, progress: Progress | None = None
) -> Path:
    """Render SHOWDIR's show to an MP4 (default SHOWDIR/show.mp4); see the module docstring."""
    show_dir = Path(show_dir)
    progress = progress or Progress(quiet=True)
    show = _read_show(show_dir)
    out = Path(out) if out is not None else show_dir / "show.mp4"
    if out.suffix.lower() != ".mp4":
        raise InputError(f"{out}: the video is written as MP4; give a name ending in .mp4")
    parse_camera(opts.camera, len(show.get("dancers", [])))
    ffmpeg, chromium, sync_playwright = _tools()
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = out.with_name(f".{out.stem}.rendering.mp4")
    try:
        with tempfile.TemporaryDirectory(prefix="gunbu-render-") as tmp:
            html = write_viewer(
                show_dir / "show.json", show_dir / "scene.glb", None, Path(tmp) / "render.html",
                characters=opts.characters, n_dancers=len(show.get("dancers", [])),
            )  # fmt: skip
            _reuse_characters(show_dir, html, opts)
            _render(html, partial, show_dir, show, opts, (ffmpeg, chromium, sync_playwright), progress)
        os.replace(partial, out)
    finally:
        partial.unlink(missing_ok=True)
    progress.result(f"video: {out}")
    return out


def _reuse_characters(show_dir: Path, html: Path, opts: RenderOptions) -> None:
    """Without --character(s), the characters the show was generated with (kept in its show.html)."""
    element = None if opts.characters else characters_element_of(show_dir / "show.html")
    if element:
        html.write_text(embed_element(html.read_text(encoding="utf-8"), element), encoding="utf-8")


def _render(
    html: Path,
    partial: Path,
    show_dir: Path,
    show: dict[str, Any],
    opts: RenderOptions,
    tools: tuple[str, str, Any],
    progress: Progress,
) -> None:
    ffmpeg, chromium, sync_playwright = tools
    w, h = opts.size
    with sync_playwright() as pw:
        browsers: list[Any] = []
        try:
            pages = []
            for _ in range(max(1, opts.workers)):
                try:
                    browsers.append(
                        pw.chromium.launch(executable_path=chromium, headless=True, args=list(CHROMIUM_ARGS))
                    )
                except Exception as e:  # Playwright's own error type: the browser did not start
                    raise InputError(
                        f"Chromium ({chromium}) did not start: {str(e).splitlines()[0]}"
                    ) from None
                context = browsers[-1].new_context(viewport={"width": w, "height": h}, device_scale_factor=1)
                page, total = _open_page(context, html, opts)
                pages.append(page)
            first = min(int(round(opts.start_s * opts.fps)), total - 1)
            wanted = range(
                first, total if opts.length_s is None else min(total, first + int(opts.length_s * opts.fps))
            )
            progress.info(f"rendering {len(wanted)} frames at {w}x{h}, {opts.fps} fps, camera {opts.camera}")
            audio = _audio_args(show_dir, show, first / opts.fps)
            capture = str(pages[0].evaluate("() => window.__gunbuRender.capture"))
            cmd = ffmpeg_command(ffmpeg, opts.fps, len(wanted), audio, partial, capture)
            with subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE) as proc:
                try:
                    _frames_to_ffmpeg(pages, proc, wanted, _Bar(progress, len(wanted)))
                except BaseException as e:
                    proc.kill()
                    # The killed ffmpeg's pipe may still hold frame bytes: closing it would raise
                    # BrokenPipeError over the real error (seen once in a fresh clone's make test).
                    with contextlib.suppress(OSError):
                        if proc.stdin is not None:
                            proc.stdin.close()
                    if type(e).__module__.startswith("playwright"):  # the page failed or the browser died
                        why = re.sub(r"^\w+\.\w+: ", "", str(e).splitlines()[0])  # "Page.evaluate: …"
                        raise GunbuError(f"Chromium stopped rendering: {why}") from None
                    raise
                err = proc.stderr.read().decode("utf-8", "replace") if proc.stderr else ""
                if proc.wait() != 0:
                    raise GunbuError(f"ffmpeg failed: {' '.join(err.split())[-300:] or proc.returncode}")
        finally:
            for browser in browsers:
                browser.close()
