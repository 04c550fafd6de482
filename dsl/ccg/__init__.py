"""Combinatory categorial grammar for operator commands (seed 000, Sections IV and V.C).

One entry point: `parse_command(domain, text)` → `CommandParse` (tokens, distinct readings with a derivation
and a task network each, diagnostics). The pieces live in private-by-convention modules: `unify` (categories
with features and set arguments), `rules` (the combinators and their λ-terms), `tokenize`, `chart` (CKY with
normal-form constraints and packing), `render` (derivations as text and JSON) and `command` (the pipeline).

Public names:

- `MAX_CHART_ITEMS`: Most chart entries (span, category, logical form) one parse may build before it stops
- `MAX_DERIVATIONS`: Most derivations listed by ``--all-derivations`` (their number can grow like the Catalan numbers)
- `MAX_LF_SIZE`: Most nodes of one chart entry's logical form
- `Ambiguity`: A definite noun phrase several objects satisfy: its words, its column, the candidates
- `CommandParse`: What `parse_command` found
- `Derivation`: one derivation tree of a reading (rule, children, category, λ-term)
- `Reading`: One distinct logical form
- `derivation_to_json`: ``{"rule", "category", "logical_form", "span"
- `format_derivation`: The derivation as text in the seed's fraction style (see the module docstring)
- `paraphrase`: The command with its constituents bracketed as this derivation groups them
- `parse_chart`: Tokenize and chart-parse `text`
- `parse_command`: Parse an operator command into its distinct readings, each with a task network
- `unify`: The most specific category both `a` and `b` describe, or None when they clash
- `COMMAND_FILE`: The file name of spans located in the command text
"""
from __future__ import annotations

from .chart import Derivation, MAX_CHART_ITEMS, MAX_DERIVATIONS, MAX_LF_SIZE
from .translate import Ambiguity
from .command import CommandParse, parse_chart, parse_command, Reading
from .render import derivation_to_json, format_derivation, paraphrase
from .tokenize import COMMAND_FILE
from .unify import unify

__all__ = [
    "Ambiguity", "COMMAND_FILE", "CommandParse", "Derivation", "derivation_to_json", "format_derivation",
    "MAX_CHART_ITEMS", "MAX_DERIVATIONS", "MAX_LF_SIZE", "paraphrase", "parse_chart", "parse_command", "Reading",
    "unify",
]
