"""Writing the report directory: the summary, the HTML page, and the DFA drawing (Graphviz when installed,
else the built-in layered drawing)."""
from __future__ import annotations

import json
import shutil
import subprocess

from mgc.output import atomic_write
from mgc.report.html import render_page
from mgc.report.svg import to_svg

DOT_TIMEOUT = 20.0
"""Seconds Graphviz may take to lay out the DFA before the built-in drawing is used instead."""


def dfa_svg(dfa, title: str = "") -> str:
    """The DFA as SVG: Graphviz `dot` when it is on PATH, else the built-in layered drawing."""
    dot = shutil.which("dot")
    if dot is not None:
        from dsl.automata import to_dot

        try:
            done = subprocess.run([dot, "-Tsvg"], input=to_dot(dfa, title or "dfa"), capture_output=True,
                                  text=True, timeout=DOT_TIMEOUT, check=True)
            text = done.stdout
            return text[text.index("<svg"):]
        except (OSError, subprocess.SubprocessError, ValueError):
            pass
    return to_svg(dfa.n_states, dfa.start, dfa.accepting, dfa.edges(), title)


def write_report(result, results: dict) -> None:
    """Write ``summary.json`` and ``report.html`` under the demo's output folder."""
    out = result.options.out
    summary = result.summary()
    atomic_write(out / "summary.json", json.dumps(summary, ensure_ascii=False, indent=2) + "\n")
    atomic_write(out / "report.html", render_page(summary, results))
