"""``mgc parse FILE.mg "TEXT"``: an operator command → CCG derivation(s), distinct logical forms, task network.

Exit 0 when exactly one reading is chosen and translates; 1 on any error (unknown word, no complete parse,
several readings without ``--reading``, a noun phrase that matches no or several objects, an affordance or
limit violation, a bad .mg file); 2 for usage errors.
"""
from __future__ import annotations

import argparse
import sys

from dsl.ccg import MAX_CHART_ITEMS, MAX_DERIVATIONS, MAX_LF_SIZE, CommandParse, derivation_to_json
from dsl.ccg import format_derivation
from dsl.ccg import COMMAND_FILE
from dsl.core import Diagnostic, MgError
from dsl.core import format_term
from dsl.request import task_request

from mgc.commands._args import positive_int, source_first
from mgc.output import emit_json, format_diagnostic


def register(subparsers) -> None:
    p = subparsers.add_parser("parse", help="parse an operator command with the file's CCG lexicon",
                              description="Parse an operator command into its distinct logical forms (CCG, "
                                          "seed 000 Section IV) and the task network each asks for.")
    p.add_argument("file", metavar="FILE.mg")
    p.add_argument("text", metavar="TEXT", help="the command, e.g. \"pick up the wooden block\"")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument("--all-derivations", action="store_true",
                   help="list every normal-form derivation of each reading, not just one")
    p.add_argument("--reading", type=positive_int, metavar="N", help="choose reading N (1-based) when there are several")
    p.add_argument("--max-chart-items", type=positive_int, default=MAX_CHART_ITEMS, metavar="N",
                   help=f"stop when the chart passes N items (default {MAX_CHART_ITEMS})")
    p.add_argument("--max-derivations", type=positive_int, default=MAX_DERIVATIONS, metavar="N",
                   help=f"most derivations --all-derivations lists (default {MAX_DERIVATIONS})")
    p.add_argument("--max-lf-size", type=positive_int, default=MAX_LF_SIZE, metavar="N",
                   help=f"most nodes of one logical form in the chart (default {MAX_LF_SIZE})")
    p.set_defaults(func=run)



def run(args: argparse.Namespace) -> int:
    import dsl

    source_first(args, usage='mgc parse FILE.mg "TEXT"')
    try:
        domain = dsl.load(args.file)
    except MgError as exc:
        return _render(args, CommandParse(args.text, (), (), tuple(exc.diagnostics)))
    request = task_request(domain, args.text, reading=args.reading, all_derivations=args.all_derivations,
                           max_chart_items=args.max_chart_items, max_derivations=args.max_derivations,
                           max_lf_size=args.max_lf_size)
    return _render(args, request.parse)


def result_to_json(result: CommandParse, all_derivations: bool = False) -> dict:
    """The documented JSON shape: ``{"tokens", "readings": [{"logical_form", "derivation", "task_network"}],
    "errors"}`` (docs/cli.md)."""
    readings = []
    for r in result.readings:
        item = {
            "logical_form": format_term(r.lf),
            "derivation": derivation_to_json(r.derivation, result.tokens),
            "task_network": r.network.to_json() if r.network is not None else None,
        }
        if all_derivations:
            item["derivations"] = [derivation_to_json(d, result.tokens) for d in r.derivations]
        readings.append(item)
    return {
        "tokens": [t.to_json() for t in result.tokens],
        "readings": readings,
        "errors": [dict(d.to_json(), file=d.span.file) for d in result.errors],
    }


def _render(args: argparse.Namespace, result: CommandParse) -> int:
    code = 0 if result.ok else 1
    if args.format == "json":
        emit_json(result_to_json(result, args.all_derivations))
        return code
    out = sys.stdout
    if result.tokens:
        out.write("tokens: " + " | ".join(t.text for t in result.tokens) + "\n")
    for n, r in enumerate(result.readings, start=1):
        label = f"reading {n}" if len(result.readings) > 1 else "reading"
        out.write(f"\n{label}: {format_term(r.lf)}\n")
        if len(result.readings) > 1:
            out.write(f"  paraphrase: {r.paraphrase}\n")
        shown = r.derivations if args.all_derivations else (r.derivation,)
        if args.all_derivations:
            out.write(f"  {r.derivation_count} normal-form derivation(s)\n")
        for d in shown:
            out.write("\n" + format_derivation(d, result.tokens) + "\n")
        if r.network is not None:
            out.write("\ntask network:\n")
            for label_ in r.network.labels:
                out.write(f"  {label_}: {r.network.alpha[label_]}\n")
            if r.network.order:
                out.write("  order: " + ", ".join(f"{a} < {b}" for a, b in sorted(r.network.order)) + "\n")
    _diagnostics(result.errors, args.text)
    return code


def _diagnostics(diagnostics: tuple[Diagnostic, ...], text: str) -> None:
    for d in diagnostics:
        source = text if d.span.file == COMMAND_FILE else None
        sys.stderr.write(format_diagnostic(d, source) + "\n")
