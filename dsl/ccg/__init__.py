"""Combinatory categorial grammar for operator commands (seed 000, Sections IV and V.C).

One entry point: `parse_command(domain, text)` → `CommandParse` (tokens, distinct readings with a derivation
and a task network each, diagnostics). The pieces live in private-by-convention modules: `unify` (categories
with features and set arguments), `rules` (the combinators and their λ-terms), `tokenize`, `chart` (CKY with
normal-form constraints and packing), `render` (derivations as text and JSON) and `command` (the pipeline).
"""
from dsl.ccg.chart import MAX_CHART_ITEMS, MAX_DERIVATIONS, MAX_LF_SIZE, Derivation
from dsl.ccg.command import CommandParse, Reading, parse_chart, parse_command
from dsl.ccg.render import derivation_to_json, format_derivation, paraphrase
from dsl.ccg.unify import unify

__all__ = ["MAX_CHART_ITEMS", "MAX_DERIVATIONS", "MAX_LF_SIZE", "CommandParse", "Derivation", "Reading", "derivation_to_json",
           "format_derivation", "paraphrase", "parse_chart", "parse_command", "unify"]
