"""Writing the report directory: the summary, the HTML page, and the DFA drawing (Graphviz when installed,
else the built-in layered drawing)."""
from __future__ import annotations

import json

from verify import automaton_svg

from mgc.output import atomic_write
from mgc.report.html import render_page


def dfa_svg(dfa, title: str = "") -> str:
    """The DFA as SVG: Graphviz `dot` when it is on PATH, else the built-in layered drawing (`verify`'s)."""
    from dsl.automata import to_dot

    return automaton_svg(dfa.n_states, dfa.start, dfa.accepting, dfa.edges(), title,
                         dot_text=to_dot(dfa, title or "dfa"))


def write_report(result, results: dict) -> None:
    """Write ``summary.json`` and ``report.html`` under the demo's output folder."""
    out = result.options.out
    summary = result.summary()
    atomic_write(out / "summary.json", json.dumps(summary, ensure_ascii=False, indent=2) + "\n")
    atomic_write(out / "report.html", render_page(summary, results))
