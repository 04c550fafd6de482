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

    .venv/bin/python benchmarks/bench_ccg.py [--max-conjuncts 8] [--nltk-time-limit 20]
"""
from __future__ import annotations

import argparse
import multiprocessing as mp
import sys
import time

import dsl
import grammars
from dsl.ccg import parse_chart

NLTK_TIME_LIMIT = 20.0
"""Seconds one NLTK parse may run before the benchmark stops it (NLTK's enumeration is exponential here)."""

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


def _nltk_worker(text: str, queue) -> None:
    from nltk.ccg import chart as nltk_chart
    from nltk.ccg import lexicon as nltk_lexicon

    lex = nltk_lexicon.fromstring(NLTK_LEXICON, include_semantics=True)
    rules = nltk_chart.ApplicationRuleSet + nltk_chart.CompositionRuleSet + nltk_chart.TypeRaiseRuleSet
    tokens = text.replace("pick up", "pickup").split()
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


def nltk_run(text: str, limit: float) -> tuple[str, int | None, int | None, float]:
    queue: mp.Queue = mp.Queue()
    proc = mp.Process(target=_nltk_worker, args=(text, queue), daemon=True)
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
    args = p.parse_args(argv)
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
    return 0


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
