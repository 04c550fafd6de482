"""``mgc check FILE|DIR…``: parse and check `.mg` files (a folder: every `.mg` file under it); gcc-style
diagnostics or ``--format json``.

Exit 0 when no file has an error (warnings allowed), 1 when any has, 2 for usage errors (argparse).
JSON: ``{"files": [{"path", "diagnostics": [{"severity", "code", "message", "line", "column", "end_line",
"end_column"}]}]}`` (docs/cli.md).
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

from dsl import check_file
from dsl.core import Diagnostic, Severity, Span, error

from mgc.output import emit_json, format_diagnostics

JSON_KEYS = ("severity", "code", "message", "line", "column", "end_line", "end_column")


def register(subparsers) -> None:
    p = subparsers.add_parser("check", help="parse and check .mg files",
                              description="Parse and check .mg files; report every error with file:line:col.")
    p.add_argument("files", nargs="+", metavar="FILE.mg|DIR",
                   help="files to check; a folder stands for every .mg file under it (hidden folders skipped)")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.set_defaults(func=run)


def diagnostic_json(d: Diagnostic) -> dict:
    full = d.to_json()
    return {k: full[k] for k in JSON_KEYS}


def mg_files(folder: str) -> list[str]:
    """Every `.mg` file under `folder`, sorted, hidden folders (``.git``, ``.venv``) skipped, links to folders
    not followed (no loops)."""
    found = []
    for root, dirs, files in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        found.extend(os.path.join(root, f) for f in sorted(files) if f.endswith(".mg") and not f.startswith("."))
    return found


def expand(paths: list[str]) -> list[tuple[str, list[Diagnostic] | None]]:
    """The files to check: each path, a folder replaced by its `.mg` files (E007 for a folder with none)."""
    out: list[tuple[str, list[Diagnostic] | None]] = []
    for path in paths:
        if Path(path).is_dir():
            inside = mg_files(path)
            if not inside:
                out.append((path, [error("E007", "a folder with no .mg file in it", Span.unknown(path))]))
            out.extend((f, None) for f in inside)
        else:
            out.append((path, None))
    return out


def run(args) -> int:
    results = [(path, found if found is not None else check_file(path)[1]) for path, found in expand(args.files)]
    errors = sum(d.severity == Severity.ERROR for _, ds in results for d in ds)
    warnings = sum(d.severity == Severity.WARNING for _, ds in results for d in ds)
    if args.format == "json":
        emit_json({"files": [{"path": path, "diagnostics": [diagnostic_json(d) for d in ds]}
                             for path, ds in results]})
    else:
        for text in format_diagnostics(d for _, ds in results for d in ds):
            sys.stderr.write(text + "\n")
        n = len(results)
        counts = [f"{errors} error{'s' * (errors != 1)}"] + (
            [f"{warnings} warning{'s' * (warnings != 1)}"] if warnings else [])
        print(f"{n} file{'s' * (n != 1)} checked: {', '.join(counts) if errors or warnings else 'no errors'}")
    return 1 if errors else 0
