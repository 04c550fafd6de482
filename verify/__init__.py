"""The verifier: properties of automata, grammars and HTN domains, proved or refuted with counterexamples.

One entry point, ``run(domain, options=None) -> Report`` (every ``check`` claim of the domain, then the
built-in properties), and renderers of a `Report`: ``render(report, fmt)`` with fmt ``text``, ``json``,
``sarif`` (2.1.0) or ``html``. New property families plug in as `PropertyProvider` values
(`verify.providers.DEFAULT_PROVIDERS`).

Public names:

- `Artefact`: Something the report shows beside the results
- `automaton_svg`: An automaton as SVG: Graphviz's drawing when available, else `dsl.core.automaton_drawing`
- `DEFAULT_PROVIDERS`: The providers `verify.run` consults, in order (the first that accepts a claim evaluates it)
- `FORMATS`: the report formats: text, json, sarif, html
- `PropertyProvider`: One family of properties
- `Report`: Every result of one run, in order
- `Result`: One property of one subject, decided (or not) with the evidence
- `Rule`: A property the verifier knows, e.g
- `Status`: a result's status: pass, fail, error, skipped
- `VerifyOptions`: Bounds and switches of a run
- `render`: The report in format `fmt` (one of `FORMATS`)
- `run`: Evaluate every claim of `domain` (in source order) and, unless ``options.builtins`` is False, every provider's built-in properties
"""
from __future__ import annotations

from .context import VerifyOptions
from .drawing import automaton_svg
from .providers import DEFAULT_PROVIDERS, PropertyProvider
from .render import FORMATS, render
from .result import Artefact, Report, Result, Rule, Status
from .run import run

__all__ = [
    "Artefact", "automaton_svg", "DEFAULT_PROVIDERS", "FORMATS", "PropertyProvider", "render", "Report", "Result",
    "Rule", "run", "Status", "VerifyOptions",
]
