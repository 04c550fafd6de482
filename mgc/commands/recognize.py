"""``mgc recognize FILE.mg ACTION…``: plan recognition of observed actions (seed 000, Section V.A).

Actions come from the command line or, when none are given, one per line on stdin (blank lines and ``#``
comments skipped); a report is printed and flushed after every action, so the command can follow a live
stream. ``--format json`` prints one JSON object per line:
``{"step", "observed", "rejected", "completed", "pending": [{"goal", "missing", "next", "probability"}],
"explanations", "approximate", "sentences"}``. Exit 0 when every action was read (rejected observations are
reported, not fatal); 1 on an unknown action, a wrong number of arguments, an unknown object or a bad .mg file.
"""
from __future__ import annotations

import argparse
import json
import sys
from typing import Iterator

from dsl.core import MgError, Span
from dsl.recognize import BEAM, Recognizer, Report

from mgc.commands._args import positive_int
from mgc.output import print_diagnostics


def register(subparsers) -> None:
    p = subparsers.add_parser("recognize", help="recognise goals from observed actions, step by step",
                              description="Plan recognition: after each observed action, the completed tasks, "
                                          "the pending goals with what they lack and what comes next, and "
                                          "P(goal | observations).")
    p.add_argument("file", metavar="FILE.mg")
    p.add_argument("actions", nargs="*", metavar="ACTION",
                   help="observed ground actions such as 'GO_TO(block1)'; read from stdin when absent")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument("--beam", type=positive_int, default=BEAM, metavar="N",
                   help=f"most explanations kept after each action (default {BEAM})")
    p.add_argument("--derived", action="store_true",
                   help="use the lexicon derived from the methods even when the file has a recognize block")
    p.add_argument("--prior", action="append", default=[], metavar="GOAL=P",
                   help="prior weight of a goal category (repeatable; default uniform over the goals)")
    p.add_argument("--lexicon", action="store_true",
                   help="print the recognition lexicon in use (hand-written or derived) and exit")
    p.set_defaults(func=run)



def _priors(items: list[str]) -> dict[str, float]:
    out = {}
    for item in items:
        name, _, value = item.partition("=")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise MgError(f"--prior expects GOAL=NUMBER, got {item!r}", Span.unknown("<command line>"),
                          code="E856") from None
    return out


def _observations(args: argparse.Namespace) -> Iterator[tuple[str, Span]]:
    if args.actions:
        column = 1
        for a in args.actions:
            yield a, Span("<command line>", 1, column, 1, column + len(a))
            column += len(a) + 1
        return
    for number, line in enumerate(iter(sys.stdin.readline, ""), start=1):
        text = line.split("#", 1)[0].rstrip("\r\n")
        if not text.strip():
            continue
        column = len(text) - len(text.lstrip()) + 1
        yield text.strip(), Span("<stdin>", number, column, number, column + len(text.strip()))


def run(args: argparse.Namespace) -> int:
    import dsl
    from dsl.recognize import derive, format_recognition

    domain = dsl.load(args.file)
    recognition = None
    if args.derived or domain.recognition is None:
        derivation = derive(domain)
        recognition = derivation.recognition
        if derivation.diagnostics:
            print_diagnostics(derivation.diagnostics, fmt="text", stream=sys.stderr)
    recognizer = Recognizer(domain, recognition, priors=_priors(args.prior), beam=args.beam)
    if args.lexicon:
        rec = recognizer.recognition
        if args.format == "json":
            sys.stdout.write(json.dumps({"derived": rec.derived, "goals": list(rec.goals), "entries": [
                {"action": e.action, "params": [p.name for p in e.params], "category": str(e.category)}
                for e in rec.entries]}, ensure_ascii=False) + "\n")
        else:
            sys.stdout.write(format_recognition(rec) + "\n")
        return 0
    state = recognizer.initial()
    for index, (text, span) in enumerate(_observations(args)):
        state = recognizer.observe(state, recognizer.parse(text, index, span))
        report = recognizer.report(state, render=True)
        if args.format == "json":
            sys.stdout.write(json.dumps(report.to_json(), ensure_ascii=False) + "\n")
        else:
            sys.stdout.write(("\n" if index else "") + format_report(report) + "\n")
        sys.stdout.flush()
    return 0


LABEL = 9
"""Width of the labels of a report block (``done``, ``pending``, ``says``), so the values line up."""


def format_report(report: Report) -> str:
    """One block per observation: the step and observed action, then aligned lines — what is done (complete
    categories, with their probability when below 100%), each pending goal with its probability, next steps
    and what it still misses, and the sentences in the domain's controlled language::

        4. CLOSE_FINGERS(block1)
           done     Grasp(block1)
           pending  PickUp(block1)  100%  next MOVE_HAND_UP(block1)
                                          missing MOVE_HAND_UP(block1)
           says     I have done: grasp the block.
                    To pick up the block, next I will: lift up the block.
    """
    head = f"{report.step}. {report.observed}"
    pad = " " * (len(str(report.step)) + 2)
    if report.rejected:
        return head + "\n" + pad + "rejected".ljust(LABEL) + "no explanation absorbs it; the goals are as before"
    lines = [head]

    def field(label: str, values: list[str]) -> None:
        for i, v in enumerate(values):
            lines.append(pad + (label if i == 0 else "").ljust(LABEL) + v)

    field("done", [", ".join(c.task + ("" if c.probability > 0.9999 else f" ({c.probability:.0%})")
                             for c in report.completed)] if report.completed else ["nothing complete yet"])
    if report.pending:
        width = max(len(p.goal) for p in report.pending)
        rows = []
        for p in report.pending:
            first = f"{p.goal.ljust(width)}  {p.probability:>4.0%}  "
            rest = " " * len(first)
            detail = (["next " + ", ".join(p.next)] if p.next else []) + \
                (["missing " + ", ".join(p.missing)] if p.missing else [])
            rows.extend([first + (detail[0] if detail else "")] + [rest + d for d in detail[1:]])
        field("pending", rows)
    if report.sentences:
        field("says", list(report.sentences))
    if report.approximate:
        field("note", [f"probabilities approximate (beam cut, {_how_many(report.explanations)} explanations kept)"])
    return "\n".join(lines)


def _how_many(n: int) -> str:
    """A count for a person: exact up to a million, else its order of magnitude (packed explanations stand
    for astronomically many)."""
    return str(n) if n < 10 ** 6 else f"about 1e{len(str(n)) - 1}"
