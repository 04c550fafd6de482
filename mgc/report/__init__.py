"""The report directory of `mgc demo`: ``summary.json``, ``report.html`` and the DFA drawing.

``write_report(result, results)`` writes, atomically, the summary (`DemoResult.summary()`) and one
self-contained HTML page (`mgc.report.html`) that embeds everything it shows — the PNG plots as base64, the
DFA as inline SVG (`dfa_svg`, which the learning stage also writes as ``assembly/dfa.svg``).

Public names:

- `write_report`: write ``summary.json`` and ``report.html`` under the demo's output folder
- `dfa_svg`: the DFA as SVG: Graphviz `dot` when it is on PATH, else the built-in layered drawing
- `render_page`: the whole page from the demo's summary and the stages' results
- `to_svg`: the built-in layered drawing of an automaton as SVG
- `DOT_TIMEOUT`: seconds Graphviz may take to lay out the DFA before the built-in drawing is used instead
"""
from __future__ import annotations

from .html import render_page
from .svg import to_svg
from .write import DOT_TIMEOUT, dfa_svg, write_report

__all__ = ["DOT_TIMEOUT", "dfa_svg", "render_page", "to_svg", "write_report"]
