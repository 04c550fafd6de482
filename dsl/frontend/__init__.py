"""The `.mg` front end: source text → lexer → Lark grammar (`mg.lark`) → AST with spans (`dsl.frontend.ast`)
→ checker → the Domain IR; the formatter (`mgc fmt`) and the loader (`dsl.load`, `dsl.check_source`).

    >>> domain, diagnostics = check_source("domain d\\ntypes block\\nobjects b1: block\\n", "<doc>")
    >>> (domain.name, [o.name for o in domain.objects], diagnostics)
    ('d', ['b1'], [])

Public names:

- `parse_term`: a λ-term from text (``\\x. pick_up(x)``)
- `parse_category`: a CCG category from text (``S/NP``, ``(S\\NP)\\{A, B}``)
- `MAX_NESTING_DEPTH`: the deepest nesting accepted in one declaration or λ-term (E005)
- `BUILTIN_CONSTANTS`: the λ-term constants every lexicon may use (``seq``, ``and``, ``the``, ``from``…)
- `AffordanceNode`: an ``affordance TYPE: ACTION…`` declaration
- `AutomatonNode`: `source` is ``"strings"``, ``"file"`` or ``"regex"``
- `CAtomic`: an atomic category as written
- `CFunctor`: a slash category ``A/B`` or ``A\\B`` as written
- `CategoryNode`: a category as written (any category node)
- `ClaimNode`: ``check SUBJECT PROPERTY [ARG]`` (kind ``"property"``) or ``check [prog] φ`` / ``check <prog> φ`` (kind ``"box"`` / ``"diamond"``, with the program's calls and the formula as an expression)
- `Decl`: a top-level declaration (any declaration node)
- `DomainNode`: the ``domain NAME`` declaration
- `GrammarNode`: a ``grammar NAME`` declaration with its productions
- `Ident`: A name as written, with its place
- `InitNode`: an ``init`` declaration
- `LexEntryNode`: a lexicon entry as written: phrase, category, λ-term
- `LexError`: A character that starts no token, at code-point offset `pos`
- `LexiconNode`: the ``lexicon`` block
- `LiteralNode`: a literal ``[not] p(a, …)`` as written
- `MethodNode`: a ``method`` declaration
- `Module`: a parsed file: its declarations and syntax diagnostics
- `NamesNode`: ``categories S, NP`` (kind ``"categories"``) or ``raisable NP`` (kind ``"raisable"``)
- `ObjectsNode`: an ``objects`` declaration
- `OperatorNode`: an ``operator`` declaration
- `ParamNode`: a typed parameter ``x: type``
- `PredicatesNode`: a ``predicates`` declaration
- `RecEntryNode`: a recognition lexicon entry ``ACTION : category``
- `RecGoalsNode`: the ``goals`` line of a ``recognize`` block
- `RecognizeNode`: the ``recognize`` block
- `Source`: The part ``text[start:end]`` of a file that one parse reads (no copy is made)
- `TLam`: a λ-abstraction ``\\x y. t`` as written
- `TName`: a name in a λ-term as written
- `TaskNode`: a ``task`` declaration
- `TermNode`: a λ-term as written (any term node)
- `TypesNode`: a ``types`` declaration
- `grammar_literals`: Terminal name → its literal text, for the grammar's keyword and punctuation terminals
- `category_value`: The `dsl.core.category` value of a syntax tree (features already sorted by the parser)
- `check_file`: `check_source` on a file's bytes
- `check_module`: check a parsed file: the Domain (None on errors) and every diagnostic
- `check_source`: Parse and check `.mg` source
- `decode_source`: UTF-8 text of `data` (a leading BOM dropped), or E006 at the first byte that is not UTF-8
- `format_source`: The canonical layout of `text`
- `grammar`: The one Lark LALR parser of the language (built once per process), fed by `dsl.frontend.lexer.MgLexer`
- `load`: The checked Domain of a `.mg` file
- `loads`: The checked Domain of `.mg` source text
- `normalize_line_ends`: `text` with every lone carriage return made a line feed (offsets unchanged)
- `parse_expr`: Parse a guard/rule expression
- `parse_module`: parse a whole file into a `Module` (every independent syntax error reported)
- `split_declarations`: Offsets where top-level declarations start (a declaration keyword outside strings and comments)
- `term_value`: The `dsl.core.lam` term of a syntax tree
"""
from __future__ import annotations

from .ast import (AffordanceNode, AutomatonNode, CategoryNode, CAtomic, CFunctor, ClaimNode, Decl, DomainNode,
    GrammarNode, Ident, InitNode, LexEntryNode, LexiconNode, LiteralNode, MethodNode, Module, NamesNode,
    ObjectsNode, OperatorNode, ParamNode, PredicatesNode, RecEntryNode, RecGoalsNode, RecognizeNode, TaskNode,
    TermNode, TLam, TName, TypesNode)
from .checker import check_module
from .fmt import format_source
from .lexer import LexError, Source
from .loader import check_file, check_source, decode_source, load, loads, normalize_line_ends
from .parser import (category_value, grammar, grammar_literals, parse_category, parse_expr, parse_module,
    parse_term, split_declarations, term_value)
from .builder import MAX_NESTING_DEPTH
from .check_language import BUILTIN_CONSTANTS

__all__ = [
    "BUILTIN_CONSTANTS", "MAX_NESTING_DEPTH", "parse_category", "parse_term",
    "AffordanceNode", "AutomatonNode", "category_value", "CategoryNode", "CAtomic",
    "CFunctor", "check_file", "check_module", "check_source", "ClaimNode", "Decl",
    "decode_source", "DomainNode", "format_source", "grammar", "grammar_literals", "GrammarNode", "Ident", "InitNode", "LexEntryNode",
    "LexError", "LexiconNode", "LiteralNode", "load", "loads", "MethodNode", "normalize_line_ends", "Module", "NamesNode", "ObjectsNode",
    "OperatorNode", "ParamNode", "parse_expr", "parse_module", "PredicatesNode", "RecEntryNode", "RecGoalsNode",
    "RecognizeNode", "Source", "split_declarations", "TaskNode", "term_value", "TermNode", "TLam", "TName",
    "TypesNode",
]
