"""``mgc check FILE…``: parse and check `.mg` files; gcc-style diagnostics or ``--format json``.

Exit 0 when no file has an error (warnings allowed), 1 when any has, 2 for usage errors (argparse).
JSON: ``{"files": [{"path", "diagnostics": [{"severity", "code", "message", "line", "column", "end_line",
"end_column"}]}]}`` (docs/cli.md).
"""
from __future__ import annotations

import sys

from dsl import check_file
from dsl.core import Diagnostic, Severity

from mgc.output import emit_json, format_diagnostic

JSON_KEYS = ("severity", "code", "message", "line", "column", "end_line", "end_column")


def register(subparsers) -> None:
    p = subparsers.add_parser("check", help="parse and check .mg files",
                              description="Parse and check .mg files; report every error with file:line:col.")
    p.add_argument("files", nargs="+", metavar="FILE.mg")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.set_defaults(func=run)


def diagnostic_json(d: Diagnostic) -> dict:
    full = d.to_json()
    return {k: full[k] for k in JSON_KEYS}


def run(args) -> int:
    results = [(path, check_file(path)[1]) for path in args.files]
    errors = sum(d.severity == Severity.ERROR for _, ds in results for d in ds)
    warnings = sum(d.severity == Severity.WARNING for _, ds in results for d in ds)
    if args.format == "json":
        emit_json({"files": [{"path": path, "diagnostics": [diagnostic_json(d) for d in ds]}
                             for path, ds in results]})
    else:
        for _, ds in results:
            for d in ds:
                sys.stderr.write(format_diagnostic(d) + "\n")
        n = len(results)
        counts = [f"{errors} error{'s' * (errors != 1)}"] + (
            [f"{warnings} warning{'s' * (warnings != 1)}"] if warnings else [])
        print(f"{n} file{'s' * (n != 1)} checked: {', '.join(counts) if errors or warnings else 'no errors'}")
    return 1 if errors else 0
