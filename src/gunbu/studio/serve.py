"""``gunbu studio SONG|SHOWDIR``: the show folder made ready, then the app served on 127.0.0.1."""

from __future__ import annotations

import argparse
import socket
import webbrowser
from pathlib import Path

from gunbu.errors import InputError
from gunbu.progress import Progress

HOST = "127.0.0.1"  # never another interface: the studio is for the person at this machine


def show_folder(args: argparse.Namespace, progress: Progress) -> tuple[Path, Path | None]:
    """(the folder to edit, the song or None): SHOWDIR itself, or SONG's show (generated first when
    there is none)."""
    target = Path(args.target)
    if target.is_dir():
        if not (target / "show.json").is_file():
            raise InputError(
                f"{target}: no show.json here; give a folder written by 'gunbu generate' or a song"
            )
        return target, None
    from gunbu.pipeline import ShowOptions, check_song_path, generate  # the stages (2 s): only for a song

    song = check_song_path(target)
    folder = Path(args.out) if args.out is not None else Path("out") / song.stem
    if (folder / "show.json").is_file():
        progress.info(f"editing the show already in {folder} (delete it to generate again)")
        return folder, song
    edits = args.edits if args.edits is not None and Path(args.edits).exists() else None
    opts = ShowOptions(
        dancers=args.dancers, seed=args.seed, edits=edits, lang=getattr(args, "lang", None) or "en"
    )
    return generate(song, folder, opts, progress), song


def serve(args: argparse.Namespace, progress: Progress) -> None:
    if not 0 <= args.port <= 65535:
        raise InputError(f"--port must be 0..65535, got {args.port}")
    folder, song = show_folder(args, progress)
    import uvicorn  # after the folder is checked: a bad argument fails before the server loads

    from gunbu.studio.app import create_app, new_token
    from gunbu.studio.session import open_session

    session = open_session(folder, args.edits, song, getattr(args, "lang", None))
    token = new_token()
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((HOST, args.port))
    except OSError as exc:
        raise InputError(
            f"--port {args.port}: cannot listen there ({exc.strerror}); choose another"
        ) from None
    port = sock.getsockname()[1]
    url = f"http://{HOST}:{port}/?token={token}" + (
        f"&lang={args.lang}" if getattr(args, "lang", None) else ""
    )
    progress.result(f"studio: {url}")
    progress.info(f"editing {folder}; edits are saved to {session.edits_path}; Ctrl-C stops")
    if not args.no_browser:
        webbrowser.open(url)
    config = uvicorn.Config(create_app(session, token), log_level="warning", lifespan="off")
    try:
        uvicorn.Server(config).run(sockets=[sock])
    except KeyboardInterrupt:
        pass
    progress.info("studio stopped")
