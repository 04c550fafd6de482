"""``mgc fmt FILE… [--check] [--stdout]``: the canonical layout of `.mg` files (`dsl.frontend.fmt`).

Without `--check` each file that is not in the canonical layout is rewritten in place (atomically); `-` reads
standard input and prints the formatted text (for an editor's format program). With
`--check` nothing is written and the exit code is 1 when any file would change (for CI). A file that does not
parse is left alone and its syntax errors are printed; the exit code is then 1. JSON (``--format json``):
``{"files": [{"path", "changed", "diagnostics": [...]}]}`` (docs/cli.md).
"""
from __future__ import annotations

import sys


def register(subparsers) -> None:
    p = subparsers.add_parser("fmt", help="format .mg files in the canonical layout",
                              description="Rewrite .mg files in the one canonical layout (comments kept).")
    p.add_argument("files", nargs="+", metavar="FILE.mg", help="files to format ('-': standard input)")
    p.add_argument("--check", action="store_true", help="write nothing; exit 1 if a file is not formatted")
    p.add_argument("--stdout", action="store_true", help="print the formatted text instead of writing files")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.set_defaults(func=run)


def run(args) -> int:
    from dsl.core import MgError
    from dsl.frontend import format_source
    from dsl.frontend import check_file, decode_source

    from mgc.output import atomic_write, emit_json, format_diagnostics
    from mgc.commands.check import diagnostic_json

    rows = []
    failed = False
    for path in args.files:
        try:
            if path == "-":  # standard input to standard output (an editor's format program)
                text, diagnostics = decode_source(sys.stdin.buffer.read(), "<stdin>")
            else:
                with open(path, "rb") as fh:
                    text, diagnostics = decode_source(fh.read(), path)
        except OSError:
            text, diagnostics = None, check_file(path)[1]
        formatted = None
        if text is not None:
            try:
                formatted = format_source(text, "<stdin>" if path == "-" else path)
            except MgError as exc:
                diagnostics = exc.diagnostics
        changed = formatted is not None and formatted != text
        if formatted is None:
            failed = True
        elif changed and args.check:
            failed = True
        elif args.stdout or path == "-":
            sys.stdout.write(formatted)
            changed = changed and path != "-"
        elif changed:
            atomic_write(path, formatted)
        rows.append((path, changed, diagnostics))
    if args.format == "json":
        emit_json({"files": [{"path": p, "changed": c, "diagnostics": [diagnostic_json(d) for d in ds]}
                             for p, c, ds in rows]})
    else:
        for path, changed, diagnostics in rows:
            for text in format_diagnostics(diagnostics):
                sys.stderr.write(text + "\n")
            if changed and args.check:
                print(f"{path}: not formatted")
            elif changed and not args.stdout:
                print(f"{path}: formatted")
    return 1 if failed else 0
