"""The language server's input stream with bounds: a client that announces a message larger than
`MAX_MESSAGE_BYTES`, or sends a header line longer than `MAX_HEADER_BYTES`, ends the session with one located
error instead of making the server try to allocate what it claims (``Content-Length: 99999999999999`` was an
out-of-memory E012).

>>> import io
>>> stream = BoundedInput(io.BytesIO(b"Content-Length: 2\\r\\n\\r\\n{}"))
>>> stream.readline(), stream.readline(), stream.read(2), stream.refused
(b'Content-Length: 2\\r\\n', b'\\r\\n', b'{}', None)
>>> stream = BoundedInput(io.BytesIO(b"Content-Length: 99999999999999\\r\\n\\r\\n{}"))
>>> _ = stream.readline(), stream.readline()
>>> stream.read(99999999999999), stream.refused.code
(b'', 'E015')
"""
from __future__ import annotations

from typing import BinaryIO

from dsl.core import Diagnostic, Span, error

MAX_MESSAGE_BYTES = 64 * 1024 * 1024
"""The largest LSP message body read (64 MiB): a `.mg` document sent whole in didOpen is far smaller (the front
end checks a 10,000-line file of 334 kB in under a second), and decoding a body costs several times its size in
memory."""

MAX_HEADER_BYTES = 64 * 1024
"""The longest header line read: LSP headers are ``Content-Length`` and ``Content-Type``, a few dozen bytes."""

STREAM = "<stdin>"


class BoundedInput:
    """`stdin` for pygls's reader: ``readline`` and ``read`` as the raw stream's, except that a line or a body
    over its bound reads as the end of input (pygls then shuts down) and leaves the reason in `refused`."""

    def __init__(self, raw: BinaryIO, max_message: int = MAX_MESSAGE_BYTES, max_header: int = MAX_HEADER_BYTES):
        self.raw, self.max_message, self.max_header = raw, max_message, max_header
        self.refused: Diagnostic | None = None

    def readline(self) -> bytes:
        if self.refused is not None:
            return b""
        line = self.raw.readline(self.max_header + 1)
        if len(line) > self.max_header:
            return self._refuse(f"sent a header line longer than {self.max_header} bytes (MAX_HEADER_BYTES)")
        return line

    def read(self, size: int) -> bytes:
        if self.refused is not None:
            return b""
        if size > self.max_message:
            return self._refuse(f"announced a message of {size} bytes, over the limit of {self.max_message} "
                                "(MAX_MESSAGE_BYTES)")
        return self.raw.read(size)

    def _refuse(self, what: str) -> bytes:
        self.refused = error("E015", f"the language client {what}; the session ends",
                             Span.unknown(STREAM))
        return b""
