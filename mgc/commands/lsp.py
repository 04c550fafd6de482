"""``mgc lsp``: the language server for editors, over stdio (docs/editors.md shows the editor set-up)."""
from __future__ import annotations


def register(subparsers) -> None:
    p = subparsers.add_parser("lsp", help="language server for editors (LSP over stdio)",
                              description="Run the .mg language server on stdin/stdout (for editors).")
    p.add_argument("--stdio", action="store_true", help="speak LSP on stdin/stdout (the default and only mode)")
    p.set_defaults(func=run)


def run(args) -> int:
    from mgc.lsp import serve
    serve()
    return 0
