"""``mgc plan --batch DIR``: the command's side of `mgc.batch.plan_batch` — options checked, a progress bar on a
terminal, a summary (text or ``--format json``), the input errors of the problems printed as diagnostics.

Exit 0 when every problem has a result and none is an input error or a crash (unsolved, timed-out and
over-memory problems are results, not failures of the batch); 1 otherwise; 2 on usage errors.
"""
from __future__ import annotations

import argparse
import sys
from collections import Counter

from dsl.core import Diagnostic, MgError, Span, error

from mgc.batch import PlanLimits, plan_batch
from mgc.output import emit_json, print_diagnostics
from mgc.progress import Progress

DEFAULT_OUTPUT = "mgc-batch"
"""The output folder of a batch without ``-o``."""

FAILED = ("error", "crashed")
"""Outcomes that make the batch's exit status 1: the input is bad, or the program is."""


def _conflicts(args: argparse.Namespace) -> None:
    given = [name for name, value in (("FILE.mg", args.file), ("--hddl", args.hddl), ("COMMAND", args.command),
                                      ("--task", args.task), ("--check", args.check), ("--reading", args.reading))
             if value]
    if given:
        raise MgError(error("E301", f"--batch DIR plans the problems under DIR; {', '.join(given)} cannot go with it",
                            Span.unknown("<command line>")))
    if args.format == "ipc":
        raise MgError(error("E301", "--batch writes each plan in the IPC format to OUT/plans/; use --format text "
                                    "or json for the batch's summary", Span.unknown("<command line>")))


def _diagnostic(result: dict) -> Diagnostic:
    """A failed problem's result as a diagnostic at the place it names (``file:line:col`` or a file)."""
    where = str(result.get("where") or result["problem"])
    parts = where.rsplit(":", 2)
    if len(parts) == 3 and parts[1].isdigit() and parts[2].isdigit():
        line, column = int(parts[1]), int(parts[2])
        span = Span(parts[0], line, column, line, column + 1)
    else:
        span = Span.unknown(where)
    return error(result.get("code") or "E314", f"{result['problem']}: {result.get('message', result['outcome'])}",
                 span)


def run_batch_command(args: argparse.Namespace) -> int:
    _conflicts(args)
    limits = PlanLimits(timeout=args.timeout, max_memory=args.max_memory, max_nodes=args.max_nodes,
                        wall_limit=args.wall_limit, search=args.search if args.search != "portfolio" else None)
    quiet = args.no_progress or args.format == "json"
    bar = Progress(sys.stderr, enabled=False if quiet else None).bar("problems")

    def progress(done: int, total: int, result: dict | None) -> None:
        bar(done, total, f"{result['problem']}: {result['outcome']}" if result else "")

    done = plan_batch(args.batch, args.output or DEFAULT_OUTPUT, limits, cluster=args.cluster,
                      workers=args.workers, progress=progress, connect_timeout=args.connect_timeout)
    outcomes = Counter(r.get("outcome", "crashed") for r in done.results)
    failed = [r for r in done.results if r.get("outcome") in FAILED]
    results_file = done.output / "results.jsonl"
    if args.format == "json":
        emit_json({"results": str(results_file), "plans": str(done.output / "plans"), "problems": len(done.results),
                   "skipped": done.skipped, "ran": len(done.results) - done.skipped, "outcomes": dict(outcomes),
                   "diagnostics": [dict(d.to_json(), file=d.span.file) for d in map(_diagnostic, failed)]})
    else:
        print_diagnostics([_diagnostic(r) for r in failed])
        counts = ", ".join(f"{n} {o}" for o, n in outcomes.most_common())
        resumed = f" ({done.skipped} done before, skipped)" if done.skipped else ""
        n = len(done.results)
        print(f"{n} problem{'s' * (n != 1)}{resumed}: {counts}")
        print(f"results: {results_file}; plans: {done.output / 'plans'}")
    return 1 if failed else 0
