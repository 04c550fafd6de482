"""CCG parsing under spurious ambiguity: `dsl.ccg` (packed, normal-form chart) next to `nltk.ccg`.

The command "robot pick up the big red block and the small blue block and …" with 1 to 8 conjuncts (6 to 41
words) over the lexicon of grammars/tabletop.mg, the same lexicon written for NLTK (one token per word;
"pick up" is the single token "pickup"), with the same combinators (application, harmonic composition,
backward crossed composition, type raising; NLTK's substitution rules left out).

For each length: our chart items, distinct logical forms and time (best of ``--repeat``), also without the
pruning of `dsl.ccg.chart.build_chart` (which switches composition and raising off for lexicons where they
cannot matter); NLTK's chart edges, the number of derivations in its chart (counted by dynamic programming),
how many it enumerated, their distinct logical forms and the time. NLTK builds every derivation; each NLTK run is a separate process stopped after
``NLTK_TIME_LIMIT`` seconds (and NLTK stops itself at its MAX_PARSE_TREES node budget), and the table says
where it stopped.

Then two scaling tables, sizes 1×, 2×, 4×, 8× with the fitted growth exponent (CPU seconds):

- **a coordinated command**: c clauses of grammars/tabletop.mg joined by "then" ("pick up the blue block then
  move to the ball then …", c = 5, 10, 20, 40: 25 to 207 words). `parse_chart` and `parse_command`; the
  chart with `rules.NamedSemantics` (each combination's whole logical form normalized by
  `dsl.core.normalize_lf`, as before the hash-consed store), while it takes under ``REFERENCE_LIMIT``
  seconds; NLTK on the same tokens (application rules; it enumerates every derivation).
- **an ambiguous command**: a lexicon where every word has three categories (``S``, ``S/S`` that sequences
  the word before the rest, ``S\\S`` that drops it), 5 to 40 words: as many readings as words (which word
  is the main action) and Catalan-like many derivations, all counted exactly on the packed forest;
  and the same words where ``S\\S`` conjoins (``and``), whose readings grow exponentially: the time to
  reach ``MAX_CHART_ITEMS`` (E607).

    .venv/bin/python benchmarks/bench_ccg.py [--max-conjuncts 8] [--nltk-time-limit 20] [--scaling-only]
"""
from __future__ import annotations

import argparse
import multiprocessing as mp
import sys
import time

from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import dsl  # noqa: E402
import grammars  # noqa: E402
from dsl.ccg import parse_chart, parse_command  # noqa: E402
from growth import DOUBLINGS, cpu, exponent, fitted_exponent, show  # noqa: E402

NLTK_TIME_LIMIT = 20.0
"""Seconds one NLTK parse may run before the benchmark stops it (NLTK's enumeration is exponential here)."""

REFERENCE_LIMIT = 20.0
"""The whole-term normalization column is not run past a size that took longer than this (CPU seconds)."""

CONJUNCTS = [("big", "red"), ("small", "blue"), ("big", "green"), ("small", "red")]

NLTK_LEXICON = r"""
:- S, NP, N
robot => S/S {\s.s}
pickup => S/NP {\x.pick_up(x)}
the => NP/N {\p.the(p)}
block => N {block}
big => N/N {\p.both(big,p)}
small => N/N {\p.both(small,p)}
red => N/N {\p.both(red,p)}
blue => N/N {\p.both(blue,p)}
green => N/N {\p.both(green,p)}
and => (NP\NP)/NP {\y.\x.both(x,y)}
"""


def command(n: int) -> str:
    parts = [f"the {a} {b} block" for a, b in (CONJUNCTS[i % len(CONJUNCTS)] for i in range(n))]
    return "robot pick up " + " and ".join(parts)


def ours(domain, text: str, repeat: int, prune: bool = True) -> tuple[int, int, float]:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        chart = parse_chart(domain, text, max_chart_items=10**7, prune=prune)
        times.append(time.perf_counter() - start)
    return chart.forest.items, len(chart.readings), min(times)


