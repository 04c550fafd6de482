"""``mgc learn DEMOS -o TASK.mg``: demonstrations → regex → NFA → minimum DFA, written as an automaton.

Seed 001, Section V (demonstrations from a file, or with ``--rgbd`` from RGBD recordings through
`mgc.batch.symbols_batch`, Section IV: on a Dask cluster, resumable with ``--results``), plus generalization by state merging (``--method ktails|rpni|edsm|repetition``), each
reporting the new strings it admits. JSON (``--format json``): ``{"states", "transitions", "accepting",
"alphabet", "dfa", "method", "demonstrations", …}`` where ``states`` counts the trim minimum DFA
(docs/cli.md).
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

from dsl.automata import format_regex, to_dot
from dsl.core import MgError, Span, error, warning
from dsl.automata import thompson
from dsl.learn import METHODS, Sample, SeedStages, is_valid_name, learn, mg_document, read_sample, union_regex
from dsl.automata import MAX_SUBSET_STATES
from dsl.automata import MAX_REGEX_SIZE

from mgc.batch import CONNECT_TIMEOUT
from mgc.commands._args import non_negative_int, output_path, positive_float, positive_int
from mgc.output import atomic_write, emit_json, print_diagnostics


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "learn", help="learn a task automaton from demonstrations",
        description="Demonstration strings (one per line, Fig. 8's quoted tokens or bare tokens, or JSON) → "
                    "union regular expression → NFA → trim minimum DFA, written as a .mg automaton.")
    p.add_argument("demos", metavar="DEMOS", nargs="?",
                   help="demonstrations: text (one per line) or JSON (optional with --rgbd)")
    p.add_argument("--rgbd", nargs="+", metavar="REC.npz", default=[],
                   help="RGBD recordings: each one's connection symbols are a demonstration (seed 001, Sec. IV)")
    p.add_argument("--workers", "--jobs", type=positive_int, metavar="N", dest="workers",
                   help="recordings at a time for --rgbd on a local Dask cluster (default: one per core; "
                        "1: one after the other in this process)")
    p.add_argument("--cluster", metavar="ADDRESS",
                   help="run the --rgbd recordings on the Dask scheduler at ADDRESS (e.g. tcp://scheduler:8786)")
    p.add_argument("--results", type=output_path, metavar="FILE.jsonl",
                   help="record each --rgbd recording's symbols in FILE.jsonl as it is read; a re-run reads only "
                        "the recordings not yet in it")
    p.add_argument("--connect-timeout", type=positive_float, default=CONNECT_TIMEOUT, metavar="SECONDS",
                   help=f"seconds to wait for the scheduler at --cluster (default {CONNECT_TIMEOUT:g})")
    p.add_argument("--no-progress", action="store_true", help="no progress bar for --rgbd on stderr")
    p.add_argument("--strict", action="store_true",
                   help="an --rgbd recording that yields no symbol is an error (E820), not a warning (W820)")
    p.add_argument("-o", "--output", type=output_path, metavar="TASK.mg", help="write the automaton as a .mg file (atomically)")
    p.add_argument("--name", help="automaton name in the .mg file (default: the output file's stem)")
    p.add_argument("--stage", choices=("regex", "nfa", "dfa"), default="dfa",
                   help="the pipeline stage to print and draw: union regex, Thompson NFA, or minimum DFA")
    p.add_argument("--dot", type=output_path, metavar="FILE", help="write the chosen stage as Graphviz DOT")
    p.add_argument("--method", choices=METHODS, default="acyclic",
                   help="acyclic (default), hopcroft, brzozowski (exact); ktails, rpni, edsm, repetition "
                        "(generalizing)")
    p.add_argument("--negative", metavar="FILE", help="negative demonstrations (for rpni and edsm)")
    p.add_argument("-k", type=non_negative_int, default=2, help="k for --method ktails (default 2)")
    p.add_argument("--max-states", type=positive_int, default=MAX_SUBSET_STATES,
                   help=f"limit of subset construction and Brzozowski states (default {MAX_SUBSET_STATES})")
    p.add_argument("--max-regex-size", type=positive_int, default=MAX_REGEX_SIZE, metavar="N",
                   help=f"limit of the regex written for an infinite language (default {MAX_REGEX_SIZE})")
    p.add_argument("--report-length", type=non_negative_int, metavar="N",
                   help="list new strings a generalization admits up to length N (default: longest + 2)")
    p.add_argument("--report-limit", type=non_negative_int, default=50, metavar="N", help="list at most N new strings")
    p.add_argument("--write-as", choices=("auto", "strings", "regex"), default="auto",
                   help="form of the .mg automaton (auto: strings when finite)")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.set_defaults(func=run)


def _name(args) -> str:
    if args.name:
        if not is_valid_name(args.name):
            raise MgError(error("E547", f"--name {args.name!r} is not an identifier or is a keyword of .mg",
                                Span.unknown("<command line>")))
        return args.name
    stem = Path(args.output).stem if args.output else "learned"
    name = re.sub(r"\W", "_", stem, flags=re.ASCII)
    name = name if re.match(r"[A-Za-z_]", name) else f"a_{name}"
    return name if is_valid_name(name) else f"{name}_automaton"


def _show(word) -> str:
    """A word as a line of a demonstrations file (symbols quoted when they need it; ``-`` for ε)."""
    if not word:
        return "-"
    return " ".join(s if s and not re.search(r'[\s"\\]', s) else '"' + s.replace("\\", "\\\\")
                    .replace('"', '\\"') + '"' for s in word)


def _sample(args, warnings: list) -> Sample:
    """The demonstrations of DEMOS and of each --rgbd recording (in that order); a recording that yields no
    symbol is reported in `warnings` (W820), or raised with --strict (E820), never learned silently."""
    if not args.demos and not args.rgbd:
        raise MgError(error("E540", "mgc learn needs a demonstrations file or --rgbd recordings",
                            Span.unknown("<command line>")))
    if args.demos:
        sample = read_sample(args.demos, args.negative)
    else:
        sample = read_sample(args.negative) if args.negative else Sample(())
        sample = Sample((), sample.positive, (), sample.positive_spans, "<recordings>")
    if args.rgbd:
        from mgc import shipped
        from mgc.batch import symbols_batch
        from mgc.progress import command_progress

        bar = command_progress(args.format, args.no_progress, sys.stderr).bar("recordings")

        def progress(done: int, total: int, line: dict | None) -> None:
            bar(done, total, Path(line["recording"]).name if line else "")

        results = symbols_batch(args.rgbd, kit=shipped.kit(), results=args.results, cluster=args.cluster,
                                workers=args.workers, progress=progress, connect_timeout=args.connect_timeout)
        empty = [r for r in results if not r.symbols]
        if empty:
            make = error if args.strict else warning
            found = [make("E820" if args.strict else "W820",
                          f"the recording yields no connection symbol ({r.frames} frames): no screw was seen "
                          "joining a bar, so it would be learned as the empty demonstration",
                          Span.unknown(r.path)) for r in empty]
            if args.strict:
                raise MgError(found)
            warnings.extend(found)
        sample = Sample(sample.positive + tuple(r.symbols for r in results), sample.negative,
                        sample.positive_spans + tuple(Span.unknown(r.path) for r in results),
                        sample.negative_spans, sample.source)
    return sample


def run(args) -> int:
    name = _name(args)
    warnings: list = []
    sample = _sample(args, warnings)
    need_stages = args.stage != "dfa"
    learned = learn(sample, args.method, k=args.k, max_states=args.max_states, stages=False,
                    report_length=args.report_length, report_limit=args.report_limit)
    dfa = learned.dfa
    stages = learned.stages
    if need_stages and stages is None:  # only the stages asked for: regex and NFA (no subset construction)
        regex = union_regex(sample.positive)
        stages = SeedStages(regex, thompson(regex), None, dfa)
    if args.output:
        exact = sample.positive if args.method in ("acyclic", "hopcroft", "brzozowski") else None
        source = " ".join(([args.demos] if args.demos else []) + list(args.rgbd))
        atomic_write(args.output, mg_document(name, dfa, source, args.method, args.write_as,
                                                  args.max_regex_size, exact))
    if args.dot:  # the regex stage is drawn as its Thompson NFA
        atomic_write(args.dot, to_dot(dfa if args.stage == "dfa" else stages.nfa, name))
    gen = learned.generalization
    if args.format == "json":
        out = {
            "states": dfa.n_states,
            "transitions": dfa.n_transitions,
            "accepting": len(dfa.accepting),
            "alphabet": list(dfa.alphabet),
            "dfa": dfa.to_json(),
            "method": args.method,
            "demonstrations": len(sample.positive),
            "negative": len(sample.negative),
            "name": name,
            "output": args.output,
        }
        if args.stage == "regex":
            out["regex"] = format_regex(stages.regex)
        if args.stage == "nfa":
            out["nfa"] = stages.nfa.to_json()
        if gen is not None:
            out["generalization"] = gen.to_json()
        if args.rgbd:
            out["warnings"] = [dict(w.to_json(), file=w.span.file) for w in warnings]
        emit_json(out)
        return 0
    print_diagnostics(warnings)
    print(f"{len(sample.positive)} demonstrations"
          f"{f', {len(sample.negative)} negative' if sample.negative else ''} over {len(dfa.alphabet)} symbols "
          f"→ trim minimum DFA: {dfa.n_states} states, {dfa.n_transitions} transitions, "
          f"{len(dfa.accepting)} accepting (method {args.method})")
    if args.stage == "regex":
        print(f"union regex: {format_regex(stages.regex)}")
    elif args.stage == "nfa":
        subset = f"; subset construction: {stages.subset.n_states} states" if stages.subset else ""
        print(f"Thompson NFA: {stages.nfa.n_states} states, {stages.nfa.n_transitions} transitions{subset}")
    if gen is not None:
        shown = "" if gen.complete else f" (first {len(gen.admitted)} shown)"
        print(f"generalization admits {gen.count} new string{'s' * (gen.count != 1)} "
              f"of length ≤ {gen.bound}{shown}" + (":" if gen.admitted else ""))
        for w in gen.admitted:
            print("  " + _show(w))
    if args.output:
        print(f"wrote automaton {name} to {args.output}")
    if args.dot:
        print(f"wrote {args.stage} as DOT to {args.dot}")
    return 0
