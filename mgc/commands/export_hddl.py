"""``mgc export-hddl FILE.mg [--task TASK…] [-o DOMAIN.hddl] [--problem PROBLEM.hddl]``: the file's HTN domain
as HDDL.

Writes the domain and the problem (objects, ``init``, and as ``:htn`` the ``--task`` terms in sequence or else
the file's ``init tasks``; W964 when there is neither) atomically; without ``-o`` prints both. The export is
read back with the HDDL reader before it is written (E960 if its ``:htn`` would not read back). Affordances become static ``affords_ACTION`` preconditions; constructs without planning
meaning (lexicon, recognition, automata, grammars, claims) are left out with warning W963 (``--strict``: error
E959). ``--format json`` prints ``{"domain", "problem", "warnings"}`` (file paths when written, else texts).
Exit 0 on success, 1 on an error, 2 on usage errors.
"""
from __future__ import annotations

import sys
from pathlib import Path

from dsl.hddl import export_hddl
from dsl.request import task_request

from mgc.output import atomic_write, emit_json, print_diagnostics
from mgc.commands._args import output_path


def register(subparsers) -> None:
    p = subparsers.add_parser("export-hddl", help=".mg HTN domain → HDDL domain and problem files",
                              description="Export the HTN part of a .mg file as an HDDL domain and problem.")
    p.add_argument("file", metavar="FILE.mg")
    p.add_argument("-o", "--output", type=output_path, metavar="DOMAIN.hddl", help="write the domain here")
    p.add_argument("--problem", type=output_path, metavar="PROBLEM.hddl",
                   help="write the problem here (default with -o: DOMAIN-problem.hddl next to it)")
    p.add_argument("--task", action="append", default=[], metavar="TASK",
                   help="the problem's :htn: a task such as 'pick_up(block1)' (repeatable: in sequence; "
                        "default: the file's `init tasks`)")
    p.add_argument("--strict", action="store_true", help="fail on constructs HDDL cannot carry instead of warning")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.set_defaults(func=run)


def run(args) -> int:
    import dsl

    domain = dsl.load(args.file)
    network = task_request(domain, tasks=args.task).require() if args.task else None
    exported = export_hddl(domain, strict=args.strict, network=network)
    problem = args.problem
    if args.output:  # first: a folder or device given as the output is refused (E011) before a name is derived
        atomic_write(args.output, exported.domain_text)
    if args.output and not problem:
        out = Path(args.output)
        problem = str(out.with_name(f"{out.stem}-problem{out.suffix or '.hddl'}"))
    if problem:
        atomic_write(problem, exported.problem_text)
    if args.format == "json":
        emit_json({"domain": args.output or exported.domain_text, "problem": problem or exported.problem_text,
                   "warnings": [dict(w.to_json(), file=w.span.file) for w in exported.warnings]})
        return 0
    print_diagnostics(exported.warnings)
    if not args.output:
        sys.stdout.write(exported.domain_text)
    if not problem:
        sys.stdout.write(exported.problem_text)
    if args.output or problem:
        print(f"{args.file}: HDDL written to {', '.join(x for x in (args.output, problem) if x)}")
    return 0
