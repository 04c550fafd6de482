"""Checks of the language-level declarations: categories, lexicon, recognition lexicon, affordances,
automata, Motion Grammars and claims (the second half of the checker, `dsl.frontend.checker`, sharing its `Scope`)."""
from __future__ import annotations

from pathlib import Path
from typing import Iterator

from dsl.frontend import ast
from dsl.core import (Affordance, AutomatonDecl, BinOp, Call, Claim, Expr, GrammarDecl, LexEntry, Name,
    NonterminalRef, Param, RecEntry, Recognition, UnOp)
from dsl.frontend.scope import Scope, check_args
from dsl.core import LimitExceeded, MgError
from dsl.core import BETA_STEP_LIMIT, beta_normal
from dsl.frontend.parser import category_value, term_value

BUILTIN_CONSTANTS = frozenset({
    "seq", "par", "and", "or", "not", "if", "the", "a", "an", "some", "every", "all", "it",
    "from", "to", "on", "at", "with", "near", "in", "into", "onto", "of", "by", "up", "down",
})
"""Logical constants a λ-term may use without declaring them (docs/language.md, "Built-in constants"):
`seq` (the dynamic-logic sequence `;`), `par`, `and`, `or`, `not`, `if`; the determiners `the`, `a`, `an`,
`some`, `every`, `all` and the pronoun `it` (resolved against the objects and the initial state); the
prepositions `from`, `to`, `on`, `at`, `with`, `near`, `in`, `into`, `onto`, `of`, `by`, `up`, `down`."""

KNOWN_CLAIM_PROPERTIES = frozenset({
    # automata (docs/language.md, "Verification claims")
    "deterministic", "complete", "minimal", "trim", "deadlock_free", "empty", "nonempty", "finite",
    "infinite", "within", "equivalent",
    # grammars
    "productive", "reachable", "nullable", "ll1", "left_recursion_free", "unambiguous",
    # HTN domain
    "methods", "acyclic", "typed", "decomposable", "recognized",
    # assembly geometry (verify/placements.py)
    "collision_free",
})
"""Claim words the toolkit knows; others get warning W201 and are passed to the verifier unchanged."""

REFERENCE_PROPERTIES = frozenset({"within", "equivalent"})
"""Claim properties whose argument names another automaton or grammar (checked, E113)."""


# ----------------------------------------------------------------------------------------------- λ-terms


def _term_names(node: ast.TermNode, bound: frozenset[str] = frozenset()) -> Iterator[tuple[ast.TName, bool]]:
    """Every name occurrence with whether it is bound, applications' heads included."""
    stack = [(node, bound)]
    while stack:
        n, env = stack.pop()
        if isinstance(n, ast.TName):
            yield n, n.name in env
        elif isinstance(n, ast.TLam):
            stack.append((n.body, env | {p.name for p in n.params}))
        else:
            stack.append((n.fn, env))
            stack.extend((a, env) for a in n.args)


def _term_calls(node: ast.TermNode, bound: frozenset[str] = frozenset()) -> Iterator[ast.TApp]:
    """Applications whose head is a free name (candidates for an arity check)."""
    stack = [(node, bound)]
    while stack:
        n, env = stack.pop()
        if isinstance(n, ast.TLam):
            stack.append((n.body, env | {p.name for p in n.params}))
        elif isinstance(n, ast.TApp):
            if isinstance(n.fn, ast.TName) and n.fn.name not in env:
                yield n
            stack.append((n.fn, env))
            stack.extend((a, env) for a in n.args)


def _check_term(scope: Scope, node: ast.TermNode, known: frozenset[str]):
    for name, bound in _term_names(node):
        if not bound and name.name not in known and name.name not in BUILTIN_CONSTANTS:
            scope.report("E111", f"free name '{name.name}' in λ-term is not a declared object, type, predicate, "
                                 f"task or operator, nor a built-in constant", name.span,
                         *scope.hint(name.name, known, BUILTIN_CONSTANTS))
    for app in _term_calls(node):
        head = app.fn.name
        params = scope.schema(head)
        if params is None:
            params = scope.predicates.get(head)
        if params is not None and len(params) != len(app.args):
            scope.report("E106", f"{head} takes {len(params)} argument{'s' * (len(params) != 1)}, "
                                 f"got {len(app.args)}", app.span)
    try:
        term = term_value(node)
        beta_normal(term)
        return term
    except LimitExceeded as exc:
        scope.report("E121", f"λ-term has no β-normal form within {BETA_STEP_LIMIT} steps",
                     node.span, *(d.message for d in exc.diagnostics[:1]))
        return None
    except MgError as exc:
        scope.diagnostics.extend(exc.diagnostics)
        return None


# ----------------------------------------------------------------------------------------------- categories


def _atoms(node: ast.CategoryNode) -> Iterator[ast.CAtomic]:
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, ast.CAtomic):
            yield n
        elif isinstance(n, ast.CFunctor):
            stack.extend((n.argument, n.result))
        else:
            stack.extend(reversed(n.arguments))
            stack.append(n.result)


