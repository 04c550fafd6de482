"""Who may talk to the console: the session token in the URL, and requests from the console's own origin only.

A web page the operator happens to visit can send requests to 127.0.0.1 and open websockets there; it must not
be able to drive the arm. Every HTTP request and websocket handshake is checked before viser sees it:

- the first path segment is the session token (``http://127.0.0.1:PORT/TOKEN/``; viser's client opens its
  websocket on the page's own path, ``ws://127.0.0.1:PORT/TOKEN``) — compared in constant time, then stripped;
- the ``Host`` header names the console (``127.0.0.1:PORT``, ``localhost:PORT``, ``[::1]:PORT`` or the
  ``--host`` address): a DNS-rebinding page presents its own name and is refused; bound to every interface
  (``--host 0.0.0.0``) any name is accepted and the token alone guards;
- an ``Origin`` header, when present (browsers send one on every websocket handshake and cross-origin request),
  is ``http://`` + that ``Host``.

Refusals are ``403 Forbidden`` with a one-line reason. viser has no hook for its handshake (its HTTP handler is
a closure it passes to ``websockets.asyncio.server.serve`` as ``process_request``), so `guarded_serve` wraps that
function while the `ViserServer` starts — the check runs inside the same handshake, on the same port, and
websockets answers each plain HTTP request on a connection of its own, so no later request slips past the first.
"""
from __future__ import annotations

import dataclasses
import hmac
import http
import secrets
import threading
from contextlib import contextmanager
from typing import Callable

TOKEN_BYTES = 18
"""Random bytes of a session token (144 bits, URL-safe base64)."""

_PATCH = threading.Lock()


def new_token() -> str:
    return secrets.token_urlsafe(TOKEN_BYTES)


@dataclasses.dataclass
class Gate:
    """The check for one console: its token, the address it is bound to and (once known) its port."""

    token: str
    host: str
    port: int | None = None
    refused: int = 0

    def hosts(self) -> set[str] | None:
        """The ``Host`` values that name the console, or None when any name is accepted."""
        if self.port is None:
            return set()
        if self.host in ("0.0.0.0", "::", ""):
            return None
        names = {"127.0.0.1", "localhost", "[::1]", self.host if ":" not in self.host else f"[{self.host}]"}
        return {f"{n}:{self.port}" for n in names}

    def check(self, path: str, headers) -> tuple[str | None, str]:
        """(None, the path without the token) for a request from the console's origin, else (why, "")."""
        host = headers.get("Host", "")
        allowed = self.hosts()
        if allowed is not None and host not in allowed:
            return f"Host {host!r} is not this console", ""
        origin = headers.get("Origin")
        if origin is not None and origin != f"http://{host}":
            return f"Origin {origin!r} is not this console's", ""
        first, _, rest = path.lstrip("/").partition("/")
        first = first.partition("?")[0]
        if not hmac.compare_digest(first.encode(), self.token.encode()):
            return "the session token is missing or wrong (use the URL mgc teleop printed)", ""
        return None, "/" + rest

    def wrap(self, process_request: Callable | None) -> Callable:
        """viser's ``process_request`` behind the check."""
        from websockets.datastructures import Headers
        from websockets.http11 import Response

        def guarded(connection, request):
            why, path = self.check(request.path, request.headers)
            if why is not None:
                self.refused += 1
                body = f"403 Forbidden: {why}\n".encode()
                return Response(http.HTTPStatus.FORBIDDEN, "Forbidden", Headers(
                    [("Content-Type", "text/plain; charset=utf-8"), ("Content-Length", str(len(body)))]), body)
            if process_request is None:
                return None
            return process_request(connection, dataclasses.replace(request, path=path))
        return guarded


@contextmanager
def guarded_serve(gate: Gate):
    """While the block runs, websocket servers started through ``websockets.asyncio.server.serve`` check every
    request with `gate` first (see the module docstring)."""
    import websockets.asyncio.server as ws_server

    with _PATCH:
        original = ws_server.serve

        def serve(*args, process_request=None, **kwargs):
            return original(*args, process_request=gate.wrap(process_request), **kwargs)

        ws_server.serve = serve
        try:
            yield
        finally:
            ws_server.serve = original