def _nltk_worker(text: str, queue, lexicon: str = NLTK_LEXICON, all_rules: bool = True) -> None:
    from nltk.ccg import chart as nltk_chart
    from nltk.ccg import lexicon as nltk_lexicon

    lex = nltk_lexicon.fromstring(lexicon, include_semantics=True)
    rules = nltk_chart.ApplicationRuleSet
    if all_rules:
        rules = rules + nltk_chart.CompositionRuleSet + nltk_chart.TypeRaiseRuleSet
    tokens = _nltk_tokens(text)
    start = time.perf_counter()
    parser = nltk_chart.CCGChartParser(lex, rules, max_time=None)
    try:
        trees = list(parser.parse(tokens))
    except ValueError as exc:  # NLTK's MAX_PARSE_TREES budget
        queue.put(("budget", None, None, time.perf_counter() - start, str(exc)[:60]))
        return
    elapsed = time.perf_counter() - start
    forms = {str(t.label()[0].semantics()) for t in trees}
    queue.put(("done", len(trees), len(forms), elapsed, ""))


def _nltk_tokens(text: str) -> list[str]:
    """NLTK's lexicon has one token per word: the phrases of several words are joined."""
    for phrase in ("pick up", "move to", "lift up"):
        text = text.replace(phrase, phrase.replace(" ", ""))
    return text.split()


def nltk_run(text: str, limit: float, lexicon: str = NLTK_LEXICON,
             all_rules: bool = True) -> tuple[str, int | None, int | None, float]:
    queue: mp.Queue = mp.Queue()
    proc = mp.Process(target=_nltk_worker, args=(text, queue, lexicon, all_rules), daemon=True)
    proc.start()
    proc.join(limit)
    if proc.is_alive():
        proc.terminate()
        proc.join()
        return (f"stopped at {limit:.0f} s", None, None, limit)
    if queue.empty():
        return ("crashed", None, None, 0.0)
    status, derivations, forms, elapsed, note = queue.get()
    return ("ok" if status == "done" else f"stopped: MAX_PARSE_TREES", derivations, forms, elapsed)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--max-conjuncts", type=int, default=8)
    p.add_argument("--nltk-time-limit", type=float, default=NLTK_TIME_LIMIT)
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--scaling-only", action="store_true", help="only the two scaling tables")
    args = p.parse_args(argv)
    if not args.scaling_only:
        spurious_table(args)
    coordination_table(args)
    ambiguous_table(args)
    return 0


def spurious_table(args) -> None:
    domain = dsl.load(grammars.path("tabletop.mg"))
    print(f"{'conj':>4} {'words':>5} | {'items':>6} {'LFs':>3} {'ms':>8} | {'unpruned':>8} {'ms':>8} | "
          f"{'nltk edges':>10} {'derivations':>20} {'enumerated':>10} {'LFs':>4} {'ms':>9}  status")
    nltk_stopped = False
    for n in range(1, args.max_conjuncts + 1):
        text = command(n)
        words = len(text.split())
        items, forms, seconds = ours(domain, text, args.repeat)
        full_items, full_forms, full_seconds = ours(domain, text, args.repeat, prune=False)
        assert full_forms == forms
        if nltk_stopped:
            status, derivations, nltk_forms, nltk_seconds = "skipped (shorter input already stopped)", None, None, 0.0
        else:
            status, derivations, nltk_forms, nltk_seconds = nltk_run(text, args.nltk_time_limit)
            nltk_stopped = status != "ok"
        edges, counted = _nltk_chart(text, args.nltk_time_limit)
        print(f"{n:>4} {words:>5} | {items:>6} {forms:>3} {seconds * 1000:>8.2f} | "
              f"{full_items:>8} {full_seconds * 1000:>8.2f} | "
              f"{_show(edges):>10} {_show(counted):>20} {_show(derivations):>10} {_show(nltk_forms):>4} "
              f"{nltk_seconds * 1000:>9.1f}  {status}", flush=True)


CLAUSES = ["pick up the blue block", "move to the ball", "grasp the small blue block", "lift up it",
           "stow the green block"]

NLTK_TABLETOP = r"""
:- S, NP, N
robot => S/S {\s.s}
pickup => S/NP {\x.pick_up(x)}
moveto => S/NP {\x.go_to(x)}
grasp => S/NP {\x.grasp(x)}
liftup => S/NP {\x.move_hand_up(x)}
stow => S/NP {\x.stow(x)}
the => NP/N {\p.the(p)}
it => NP {it}
block => N {block}
ball => N {ball}
small => N/N {\p.both(small,p)}
blue => N/N {\p.both(blue,p)}
green => N/N {\p.both(green,p)}
then => (S\S)/S {\b a.seq(a,b)}
"""


