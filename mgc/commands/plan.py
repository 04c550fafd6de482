"""``mgc plan FILE.mg "COMMAND"`` / ``--task 'pick_up(block1)'``: an HTN plan and its decomposition tree.

The command is translated with the file's CCG lexicon (`dsl.ccg.parse_command`, seed 000 Sections IV–V.C);
``--task`` (repeatable, in sequence) names the tasks directly; with neither, the file's own initial network
(``init tasks …``) is planned. The plan is verified by the independent checker
(`dsl.htn.checker`) before it is printed. ``--format json`` prints
``{"plan": [{"action", "args"}], "tree": [...], "network": {...}, "verified": true}`` (docs/cli.md).
``mgc plan --check PLAN.json FILE.mg`` checks a plan from anywhere against the domain instead.

Exit 0 with a plan (or a valid plan with --check); 1 when no plan exists — with the deepest failure as the
explanation — or the node limit is reached, on an invalid plan, a bad command, task or .mg file; 2 on usage
errors.
"""
from __future__ import annotations

import argparse
import sys

from dsl.core import Diagnostic, MgError, Span, error
from dsl.frontend import decode_source
from dsl.htn import MAX_DEPTH, MAX_MEMORY_MB, MAX_NODES, NoPlan, Plan, PlanLimitExceeded, STRATEGIES, plan
from dsl.request import task_request

from mgc.batch import CONNECT_TIMEOUT
from mgc.commands._args import output_path, positive_float, positive_int
from mgc.output import atomic_write, emit_json, json_text, print_diagnostics, read_json


def register(subparsers) -> None:
    p = subparsers.add_parser("plan", help="HTN plan for a command or task, verified before it is printed",
                              description="HTN planning (seed 000, Section V.B): partial-order forward "
                                          "decomposition of the command's task network into primitive actions.")
    p.add_argument("file", nargs="?", metavar="FILE.mg")
    p.add_argument("--hddl", nargs=2, metavar=("DOMAIN.hddl", "PROBLEM.hddl"),
                   help="plan an HDDL problem's :htn directly (instead of FILE.mg)")
    p.add_argument("command", nargs="?", metavar="COMMAND",
                   help="an operator command in the file's controlled language, e.g. \"pick up the block\"")
    p.add_argument("--task", action="append", default=[], metavar="TASK",
                   help="a task such as 'pick_up(block1)' instead of a command (repeatable: done in sequence)")
    p.add_argument("--check", metavar="PLAN.json",
                   help="check the plan in PLAN.json (the JSON of `mgc plan --format json`) instead of planning")
    p.add_argument("--reading", type=positive_int, metavar="N", help="reading N of an ambiguous command")
    p.add_argument("--max-nodes", type=positive_int, default=MAX_NODES, metavar="N",
                   help=f"search nodes before giving up (default {MAX_NODES})")
    p.add_argument("--max-depth", type=positive_int, default=MAX_DEPTH, metavar="N",
                   help=f"steps on one branch of the depth-first search before cutting it (default {MAX_DEPTH})")
    p.add_argument("--max-memory", type=positive_int, default=MAX_MEMORY_MB, metavar="MB",
                   help=f"resident memory (MiB) past which planning stops with E306 (default {MAX_MEMORY_MB})")
    p.add_argument("--timeout", type=positive_float, metavar="SECONDS",
                   help="CPU seconds of planning past which it stops with E307 (default: none)")
    p.add_argument("--search", choices=STRATEGIES, default="portfolio",
                   help="portfolio (default): depth-first and heuristic progression search in turns; or one alone")
    p.add_argument("-o", "--output", type=output_path, metavar="OUT.json",
                   help="also write the plan's JSON to OUT.json; with --batch: the output folder (default mgc-batch)")
    p.add_argument("--format", choices=("text", "json", "ipc"), default="text",
                   help="ipc: the IPC 2020 HTN plan format (==> … <==)")
    batch = p.add_argument_group("many problems at once (docs/cli.md, \"mgc plan --batch\")")
    batch.add_argument("--batch", metavar="DIR",
                       help="plan every problem under DIR (HDDL domain/problem pairs, .mg files with init tasks) "
                            "into OUT/results.jsonl and OUT/plans/; a re-run skips the problems already done")
    batch.add_argument("--cluster", metavar="ADDRESS",
                       help="the Dask scheduler to run on (e.g. tcp://host:8786; default: a local cluster)")
    batch.add_argument("--workers", type=positive_int, metavar="N",
                       help="problems at a time on the local cluster (default: one per core)")
    batch.add_argument("--wall-limit", type=positive_float, metavar="SECONDS",
                       help="wall-clock seconds after which a problem is killed (default: twice --timeout plus 60)")
    batch.add_argument("--connect-timeout", type=positive_float, default=CONNECT_TIMEOUT, metavar="SECONDS",
                       help=f"seconds to wait for the scheduler at --cluster (default {CONNECT_TIMEOUT:g})")
    batch.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(func=run)