def _result_atom(node: ast.CategoryNode) -> ast.CAtomic:
    while not isinstance(node, ast.CAtomic):
        node = node.result
    return node


def _lexicon(scope: Scope, decls) -> tuple[LexEntry, ...]:
    entries = []
    known = frozenset(scope.objects.keys() | scope.types.keys() | scope.predicates.keys()
                      | scope.operators.keys() | scope.tasks.keys() | {"object"})
    for d in decls:
        if not isinstance(d, ast.LexiconNode):
            continue
        for e in d.entries:
            words = tuple(e.phrase.lower().split())
            if not words:
                scope.report("E120", "empty lexicon phrase", e.phrase_span)
            for atom in _atoms(e.category):
                if atom.name not in scope.categories:
                    scope.report("E112", f"undeclared atomic category '{atom.name}' (declare it in "
                                         f"`categories`)", atom.span, *scope.hint(atom.name, scope.categories))
            term = _check_term(scope, e.term, known)
            if words and term is not None:
                entries.append(LexEntry(words, category_value(e.category), term, e.span))
    return tuple(entries)


def _recognition(scope: Scope, decls) -> Recognition | None:
    blocks = [d for d in decls if isinstance(d, ast.RecognizeNode)]
    if not blocks:
        return None
    for extra in blocks[1:]:
        scope.report("E105", "duplicate `recognize` block (write one recognition lexicon)", extra.span)
    entries, goal_idents, produced = [], [], set()
    items = [i for i in blocks[0].items]
    for item in items:
        if isinstance(item, ast.RecEntryNode):
            produced.add(_result_atom(item.category).name)
    for item in items:
        if isinstance(item, ast.RecGoalsNode):
            goal_idents.extend(item.names)
            continue
        op_params = scope.operators.get(item.action.name)
        params: tuple[Param, ...] = ()
        if op_params is None:
            scope.report("E103", f"undefined operator '{item.action.name}' in the recognition lexicon",
                         item.action.span, *scope.hint(item.action.name, scope.operators))
        elif item.args and len(item.args) != len(op_params):
            scope.report("E106", f"{item.action.name} takes {len(op_params)} argument"
                                 f"{'s' * (len(op_params) != 1)}, got {len(item.args)}", item.action.span)
        else:
            params = tuple(Param(a.name, p.type, a.span) for a, p in zip(item.args, op_params))
        variables = {a.name for a in item.args}
        for atom in _atoms(item.category):
            if atom.name not in produced:
                scope.report("E118", f"category '{atom.name}' is produced by no recognition entry",
                             atom.span)
            for p in atom.params:
                if p.name not in variables and p.name not in scope.objects:
                    scope.undefined("E104", "object or variable", p.name, p.span, variables, scope.objects,
                                    suffix=" in category")
        entries.append(RecEntry(item.action.name, category_value(item.category), params, item.span))
    for g in goal_idents:
        if g.name not in produced:
            scope.report("E118", f"goal category '{g.name}' is produced by no recognition entry", g.span)
    return Recognition(tuple(entries), tuple(g.name for g in goal_idents), False, blocks[0].span)


# ----------------------------------------------------------------------------------------------- the rest


def _affordances(scope: Scope, decls) -> tuple[Affordance, ...]:
    out = []
    for d in decls:
        if isinstance(d, ast.AffordanceNode):
            if not scope.known_type(d.type.name):
                scope.undefined("E101", "type", d.type.name, d.type.span, scope.type_names())
            for a in d.actions:
                if scope.schema(a.name) is None:
                    scope.undefined("E103", "task or operator", a.name, a.span, scope.tasks, scope.operators)
            out.append(Affordance(d.type.name, tuple(a.name for a in d.actions), d.span))
    return tuple(out)