def coordinated(clauses: int) -> str:
    return " then ".join(CLAUSES[i % len(CLAUSES)] for i in range(clauses))


def coordination_table(args) -> None:
    domain = dsl.load(grammars.path("tabletop.mg"))
    print("\nA coordinated command: c clauses joined by 'then' (CPU seconds)")
    print(f"{'c':>3} {'words':>5} | {'items':>6} {'combinations':>12} {'LFs':>3} {'derivations':>22} | "
          f"{'parse_chart':>11} {'µs/comb.':>8} {'parse_command':>13} | {'whole-term LFs':>14} | {'NLTK':>9}  status")
    sizes, work, columns = [], [], {"parse_chart": [], "parse_command": [], "whole-term": []}
    reference_stopped = nltk_stopped = False
    for f in DOUBLINGS:
        c = 5 * f
        text = coordinated(c)
        words = len(text.split())
        t_chart, chart = cpu(lambda: parse_chart(domain, text, max_chart_items=10**7), 3)
        t_command, result = cpu(lambda: parse_command(domain, text, max_chart_items=10**7), 3)
        assert len(result.readings) == len(chart.readings) == 1 and result.ok, result.errors
        t_ref = None
        if not reference_stopped:
            t_ref, ref_items = cpu(lambda: _whole_term_chart(domain, text), 1)
            assert ref_items == chart.forest.items
            reference_stopped = t_ref > REFERENCE_LIMIT
        status, nltk_seconds = "skipped (a shorter input stopped)", None
        if not nltk_stopped:
            status, _, _, elapsed = nltk_run(text, args.nltk_time_limit, NLTK_TABLETOP, all_rules=False)
            nltk_stopped = status != "ok"
            nltk_seconds = elapsed if status == "ok" else None
        sizes.append(words)
        for name, t in (("parse_chart", t_chart), ("parse_command", t_command), ("whole-term", t_ref)):
            columns[name].append(t)
        combinations = sum(len(e.backs) for cell in chart.forest.cells.values() for e in cell.values())
        work.append(combinations)
        print(f"{c:>3} {words:>5} | {chart.forest.items:>6} {combinations:>12} {len(chart.readings):>3} "
              f"{chart.readings[0][2]:>22} | {show(t_chart, 11)} {t_chart / combinations * 1e6:>8.1f} "
              f"{show(t_command, 13)} | {show(t_ref, 14)} | {show(nltk_seconds)}  {status}", flush=True)
    print("growth exponent in the words: " + ", ".join(f"{name} {exponent(fitted_exponent(sizes, ts))}"
                                                       for name, ts in columns.items())
          + f"; in the combinations (backpointers): parse_chart "
            f"{exponent(fitted_exponent(work, columns['parse_chart']))}")


def _whole_term_chart(domain, text: str) -> int:
    """The chart of `text` with every combination's logical form normalized whole (the reference path)."""
    from dsl.ccg.chart import build_chart
    from dsl.ccg.command import lexical_signs
    from dsl.ccg.rules import NamedSemantics, raise_targets
    from dsl.ccg.tokenize import tokenize

    table = lexical_signs(domain)
    tokens = tokenize(text, [tuple(p.split(" ")) for p in table])
    targets = raise_targets([e.category for e in domain.lexicon], domain.raisable)
    return build_chart([table[t.phrase] for t in tokens], targets, 10**7, semantics=NamedSemantics()).items


AMBIGUOUS_WORDS = ["wash", "dry", "stack", "wipe", "rinse"]


def ambiguous_domain(conjoined: bool):
    lines = ["domain kitchen"] + [f"task {w}_it" for w in AMBIGUOUS_WORDS] + ["categories S", "lexicon"]
    for w in AMBIGUOUS_WORDS:
        lines += [f'  "{w}" : S := {w}_it', f'  "{w}" : S/S := \\b. seq({w}_it, b)',
                  f'  "{w}" : S\\S := \\a. and(a, {w}_it)' if conjoined else f'  "{w}" : S\\S := \\a. a']
    return dsl.loads("\n".join(lines) + "\n")


def ambiguous_nltk_lexicon() -> str:
    lines = [":- S"]
    for w in AMBIGUOUS_WORDS:
        lines += [f"{w} => S {{{w}_it}}", f"{w} => S/S {{\\b.seq({w}_it,b)}}", f"{w} => S\\S {{\\a.a}}"]
    return "\n".join(lines) + "\n"


