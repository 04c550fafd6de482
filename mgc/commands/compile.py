"""``mgc compile FILE.mg [-o OUT.json]``: the checked Domain IR as JSON (dsl.compiled.serialize; docs/cli.md).

Without ``-o`` the JSON goes to stdout. The output file is written atomically. Exit 1 when the file has
errors (they are printed as by ``mgc check``), 2 for usage errors.
"""
from __future__ import annotations

import json
import sys

from dsl import check_file
from dsl.core import MgError, Severity
from dsl.compiled import domain_to_json

from mgc.output import atomic_write, emit_json, format_diagnostics
from mgc.commands._args import output_path


def register(subparsers) -> None:
    p = subparsers.add_parser("compile", help="compile a .mg file to its Domain IR as JSON",
                              description="Check a .mg file and write its Domain IR (operators, methods, "
                                          "lexicon in β-normal form, recognition lexicon, automata, grammars) "
                                          "as JSON.")
    p.add_argument("file", metavar="FILE.mg")
    p.add_argument("-o", "--output", type=output_path, metavar="OUT.json", help="write here (atomically) instead of stdout")
    p.add_argument("--format", choices=("text", "json"), default="text",
                   help="how to report: with -o, a summary line (text) or a JSON summary")
    p.set_defaults(func=run)


def summary(doc: dict) -> dict:
    """Counts of what a compiled document holds (printed by compile and demo)."""
    keys = ("operators", "tasks", "methods", "lexicon", "automata", "grammars", "claims")
    return {k: len(doc[k]) for k in keys}


def run(args) -> int:
    domain, diagnostics = check_file(args.file)
    if domain is None:
        raise MgError([d for d in diagnostics if d.severity == Severity.ERROR])
    for text in format_diagnostics(diagnostics):
        sys.stderr.write(text + "\n")
    doc = domain_to_json(domain)
    if not args.output:
        emit_json(doc)
        return 0
    atomic_write(args.output, json.dumps(doc, ensure_ascii=False, indent=2) + "\n")
    counts = summary(doc)
    if args.format == "json":
        emit_json({"path": args.output, "name": doc["name"], "counts": counts})
    else:
        print(f"wrote {args.output}: domain {doc['name']}, "
              + ", ".join(f"{v} {k}" for k, v in counts.items()))
    return 0
