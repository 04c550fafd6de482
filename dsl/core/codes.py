"""The stable diagnostic codes of the `.mg` front end, with a one-line meaning each (docs/language.md).

Codes never change meaning once released; new checks get new codes. ``E0xx`` are lexical/syntactic or file
problems, ``E1xx`` semantic errors, ``W2xx`` warnings.
"""
from __future__ import annotations

CODES: dict[str, str] = {
    "E001": "syntax error: unexpected token",
    "E002": "syntax error: unexpected character",
    "E003": "syntax error: unexpected end of input",
    "E004": "unterminated string",
    "E005": "nesting deeper than the limit (MAX_NESTING_DEPTH)",
    "E006": "file is not valid UTF-8",
    "E007": "file cannot be read",
    "E008": "too many errors; the rest of the file was not checked",
    "E101": "undefined type",
    "E102": "undefined predicate",
    "E103": "undefined task or operator",
    "E104": "undefined object or variable",
    "E105": "duplicate declaration",
    "E106": "wrong number of arguments",
    "E107": "argument type does not match the parameter type",
    "E108": "method for an undeclared compound task",
    "E109": "order names an undefined subtask label",
    "E110": "cycle in a method's ordering",
    "E111": "free name in a λ-term is not declared nor a built-in constant",
    "E112": "undeclared atomic category",
    "E113": "undefined automaton or grammar",
    "E114": "undefined nonterminal",
    "E115": "negative literal where only positive literals are allowed (init, add, del)",
    "E116": "cycle in the type hierarchy",
    "E117": "duplicate subtask label in a method",
    "E118": "recognition category that no recognition entry produces",
    "E119": "demonstration file not found",
    "E120": "empty lexicon phrase",
    "E121": "λ-term without a β-normal form within the step limit (dsl.core.lam.BETA_STEP_LIMIT)",
    "W201": "unknown claim property (passed on to the verifier unchanged)",
}

MAX_NESTING_DEPTH = 100
"""Deepest nesting (parse-tree levels inside one declaration, or λ-binders/applications inside one term)
accepted. Every later stage (β-reduction, category unification, expression evaluation, the regex printer and
Thompson's construction) walks these trees recursively; the limit keeps them far from Python's recursion
limit. Exceeding it is error E005, in a `.mg` file (`dsl.frontend`) and in a regular expression given from
Python (`dsl.automata.parse_regex`) alike."""

MAX_DIAGNOSTICS = 200
"""At most this many diagnostics are reported for one file; a garbage file of many megabytes would otherwise
produce millions of lines. The rest of the file is skipped (E008)."""
