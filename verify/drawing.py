"""Automata as SVG for the reports: Graphviz's ``dot`` when it is installed, else the built-in layered drawing
(`dsl.core.automaton_drawing`, whose labels never overlap), so that every report (``mgc verify --format
html``, the demo's page) has a picture on any machine."""
from __future__ import annotations

import shutil
import subprocess
from typing import Iterable

from dsl.core import automaton_drawing

DOT_TIMEOUT = 20.0
"""Seconds Graphviz may take to lay out an automaton before the built-in drawing is used instead."""


def graphviz_svg(dot_text: str, timeout: float = DOT_TIMEOUT) -> str | None:
    """The SVG Graphviz draws for `dot_text`, or None when `dot` is missing, fails or takes too long."""
    exe = shutil.which("dot")
    if exe is None:
        return None
    try:
        done = subprocess.run([exe, "-Tsvg"], input=dot_text.encode("utf-8"), capture_output=True,
                              timeout=timeout, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    if done.returncode != 0:
        return None
    text = done.stdout.decode("utf-8", errors="replace")
    start = text.find("<svg")
    return text[start:] if start >= 0 else None


def automaton_svg(n_states: int, start: int, accepting: Iterable[int], edges: Iterable[tuple[int, str, int]],
                  title: str = "", dot_text: str | None = None, graphviz: bool = True) -> str:
    """The automaton as SVG: Graphviz's drawing of `dot_text` when asked for and available, else the built-in
    one — a report always has a picture."""
    if graphviz and dot_text:
        drawn = graphviz_svg(dot_text)
        if drawn is not None:
            return drawn
    return automaton_drawing(n_states, start, accepting, edges, title)
