"""The verifier: properties of automata, grammars and HTN domains, proved or refuted with counterexamples.

One entry point, ``run(domain, options=None) -> Report`` (every ``check`` claim of the domain, then the
built-in properties), and renderers of a `Report`: ``render(report, fmt)`` with fmt ``text``, ``json``,
``sarif`` (2.1.0) or ``html``. New property families plug in as `PropertyProvider` values
(`verify.providers.DEFAULT_PROVIDERS`).
"""
from __future__ import annotations

from verify.context import VerifyOptions
from verify.providers import DEFAULT_PROVIDERS, PropertyProvider
from verify.render import FORMATS, render
from verify.result import Artefact, Report, Result, Rule, Status
from verify.run import run

__all__ = ["Artefact", "DEFAULT_PROVIDERS", "FORMATS", "PropertyProvider", "Report", "Result", "Rule", "Status",
           "VerifyOptions", "render", "run"]
