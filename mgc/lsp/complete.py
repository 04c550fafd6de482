"""Completion: the keywords the grammar accepts at the cursor, and the declared names that fit there.

The declaration around the cursor is fed, up to the word being typed, to the LALR parser of the language
(Lark's interactive parser over `dsl.frontend.parser.grammar()`): the terminals it accepts next are exactly the
keywords that may follow. Its value stack (the tokens not yet reduced into a rule) says where the cursor is —
in a parameter list after `:` (a type), in a subtask list (a task or operator), after `pre` (a predicate),
inside a literal's parentheses (a variable or object)… — and the file's `Index` supplies the names.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache

from lark import Token
from lark.exceptions import LarkError

from dsl.frontend import LexError, Source
from dsl.core import DECLARATION_KEYWORDS
from dsl.frontend import grammar, grammar_literals, split_declarations

from mgc.lsp.index import Index

_WORD_BEFORE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@dataclass(frozen=True)
class Completion:
    label: str
    kind: str        # "keyword" or an index kind ("type", "predicate", "action", …)
    detail: str = ""


def _chunk(text: str, offset: int) -> int:
    """Offset where the declaration holding `offset` starts (0 before the first one)."""
    start = 0
    for s in split_declarations(text):
        if s <= offset:
            start = s
        else:
            break
    return start


def _parse_prefix(text: str, a: int, b: int):
    """(accepted terminal names, unreduced tokens and trees of the value stack), or None on a syntax error."""
    try:
        ip = grammar().parse_interactive(Source(text, a, b), start="decl")
        ip.exhaust_lexer()
        return ip.accepts(), list(ip.parser_state.value_stack)
    except (LarkError, LexError):
        return None


def complete(text: str, offset: int, index: Index | None) -> list[Completion]:
    """Completions at code-point `offset` of `text`."""
    word = _WORD_BEFORE.search(text, 0, offset)
    at = word.start() if word else offset
    a = _chunk(text, at)
    prefix = text[a:at]
    decl_keywords = [Completion(k, "keyword", "declaration") for k in DECLARATION_KEYWORDS]
    if not prefix.strip() or prefix.lstrip().startswith("#") and "\n" not in prefix:
        return decl_keywords
    parsed = _parse_prefix(text, a, at)
    if parsed is None:
        return decl_keywords + _names(index, ("type", "object", "predicate", "action"))
    accepts, stack = parsed
    literals = grammar_literals()
    out = [Completion(literals[t], "keyword") for t in sorted(accepts)
           if t in literals and literals[t].isalpha() and literals[t] not in DECLARATION_KEYWORDS]
    if "$END" in accepts:
        out += decl_keywords
    if "NAME" in accepts and index is not None:
        chunk = text[a:_chunk_end(text, a)]
        kinds = _context(stack)
        out += _names(index, kinds, _variables(index, text, a, at) + _written_variables(prefix),
                      _NONTERMINAL.findall(chunk))
        if "label" in kinds:  # the subtask labels of the method being written
            actions = set(index.declared("action"))
            out += [Completion(m.group(1), "label") for m in _LABEL.finditer(chunk) if m.group(2) in actions]
    return _unique(out)


_LABEL = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)\s*:\s*([A-Za-z_][A-Za-z0-9_]*)")
_NONTERMINAL = re.compile(r"<\s*([A-Za-z_][A-Za-z0-9_]*)\s*[(>]")
_PARAMS = re.compile(r"^\s*(?:operator|task|method)\s+(?:[A-Za-z_]\w*\s*=\s*)?[A-Za-z_]\w*\s*\(([^)]*)\)")
_VARS = re.compile(r"\bvars\s+(.*?)(?:\bpre\b|:\s*$|$)", re.S)


def _written_variables(prefix: str) -> list[str]:
    """Parameter names written in the declaration so far (the index misses a declaration that is unfinished)."""
    names = []
    m = _PARAMS.match(prefix)
    if m:
        names += [p.split(":")[0].strip() for p in m.group(1).split(",") if p.strip()]
    v = _VARS.search(prefix)
    if v:
        names += [p.split(":")[0].strip() for p in v.group(1).split(",") if ":" in p]
    return [n for n in names if re.fullmatch(r"[A-Za-z_]\w*", n)]


def _chunk_end(text: str, a: int) -> int:
    for s in split_declarations(text):
        if s > a:
            return s
    return len(text)


def _unique(items: list[Completion]) -> list[Completion]:
    seen: dict[str, Completion] = {}
    for c in items:
        seen.setdefault(c.label, c)
    return list(seen.values())


def _names(index: Index | None, kinds, variables: list[str] = (), nonterminals: list[str] = ()) -> list[Completion]:
    if index is None:
        return []
    out = []
    for kind in kinds:
        if kind == "label":
            continue
        if kind == "property":
            out += [Completion(name, "keyword", summary) for name, summary in _properties()]
            continue
        if kind == "variable":
            out += [Completion(v, "variable") for v in variables]
        elif kind.startswith("nonterminal:"):
            found = index.declared("nonterminal", "g:" + kind[12:]) + list(nonterminals)
            out += [Completion(n, "nonterminal") for n in found]
        else:
            out += [Completion(n, kind) for n in index.declared(kind)]
            if kind == "type" and "object" not in index.declared("type"):
                out.append(Completion("object", "type", "built-in"))
    return out


@lru_cache(maxsize=1)
def _properties() -> tuple[tuple[str, str], ...]:
    """The claim properties the verifier knows (`check SUBJECT PROPERTY`), with their summaries."""
    from verify import DEFAULT_PROVIDERS  # imported on first use: it brings the kinematics in
    seen: dict[str, str] = {}
    for provider in DEFAULT_PROVIDERS:
        for rule in provider.rules:
            seen.setdefault(rule.id.split(".", 1)[-1], rule.summary)
    return tuple(seen.items())


def _variables(index: Index | None, text: str, a: int, b: int) -> list[str]:
    """Variables defined in the declaration being written (operator parameters, method arguments, vars)."""
    if index is None:
        return []
    first_line = text.count("\n", 0, a) + 1
    last_line = text.count("\n", 0, b) + 1
    seen: dict[str, None] = {}
    for o in index.occurrences:
        if o.kind == "variable" and o.definition and first_line <= o.span.line <= last_line:
            seen.setdefault(o.name)
    return list(seen)


def _context(stack: list) -> tuple[str, ...]:
    """The kinds of name that fit after the parser's current value stack."""
    raw = [v for v in stack if isinstance(v, Token)]
    types = [t.type for t in raw]
    if not raw:
        return ()
    head = raw[0].type
    last = stack[-1]
    last_type = last.type if isinstance(last, Token) else None
    open_paren = _open_paren(raw)
    if head in ("TYPES",):
        return ("type",) if last_type == "LESSTHAN" else ()
    if head in ("OBJECTS", "PREDICATES", "TASK"):
        return ("type",) if last_type == "COLON" else ()
    if head == "INIT":
        return ("object",) if open_paren else ("predicate",)
    if head == "OPERATOR":
        clause = any(t in ("PRE", "DEL", "__ANON_0") for t in types)
        if not clause:
            return ("type",) if last_type == "COLON" else ()
        return ("variable", "object") if open_paren else ("predicate",)
    if head == "METHOD":
        if "ORDER" in types:
            return ("label",)
        if "VARS" in types and last_type == "COLON":
            return ("type",)
        if "PRE" in types:
            return ("variable", "object") if open_paren else ("predicate",)
        if "COLON" in types:  # the subtask list
            if open_paren:
                return ("variable", "object")
            return ("action",) if last_type in ("COLON", "COMMA") else ()
        return ("variable", "object") if open_paren else ("action",)
    if head == "AFFORDANCE":
        return ("action",) if "COLON" in types else ("type",)
    if head == "RECOGNIZE":
        if open_paren:
            return ("variable",)
        if last_type in ("COLON", "SLASH", "LBRACE", "COMMA", "GOALS", "LPAR"):
            return ("reccat",)
        return ("action",)
    if head == "LEXICON":
        if any(isinstance(v, Token) and v.type == "__ANON_1" for v in stack) or ":=" in [str(t) for t in raw]:
            return ("object", "type", "predicate", "action", "variable")
        return ("category",)
    if head in ("CATEGORIES", "RAISABLE"):
        return ("category",) if head == "RAISABLE" else ()
    if head == "CHECK":
        if open_paren:
            return ("object",)
        if last_type in ("LSQB", "LESSTHAN", "SEMICOLON"):
            return ("action",)
        if len(stack) == 1:
            return ("automaton", "action")
        if any(t in ("RSQB", "MORETHAN") for t in types):
            return ("predicate", "object")
        return ("property",) if len(stack) == 2 else ("automaton",)
    if head == "GRAMMAR":
        if last_type == "LESSTHAN" and len(raw) > 1:
            return (f"nonterminal:{raw[1]}",)
        return ()
    return ()


def _open_paren(raw: list[Token]) -> bool:
    depth = 0
    for t in raw:
        if t.type == "LPAR":
            depth += 1
        elif t.type == "RPAR":
            depth -= 1
    return depth > 0



