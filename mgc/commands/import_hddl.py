"""``mgc import-hddl DOMAIN.hddl [PROBLEM.hddl] -o OUT.mg``: an HDDL domain (and problem) as a `.mg` file.

The problem's ``:htn`` becomes the file's ``init tasks`` network, so ``mgc plan OUT.mg`` plans it; its
``:goal`` a final action. The output is checked by the `.mg` front end before it is written (atomically).
Warnings (a problem written for another domain name) go to stderr. ``--format json`` prints
``{"output", "domain", "operators", "tasks", "methods", "objects", "network", "warnings": [...]}``.
Exit 0 on success, 1 on an error (located file:line:col), 2 on usage errors.
"""
from __future__ import annotations

import sys

from dsl.hddl import hddl_to_mg

from mgc.output import atomic_write, emit_json, print_diagnostics
from mgc.commands._args import output_path


def register(subparsers) -> None:
    p = subparsers.add_parser("import-hddl", help="HDDL domain (and problem) → .mg file",
                              description="Import an HDDL domain and problem (the IPC HTN fragment) as .mg.")
    p.add_argument("domain", metavar="DOMAIN.hddl")
    p.add_argument("problem", nargs="?", metavar="PROBLEM.hddl")
    p.add_argument("-o", "--output", type=output_path, metavar="OUT.mg", help="write here (default: print the .mg text)")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.set_defaults(func=run)


def run(args) -> int:
    text, imported = hddl_to_mg(args.domain, args.problem)
    if args.output:
        atomic_write(args.output, text)
    d = imported.domain
    if args.format == "json":
        emit_json({"output": args.output, "domain": d.name, "operators": len(d.operators), "tasks": len(d.tasks),
                   "methods": len(d.methods), "objects": len(d.objects),
                   "network": d.network.to_json() if d.network is not None else None,
                   "warnings": [dict(w.to_json(), file=w.span.file) for w in imported.warnings],
                   **({} if args.output else {"mg": text})})
        return 0
    print_diagnostics(imported.warnings)
    if args.output:
        print(f"{args.output}: domain {d.name} with {len(d.operators)} actions, {len(d.tasks)} tasks, "
              f"{len(d.methods)} methods, {len(d.objects)} objects")
    else:
        sys.stdout.write(text)
    return 0
