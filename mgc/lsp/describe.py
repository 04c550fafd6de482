"""What the language server says about a name: hover texts, the outline, folding ranges, semantic tokens.

Plain functions over the `Index` of a file (and its checked `Domain` when the file has no error, for the
β-normal λ-terms and the recognition lexicon derived from the methods). Positions stay in the project's
convention (1-based lines, code-point columns); `mgc.lsp.positions` converts them for the client.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

from dsl.frontend import (AffordanceNode, AutomatonNode, ClaimNode, Decl, DomainNode, GrammarNode, LexEntryNode,
    LexiconNode, LiteralNode, MethodNode, NamesNode, ObjectsNode, OperatorNode, PredicatesNode, RecEntryNode,
    RecGoalsNode, RecognizeNode, TaskNode, TypesNode)
from dsl.core import Domain
from dsl.core import Atomic, Functor, SetFunctor
from dsl.core import Span
from dsl.core import format_term
from dsl.core import DECLARATION_KEYWORDS
from dsl.frontend import category_value, term_value

from mgc.lsp.index import Index, Occurrence
from mgc.lsp.positions import LINE_END


def _params(params) -> str:
    return ", ".join(f"{p.name.name}: {p.type.name}" for p in params)


def _literal(lit: LiteralNode) -> str:
    args = f"({', '.join(a.name for a in lit.args)})" if lit.args else ""
    return ("not " if lit.negated else "") + lit.name.name + args


def _literals(lits) -> str:
    return ", ".join(_literal(x) for x in lits)


def _method_text(m: MethodNode) -> str:
    name = f"{m.name.name} = " if m.name else ""
    head = f"{name}{m.task.name}({', '.join(a.name for a in m.args)})"
    if m.vars:
        head += f" vars {_params(m.vars)}"
    if m.pre:
        head += f" pre {_literals(m.pre)}"
    subs = ", ".join((f"{s.label.name}: " if s.label else "") + s.task.name +
                     (f"({', '.join(a.name for a in s.args)})" if s.args else "") for s in m.subtasks)
    text = f"method {head}:\n  {subs or '(no subtasks)'}"
    if m.order:
        text += "\n  order " + ", ".join(f"{a.name} < {b.name}" for a, b in m.order)
    return text


def _result_name(category) -> str:
    while isinstance(category, (Functor, SetFunctor)):
        category = category.result
    return category.name if isinstance(category, Atomic) else str(category)


def _code(text: str) -> str:
    return f"```mg\n{text}\n```"


def hover_text(index: Index, occ: Occurrence, domain: Domain | None) -> str:
    """Markdown describing the name under the cursor."""
    decls = index.module.decls
    kind, name = occ.kind, occ.name
    if kind == "action":
        parts = []
        for d in decls:
            if isinstance(d, OperatorNode) and d.name.name == name:
                lines = [f"operator {name}({_params(d.params)})"]
                for word, lits in (("pre", d.pre), ("add", d.add), ("del", d.delete)):
                    lines.append(f"  {word} {_literals(lits) if lits else '—'}")
                parts.append(_code("\n".join(lines)))
            elif isinstance(d, TaskNode) and d.name.name == name:
                methods = [m for m in decls if isinstance(m, MethodNode) and m.task.name == name]
                text = f"task {name}({_params(d.params)})"
                parts.append(_code(text))
                parts.append(f"**{len(methods)} method{'s' * (len(methods) != 1)}**")
                parts.extend(_code(_method_text(m)) for m in methods)
                derived = _derived(domain, name)
                if derived:
                    parts.append("**recognition categories derived from the methods**")
                    parts.append(_code("\n".join(derived)))
        return "\n\n".join(parts) or f"`{name}`: undeclared task or operator"
    if kind == "method":
        for d in decls:
            if isinstance(d, MethodNode) and d.name and d.name.name == name:
                return _code(_method_text(d))
    if kind == "label":
        d = index.decl_of(occ)
        if isinstance(d, MethodNode):
            for s in d.subtasks:
                if s.label and s.label.name == name:
                    args = f"({', '.join(a.name for a in s.args)})" if s.args else ""
                    return _code(f"{name}: {s.task.name}{args}") + f"\n\nsubtask of `{d.task.name}`"
    if kind == "predicate":
        for d in decls:
            if isinstance(d, PredicatesNode):
                for s in d.sigs:
                    if s.name.name == name:
                        ps = ", ".join((f"{p.name.name}: " if p.name else "") + p.type.name for p in s.params)
                        return _code(f"predicate {name}" + (f"({ps})" if s.params else ""))
    if kind == "type":
        parent = next((t.parent.name for d in decls if isinstance(d, TypesNode) for t in d.items
                       if t.name.name == name and t.parent), None)
        objs = [n.name for d in decls if isinstance(d, ObjectsNode) for g in d.groups if g.type.name == name
                for n in g.names]
        text = f"type {name}" + (f" < {parent}" if parent else "")
        return _code(text) + (f"\n\nobjects: {', '.join(objs)}" if objs else "")
    if kind == "object":
        for d in decls:
            if isinstance(d, ObjectsNode):
                for g in d.groups:
                    if any(n.name == name for n in g.names):
                        return _code(f"object {name}: {g.type.name}")
    if kind == "reccat":
        return _reccat_text(index, name, domain)
    if kind == "category":
        uses = sum(1 for o in index.occurrences if o.key == occ.key and not o.definition)
        return _code(f"category {name}") + f"\n\natomic CCG category, used {uses} time{'s' * (uses != 1)}"
    if kind == "nonterminal":
        g = index.decl_of(occ)
        if isinstance(g, GrammarNode):
            n = sum(1 for p in g.productions if p.lhs == name)
            return _code(f"<{name}>") + f"\n\nnonterminal of grammar `{g.name.name}`, {n} alternative" + \
                "s" * (n != 1)
    if kind == "automaton":
        for d in decls:
            if isinstance(d, AutomatonNode) and d.name.name == name:
                what = {"strings": f"{len(d.strings)} demonstrations", "file": f"learned from {d.path!r}",
                        "regex": f"regex {d.regex_text}"}[d.source]
                return _code(f"automaton {name}") + f"\n\n{what}"
            if isinstance(d, GrammarNode) and d.name.name == name:
                return _code(f"grammar {name}") + f"\n\n{len(d.productions)} productions"
    if kind == "variable":
        return _code(f"{name}") + "\n\nvariable"
    return f"`{name}`"


def _derived(domain: Domain | None, goal: str) -> list[str]:
    """The derived recognition entries whose result is `goal` (or one of its intermediate categories)."""
    if domain is None:
        return []
    try:
        from dsl.recognize import derive
        entries = derive(domain).recognition.entries
    except Exception:  # noqa: BLE001 - a hover never fails; the derivation reports its own warnings elsewhere
        return []
    out = []
    for e in entries:
        result = _result_name(e.category)
        if result == goal or result.startswith(f"{goal}_") or any(
                m.task == goal and result.startswith(m.name) for m in domain.methods):
            args = ", ".join(p.name for p in e.params)
            out.append(f"{e.action}({args}) : {e.category}")
    return out


def _reccat_text(index: Index, name: str, domain: Domain | None) -> str:
    entries = []
    goal = False
    for d in index.module.decls:
        if isinstance(d, RecognizeNode):
            for item in d.items:
                if isinstance(item, RecGoalsNode):
                    goal = goal or any(n.name == name for n in item.names)
                elif _result_name(category_value(item.category)) == name:
                    args = ", ".join(a.name for a in item.args)
                    entries.append(f"{item.action.name}({args}) : {category_value(item.category)}")
    parts = [_code(f"recognition category {name}" + (" (goal)" if goal else ""))]
    if entries:
        parts.append("**produced by**\n\n" + _code("\n".join(entries)))
    derived = _derived(domain, name)
    if derived:
        parts.append("**derived from the methods**\n\n" + _code("\n".join(derived)))
    return "\n\n".join(parts)


def lexicon_hover(entry: LexEntryNode, domain: Domain | None) -> str:
    """A lexicon phrase: its category and λ-term (β-normal, as compiled, when the file checks)."""
    category = category_value(entry.category)
    term = format_term(term_value(entry.term))
    if domain is not None:
        for e in domain.lexicon:
            if e.span.line == entry.span.line and e.span.column == entry.span.column:
                term = format_term(e.semantics)
                break
    return _code(f'"{entry.phrase}" : {category} := {term}') + "\n\nlexicon entry: category and λ-term"


# ----------------------------------------------------------------------------------------------- outline


@dataclass(frozen=True)
class Symbol:
    name: str
    kind: str           # an LSP SymbolKind name: "Module", "Class", "Function", …
    span: Span          # the whole declaration
    selection: Span     # its name
    children: tuple["Symbol", ...] = ()


def _decl_symbols(d: Decl) -> list[Symbol]:
    s = d.span
    if isinstance(d, DomainNode):
        return [Symbol(d.name.name, "Module", s, d.name.span)]
    if isinstance(d, TypesNode):
        return [Symbol(t.name.name, "Class", t.span, t.name.span) for t in d.items]
    if isinstance(d, ObjectsNode):
        return [Symbol(n.name, "Constant", g.span, n.span) for g in d.groups for n in g.names]
    if isinstance(d, PredicatesNode):
        return [Symbol(x.name.name, "Boolean", x.span, x.name.span) for x in d.sigs]
    if isinstance(d, OperatorNode):
        return [Symbol(d.name.name, "Function", s, d.name.span)]
    if isinstance(d, TaskNode):
        return [Symbol(d.name.name, "Interface", s, d.name.span)]
    if isinstance(d, MethodNode):
        label = d.name or d.task
        kids = tuple(Symbol(x.label.name, "Field", x.span, x.label.span) for x in d.subtasks if x.label)
        return [Symbol(label.name, "Method", s, label.span, kids)]
    if isinstance(d, NamesNode):
        return [Symbol(n.name, "TypeParameter", n.span, n.span) for n in d.names]
    if isinstance(d, LexiconNode):
        kids = tuple(Symbol(f'"{e.phrase}"', "String", e.span, e.phrase_span) for e in d.entries)
        return [Symbol("lexicon", "Namespace", _cover(s, [e.span for e in d.entries]), s, kids)]
    if isinstance(d, RecognizeNode):
        kids = tuple(Symbol(i.action.name, "Event", i.span, i.action.span) for i in d.items
                     if isinstance(i, RecEntryNode))
        return [Symbol("recognize", "Namespace", _cover(s, [i.span for i in d.items]), s, kids)]
    if isinstance(d, AffordanceNode):
        return [Symbol(f"affordance {d.type.name}", "Property", s, d.type.span)]
    if isinstance(d, AutomatonNode):
        return [Symbol(d.name.name, "Enum", s, d.name.span)]
    if isinstance(d, GrammarNode):
        seen: dict[str, Span] = {}
        for p in d.productions:
            seen.setdefault(p.lhs, p.span)
        kids = tuple(Symbol(f"<{n}>", "Struct", sp, sp) for n, sp in seen.items())
        return [Symbol(d.name.name, "Struct", s, d.name.span, kids)]
    if isinstance(d, ClaimNode):
        text = (f"{d.subject.name} {d.property.name}" if d.kind == "property" else
                (f"[{d.program_text}] " if d.kind == "box" else f"<{d.program_text}> ") + d.formula_text)
        return [Symbol(f"check {text}", "Boolean", s, s)]
    return []


def _cover(span: Span, spans: list[Span]) -> Span:
    end = max([(x.end_line, x.end_column) for x in spans] + [(span.end_line, span.end_column)])
    return Span(span.file, span.line, span.column, end[0], end[1])


def document_symbols(index: Index) -> list[Symbol]:
    return [sym for d in index.module.decls for sym in _decl_symbols(d)]


def folding_ranges(index: Index, text: str) -> list[tuple[int, int, str]]:
    """(first line, last line, "region" | "comment"), 1-based, for declarations and comment blocks."""
    out = []
    for d in index.module.decls:
        s = d.span
        if isinstance(d, (LexiconNode, RecognizeNode)):
            s = _cover(s, [e.span for e in getattr(d, "entries", getattr(d, "items", ()))])
        if s.end_line > s.line:
            out.append((s.line, s.end_line, "region"))
    start = None
    lines = LINE_END.split(text)
    for i, line in enumerate(lines + [""], 1):
        if line.lstrip().startswith("#"):
            start = start or i
        else:
            if start is not None and i - 1 > start:
                out.append((start, i - 1, "comment"))
            start = None
    return sorted(out)


TOKEN_TYPES = ("type", "enumMember", "function", "method", "class", "parameter", "struct", "label", "variable",
               "namespace", "event", "keyword", "comment", "string", "number")
"""The semantic-token legend: what each kind of name is shown as, then the lexical classes."""

_LEXICAL = re.compile(r'(?P<string>"(?:[^"\\\n]|\\.)*")|(?P<comment>#[^\n]*)|(?P<number>(?<![A-Za-z0-9_])[0-9]+'
                      r'(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?)|(?P<keyword>(?<![A-Za-z0-9_])(?:'
                      + "|".join(DECLARATION_KEYWORDS) + r')(?![A-Za-z0-9_]))')
"""Strings, comments, numbers and the reserved declaration keywords (keywords everywhere, so safe to colour
without the parser)."""

_KIND_TOKEN = {"type": "type", "object": "enumMember", "predicate": "function", "action": "method",
               "method": "namespace", "label": "label", "category": "class", "reccat": "event",
               "nonterminal": "struct", "automaton": "namespace", "variable": "parameter"}


def semantic_tokens(index: Index, text: str = "") -> list[tuple[int, int, int, int]]:
    """(line, column, length, token type index) in code points, 1-based, sorted, not overlapping: every name,
    and (given the text) strings, comments, numbers and declaration keywords."""
    out = {}
    for o in index.occurrences:
        out.setdefault((o.span.line, o.span.column), (o.span.end_column - o.span.column,
                                                      TOKEN_TYPES.index(_KIND_TOKEN[o.kind])))
    line, line_start = 1, 0
    for m in _LEXICAL.finditer(text):
        start = m.start()
        while True:
            nl = text.find("\n", line_start, start)
            if nl < 0:
                break
            line, line_start = line + 1, nl + 1
        column = start - line_start + 1
        if (line, column) not in out:
            out[(line, column)] = (m.end() - start, TOKEN_TYPES.index(m.lastgroup))
    return [(ln, col, length, kind) for (ln, col), (length, kind) in sorted(out.items())]
