"""The command-line parts of the video and the characters: ``gunbu render`` and the
``--character``/``--characters``/``--video`` options that ``generate`` and ``demo`` share with it."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from gunbu.errors import InputError
from gunbu.progress import Progress

if TYPE_CHECKING:
    from gunbu.export.video import RenderOptions


def add_character_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--character", type=Path, metavar="FILE.vrm", help="a VRM model every dancer wears")
    p.add_argument("--characters", metavar="A.vrm,B.vrm,…", help="one VRM per dancer (cycled)")


def add_render_command(sub: Any, common: list[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "render",
        help="render a generated show as an MP4 video with its music",
        description="Render SHOWDIR's viewer frame by frame in headless Chromium and encode it with "
        "ffmpeg (H.264, the show's audio as AAC).",
        epilog="example: gunbu render out/song --size 1920x1080 --camera follow:3",
        parents=common,
    )
    p.add_argument("showdir", type=Path)
    p.add_argument("--out", type=Path, metavar="FILE.mp4", help="the video (default SHOWDIR/show.mp4)")
    p.add_argument("--size", default="1280x720", help="1280x720 (default) or 1920x1080")
    p.add_argument("--camera", default="audience", help="audience (default), top, orbit or follow:N")
    p.add_argument("--fps", type=int, default=30, help="video frames per second (default 30)")
    add_character_options(p)


def render_options(args: argparse.Namespace, characters: tuple[Path, ...]) -> RenderOptions:
    # The video stage (Playwright, ffmpeg) is imported by the commands that render, as the other stages.
    from gunbu.export.video import RenderOptions, parse_camera, parse_size

    size = parse_size(getattr(args, "size", "1280x720"))
    camera = parse_camera(getattr(args, "camera", "audience"))
    if not 1 <= args.fps <= 120:
        raise InputError(f"--fps must be between 1 and 120, got {args.fps}")
    return RenderOptions(size=size, camera=camera, fps=args.fps, characters=characters)


def render_command(args: argparse.Namespace, progress: Progress) -> None:
    """``gunbu render SHOWDIR [--out FILE.mp4] [--size WxH] [--camera C] [--fps F]``."""
    from gunbu.export.characters import parse_characters
    from gunbu.export.video import render_video

    opts = render_options(args, parse_characters(args.character, args.characters))
    render_video(args.showdir, args.out, opts, progress)
