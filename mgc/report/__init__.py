"""The report directory of `mgc demo`: ``summary.json``, ``report.html`` and the DFA drawing.

``write_report(result, results)`` writes, atomically, the summary (`DemoResult.summary()`) and one
self-contained HTML page (`mgc.report.html`) that embeds everything it shows — the PNG plots as base64, the
DFA as inline SVG (`dfa_svg`, which the learning stage also writes as ``assembly/dfa.svg``).

Public names:

- `write_report`: write ``summary.json`` and ``report.html`` under the demo's output folder
- `dfa_svg`: the DFA as SVG: Graphviz `dot` when it is on PATH, else the built-in layered drawing
- `render_page`: the whole page from the demo's summary and the stages' results
"""
from __future__ import annotations

from .html import render_page
from .write import dfa_svg, write_report

__all__ = ["dfa_svg", "render_page", "write_report"]
