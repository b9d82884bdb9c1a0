"""The studio's web app (Starlette): the show's page, the show and edits documents, re-plan, save.

Security, for a server on a shared machine: it is bound to 127.0.0.1 only (:mod:`gunbu.studio.serve`);
every request must carry this run's random token (``?token=`` or the ``X-Gunbu-Token`` header), else
403; the Host header must be the loopback one (no DNS rebinding); bodies must be ``gunbu.edits/1``
JSON of at most :data:`MAX_BODY_BYTES`, else 400 naming the bad field; files are served only from
inside the show folder, and the only files written are the show folder's and the edits file.
"""

from __future__ import annotations

import json
import secrets
from pathlib import Path
from typing import Any

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import FileResponse, HTMLResponse, JSONResponse, PlainTextResponse, Response
from starlette.routing import Route
from starlette.types import ASGIApp, Receive, Scope, Send

from gunbu.errors import GunbuError
from gunbu.studio.session import Session

MAX_BODY_BYTES = 2_000_000
TOKEN_HEADER = "x-gunbu-token"
LOOPBACK_HOSTS = ["127.0.0.1", "localhost"]


def new_token() -> str:
    return secrets.token_urlsafe(24)


class TokenGate:
    """Refuses (403) every request that does not carry the run's token."""

    def __init__(self, app: ASGIApp, token: str) -> None:
        self.app, self.token = app, token

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http":
            request = Request(scope)
            given = request.headers.get(TOKEN_HEADER) or request.query_params.get("token") or ""
            if not secrets.compare_digest(given.encode(), self.token.encode()):
                response = PlainTextResponse(
                    "gunbu studio: this request has no valid token; open the URL 'gunbu studio' printed",
                    status_code=403,
                )
                await response(scope, receive, send)
                return
        await self.app(scope, receive, send)


def _error(message: str, status: int = 400) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status)


async def _body_json(request: Request) -> Any:
    if "application/json" not in request.headers.get("content-type", ""):
        raise _Refused("send the edits as application/json")
    body = await request.body()
    if len(body) > MAX_BODY_BYTES:
        raise _Refused(f"the edits are larger than {MAX_BODY_BYTES // 1_000_000} MB", 413)
    try:
        return json.loads(body)
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise _Refused(f"the body is not JSON ({exc.__class__.__name__})") from None


class _Refused(Exception):
    def __init__(self, message: str, status: int = 400) -> None:
        super().__init__(message)
        self.status = status


def inside(folder: Path, relative: str) -> Path | None:
    """``folder / relative`` when it is a file inside ``folder`` (links resolved), else None."""
    root = folder.resolve()
    try:
        path = (root / relative).resolve()
    except (OSError, RuntimeError, ValueError):
        return None
    return path if path.is_relative_to(root) and path != root else None


def create_app(session: Session, token: str) -> Starlette:
    """The studio for ``session``, answering only requests with ``token``."""

    async def page(request: Request) -> Response:
        return HTMLResponse(await run_in_threadpool(session.page), headers={"Cache-Control": "no-store"})

    async def preview(request: Request) -> Response:
        await run_in_threadpool(session.make_preview)
        return JSONResponse({"revision": session.revision})

    async def show(request: Request) -> Response:
        return JSONResponse(session.show)

    async def edits(request: Request) -> Response:
        return JSONResponse(session.edits_document())

    async def library(request: Request) -> Response:
        return JSONResponse({"moves": session.moves(), "shapes": await run_in_threadpool(session.shapes)})

    async def replan(request: Request) -> Response:
        return await _run(request, session.replan)

    async def save(request: Request) -> Response:
        return await _run(request, session.save)

    async def files(request: Request) -> Response:
        path = inside(session.folder, request.path_params["path"])
        if path is None:
            return PlainTextResponse(
                "gunbu studio: only files of the show folder are served", status_code=403
            )
        if not path.is_file():
            return PlainTextResponse("gunbu studio: no such file in the show folder", status_code=404)
        return FileResponse(path, headers={"Cache-Control": "no-store"})

    routes = [
        Route("/", page),
        Route("/api/show", show),
        Route("/api/edits", edits),
        Route("/api/library", library),
        Route("/api/replan", replan, methods=["POST"]),
        Route("/api/save", save, methods=["POST"]),
        Route("/api/preview", preview, methods=["POST"]),
        Route("/files/{path:path}", files),
    ]
    middleware = [
        Middleware(TrustedHostMiddleware, allowed_hosts=LOOPBACK_HOSTS),
        Middleware(TokenGate, token=token),
    ]
    return Starlette(routes=routes, middleware=middleware)


async def _run(request: Request, action: Any) -> Response:
    try:
        doc = await _body_json(request)
        show = await run_in_threadpool(action, doc)
    except _Refused as exc:
        return _error(str(exc), exc.status)
    except GunbuError as exc:
        return _error(str(exc))
    return JSONResponse(show)