def run(args: argparse.Namespace) -> int:
    from mgc.hddl_cli import load_domain, render_ipc

    if args.batch is not None:
        from mgc.commands._batch import run_batch_command

        return run_batch_command(args)
    if args.cluster or args.workers or args.wall_limit:
        raise MgError(error("E301", "--cluster, --workers and --wall-limit go with --batch DIR",
                            Span.unknown("<command line>")))
    domain, imported = load_domain(args)
    if args.check:
        return _check(domain, args, imported)
    network = _network(domain, args)
    try:
        found = plan(domain, network, max_nodes=args.max_nodes, max_depth=args.max_depth,
                     max_memory_mb=args.max_memory, timeout=args.timeout, strategy=args.search)
    except (NoPlan, PlanLimitExceeded) as exc:
        if args.format == "json":
            emit_json({"plan": None, "verified": False, "network": network.to_json(),
                       "failure": exc.failure.to_json() if exc.failure else None,
                       "diagnostics": [dict(d.to_json(), file=d.span.file) for d in exc.diagnostics]})
        else:
            print_diagnostics(exc.diagnostics)
        return 1
    document = dict(found.to_json(), nodes=found.nodes, search=found.search, ground=found.ground)
    if args.output:
        atomic_write(args.output, json_text(document) + "\n")
    if args.format == "json":
        emit_json(document)
    elif args.format == "ipc":
        sys.stdout.write(render_ipc(found, imported, domain))
    else:
        _print_plan(found)
    return 0


def _network(domain, args: argparse.Namespace):
    """The command, the --task terms, or the file's own ``init tasks`` (`dsl.request.task_request`)."""
    return task_request(domain, args.command, args.task, reading=args.reading).require()


def _print_plan(found: Plan) -> None:
    out = sys.stdout
    out.write(f"plan ({len(found.actions)} actions, verified):\n")
    for i, action in enumerate(found.actions, start=1):
        out.write(f"  {i:>3}. {action}\n")
    out.write("decomposition:\n")

    todo = [(root, 0) for root in reversed(found.tree)]      # depth first, without recursion
    while todo:
        node, depth = todo.pop()
        # indentation shows the depth up to MAX_INDENT levels; deeper lines say it in words (recursive plans
        # nest one level per decomposition, and indenting all of them would grow with the square of the depth)
        pad = "  " * (min(depth, MAX_INDENT) + 1) + (f"[depth {depth}] " if depth > MAX_INDENT else "")
        if node.primitive:
            out.write(f"{pad}{node.label}: {node.task}  [step {node.step + 1}]\n")
        else:
            out.write(f"{pad}{node.label}: {node.task}  by {node.method}\n")
            todo.extend((child, depth + 1) for child in reversed(node.children))


MAX_INDENT = 40
"""Tree levels the text rendering of a plan indents; deeper ones are labelled with their depth."""


def _check(domain, args: argparse.Namespace, imported=None) -> int:
    from dsl.htn import check_plan

    from mgc.hddl_cli import ipc_document

    try:
        with open(args.check, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise MgError(error("E304", f"cannot read {args.check}: {exc.strerror}", Span.unknown(args.check))) from None
    text, problems = decode_source(data, args.check)      # E006 at the first byte that is not UTF-8
    if text is None:
        raise MgError(problems)
    document = ipc_document(text, args.check, domain, imported) if text.lstrip().startswith("==>") \
        else read_json(text, args.check)       # the IPC 2020 plan format, or the JSON of --format json
    if not isinstance(document, dict):
        raise MgError(error("E304", "expected a JSON object with plan, network and tree", Span(args.check, 1, 1, 1, 2)))
    problems = check_plan(domain, document)
    listed = document.get("plan")
    steps = len(listed) if isinstance(listed, list) else 0      # the checker reports any other shape
    if args.format == "json":
        emit_json({"valid": not problems, "actions": steps, "problems": [p.to_json() for p in problems]})
    elif problems:
        diagnostics: list[Diagnostic] = [error("E305", str(p), Span.unknown(args.check)) for p in problems]
        print_diagnostics(diagnostics)
    else:
        print(f"{args.check}: valid plan of {steps} actions for {args.file or args.hddl[1]}")
    return 1 if problems else 0