def ambiguous_table(args) -> None:
    print("\nAn ambiguous command: every word has three categories (CPU seconds)")
    print(f"{'words':>5} | {'items':>6} {'readings':>8} {'derivations':>14} | {'parse_command':>13} | "
          f"{'NLTK':>9} {'NLTK derivations':>16}  status")
    domain = ambiguous_domain(conjoined=False)
    sizes, ours_t, nltk_stopped = [], [], False
    for f in DOUBLINGS:
        n = 5 * f
        text = " ".join(AMBIGUOUS_WORDS[i % len(AMBIGUOUS_WORDS)] for i in range(n))
        t, result = cpu(lambda: parse_command(domain, text), 3)
        assert len(result.readings) == n and [e.code for e in result.errors] == ["E603"], result.errors
        derivations = sum(r.derivation_count for r in result.readings)
        status, counted, nltk_seconds = "skipped (a shorter input stopped)", None, None
        if not nltk_stopped:
            status, counted, forms, elapsed = nltk_run(text, args.nltk_time_limit, ambiguous_nltk_lexicon(),
                                                       all_rules=False)
            nltk_stopped = status != "ok"
            if status == "ok":
                nltk_seconds = elapsed
                assert counted == derivations and forms == n, (counted, derivations, forms)
        sizes.append(n)
        ours_t.append(t)
        print(f"{n:>5} | {result.chart_items:>6} {len(result.readings):>8} {derivations:>14} | {show(t, 13)} | "
              f"{show(nltk_seconds)} {_show(counted):>16}  {status}", flush=True)
    print(f"growth exponent in the words: parse_command {exponent(fitted_exponent(sizes, ours_t))}")
    print("\nThe same words with S\\S := \\a. and(a, w): exponentially many readings, until MAX_CHART_ITEMS")
    print(f"{'words':>5} | {'outcome':>24} | {'parse_command':>13}")
    domain = ambiguous_domain(conjoined=True)
    for n in (10, 20, 40, 80):
        text = " ".join(AMBIGUOUS_WORDS[i % len(AMBIGUOUS_WORDS)] for i in range(n))
        t, result = cpu(lambda: parse_command(domain, text), 1)
        outcome = (f"{len(result.readings)} readings" if result.readings
                   else f"{result.errors[0].code} (MAX_CHART_ITEMS)")
        print(f"{n:>5} | {outcome:>24} | {show(t, 13)}", flush=True)


def _nltk_chart(text: str, limit: float) -> tuple[int | None, int | None]:
    """Edges of NLTK's chart (its packed structure before tree extraction), built with NLTK's own rules, and
    the number of derivations of S that NLTK's tree extraction enumerates (counted on the chart)."""
    from nltk.ccg import chart as nltk_chart
    from nltk.ccg import lexicon as nltk_lexicon

    lex = nltk_lexicon.fromstring(NLTK_LEXICON, include_semantics=True)
    rules = nltk_chart.ApplicationRuleSet + nltk_chart.CompositionRuleSet + nltk_chart.TypeRaiseRuleSet
    chart = nltk_chart.CCGChart(text.replace("pick up", "pickup").split())
    for index in range(chart.num_leaves()):
        for token in lex.categories(chart.leaf(index)):
            chart.insert(nltk_chart.CCGLeafEdge(index, token, chart.leaf(index)), ())
    deadline = time.perf_counter() + limit
    for span in range(2, chart.num_leaves() + 1):
        for start in range(chart.num_leaves() - span + 1):
            if time.perf_counter() > deadline:
                return None, None
            for mid in range(start + 1, start + span):
                for left in chart.select(span=(start, mid)):
                    for right in chart.select(span=(mid, start + span)):
                        for rule in rules:
                            for _ in rule.apply(chart, lex, left, right):
                                pass
    memo: dict = {}

    def count(edge) -> int:
        if edge not in memo:
            pointers = chart.child_pointer_lists(edge)
            memo[edge] = sum(_product(count(c) for c in cpl) for cpl in pointers) if pointers else 1
        return memo[edge]

    roots = [e for e in chart.select(start=0, end=chart.num_leaves()) if str(e.categ()) == "S"]
    return chart.num_edges(), sum(count(e) for e in roots)


def _product(values) -> int:
    out = 1
    for v in values:
        out *= v
    return out


def _show(value) -> str:
    return "-" if value is None else str(value)


if __name__ == "__main__":
    sys.exit(main())
