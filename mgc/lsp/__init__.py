"""The `.mg` language server (`mgc lsp`): diagnostics, hover, definition, references, rename, completion,
outline, semantic tokens, folding and formatting over LSP (pygls). `mgc.lsp.server.serve()` runs it on stdio;
the model of a file is `mgc.lsp.index`, position conversion `mgc.lsp.positions`.

Public names:

- `serve`: Run the language server over stdio until the client exits it
"""
from __future__ import annotations

from .server import serve

__all__ = ["serve"]