def _shown_path(path: Path, limit: int = 120) -> str:
    text = "".join(c if c.isprintable() else f"\\x{ord(c):02x}" for c in str(path))
    return text if len(text) <= limit else text[:limit // 2] + "…" + text[-limit // 2:]


def _demonstration_problem(target: Path) -> str | None:
    """Why a ``learned from`` file cannot be read (not found, a folder, a name the system refuses), or None.
    Asking the file system may itself fail (a name too long, a loop of links): that is a problem too, never an
    exception."""
    try:
        if target.is_file():
            return None
        return "is not a regular file" if target.exists() else "not found"
    except (OSError, ValueError) as exc:  # ENAMETOOLONG, ELOOP, EACCES; ValueError: a NUL in the name
        reason = getattr(exc, "strerror", None) or "a name the system cannot look up"
        return f"cannot be looked up ({reason.lower()})"


def _automata(scope: Scope, decls, base_dir: Path | None) -> tuple[AutomatonDecl, ...]:
    out = []
    for d in decls:
        if not isinstance(d, ast.AutomatonNode):
            continue
        if d.source == "file":
            target = Path(d.path)
            if not target.is_absolute() and base_dir is not None:
                target = base_dir / target
            problem = _demonstration_problem(target)
            if problem:
                scope.report("E119", f"demonstration file {problem}: {_shown_path(target)}", d.path_span or d.span)
            out.append(AutomatonDecl(d.name.name, "file", path=str(target), span=d.span))
        elif d.source == "regex":
            out.append(AutomatonDecl(d.name.name, "regex", regex=d.regex_text, regex_span=d.regex_span,
                                        span=d.span))
        else:
            out.append(AutomatonDecl(d.name.name, "strings", strings=d.strings, span=d.span))
    return tuple(out)


def _grammar(scope: Scope, g: ast.GrammarNode) -> GrammarDecl:
    arity: dict[str, int] = {}
    for p in g.productions:
        if p.lhs in arity and arity[p.lhs] != len(p.params):
            scope.report("E106", f"nonterminal <{p.lhs}> has {arity[p.lhs]} parameters elsewhere, "
                                 f"{len(p.params)} here", p.span)
        arity.setdefault(p.lhs, len(p.params))
    for p in g.productions:
        for sym in p.rhs:
            if isinstance(sym, NonterminalRef):
                if sym.name not in arity:
                    scope.report("E114", f"nonterminal <{sym.name}> has no production in grammar "
                                         f"{g.name.name}", sym.span, *scope.hint(sym.name, arity))
                elif arity[sym.name] != len(sym.args):
                    scope.report("E106", f"<{sym.name}> takes {arity[sym.name]} argument"
                                         f"{'s' * (arity[sym.name] != 1)}, got {len(sym.args)}", sym.span)
    return GrammarDecl(g.name.name, g.productions, g.span)


def _formula_atoms(e: Expr) -> Iterator[Expr]:
    stack = [e]
    while stack:
        n = stack.pop()
        if isinstance(n, BinOp) and n.op in ("and", "or"):
            stack.extend((n.right, n.left))
        elif isinstance(n, UnOp) and n.op == "not":
            stack.append(n.operand)
        else:
            yield n


def _claim(scope: Scope, c: ast.ClaimNode) -> Claim:
    if c.kind == "property":
        subject, prop = c.subject, c.property
        if subject.name not in scope.automata and subject.name not in scope.grammars and \
                scope.schema(subject.name) is None:
            scope.undefined("E113", "automaton or grammar", subject.name, subject.span, scope.automata,
                            scope.grammars, scope.tasks, scope.operators)
        if prop.name not in KNOWN_CLAIM_PROPERTIES:
            scope.warn("W201", f"unknown claim property '{prop.name}'", prop.span,
                       *scope.hint(prop.name, KNOWN_CLAIM_PROPERTIES))
        arg = c.argument
        if prop.name in REFERENCE_PROPERTIES and arg is None:
            scope.report("E113", f"`{prop.name}` needs the name of an automaton or grammar", prop.span)
        if prop.name in REFERENCE_PROPERTIES and arg is not None and arg.name not in scope.automata \
                and arg.name not in scope.grammars:
            scope.undefined("E113", "automaton or grammar", arg.name, arg.span, scope.automata, scope.grammars)
        return Claim(subject.name, prop.name, arg.name if arg else None, c.span)
    for call in c.program:
        schema = scope.schema(call.name.name)
        if schema is None:
            scope.undefined("E103", "task or operator", call.name.name, call.name.span, scope.tasks,
                            scope.operators)
        else:
            check_args(scope, call.name.name, schema, call.args, {}, call.span)
    for atom in _formula_atoms(c.formula):
        if isinstance(atom, Call):
            name, args = atom.name, atom.args
        elif isinstance(atom, Name):
            name, args = atom.name, ()
        else:
            continue
        params = scope.predicates.get(name)
        if params is None:
            scope.undefined("E102", "predicate", name, atom.span, scope.predicates)
            continue
        idents = []
        for a in args:
            if isinstance(a, Name):
                idents.append(ast.Ident(a.name, a.span))
            else:
                scope.report("E104", "predicate arguments in a claim must be object names", a.span)
        if len(idents) == len(args):
            check_args(scope, f"predicate {name}", params, tuple(idents), {}, atom.span)
    return Claim(c.program_text, c.kind, c.formula_text, c.span)


def check_language(scope: Scope, decls, base_dir: Path | None) -> dict:
    """The CCG/recognition/automata/grammar/claim fields of the Domain, reporting into `scope`."""
    categories = tuple(scope.categories)
    raisable: tuple[str, ...] | None = None
    for d in decls:
        if isinstance(d, ast.NamesNode) and d.kind == "raisable":
            for n in d.names:
                if n.name not in scope.categories:
                    scope.report("E112", f"undeclared atomic category '{n.name}'", n.span,
                                 *scope.hint(n.name, scope.categories))
            raisable = (raisable or ()) + tuple(n.name for n in d.names)
    grammars = tuple(_grammar(scope, d) for d in decls if isinstance(d, ast.GrammarNode))
    claims = tuple(_claim(scope, d) for d in decls if isinstance(d, ast.ClaimNode))
    out = dict(categories=categories, lexicon=_lexicon(scope, decls), recognition=_recognition(scope, decls),
               affordances=_affordances(scope, decls), automata=_automata(scope, decls, base_dir),
               grammars=grammars, claims=claims)
    if raisable is not None:
        out["raisable"] = raisable
    return out
