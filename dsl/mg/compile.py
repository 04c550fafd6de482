"""Compiling a Motion Grammar for the online parser: the LL(1) table and closures for every expression.

`compile_grammar(grammar, registry)` builds, once and before anything moves:

* the context-free skeleton (`dsl.cfg.cfg_from_grammar`) and its LL(1) table (`dsl.cfg.ll1_table`); a
  grammar that is not LL(1) is rejected with one located diagnostic per conflict (E520) — the online parser
  reads one token of look-ahead from the sensors and must never have to guess;
* for every production, its right-hand side as runtime items: nonterminals with compiled argument
  expressions, bare terminals, guards with compiled predicates, semantic actions with compiled assignments
  and calls;
* a check that every function and action the grammar names is bound in the registry (E521) and that every
  nonterminal use has the arity of its head (E522).

The registry is a plain ``dict`` name → callable handed in by the application (`mgc.bindings`); nothing is
looked up by Python name and nothing from the `.mg` file is executed.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping

from dsl.cfg import END, Cfg, cfg_from_grammar, expr_text, guard_terminal, ll1_table
from dsl.core import Diagnostic, MgError, error
from dsl.core import Assign, Call, GrammarDecl, Guard, NonterminalRef, Production, SemanticAction, Terminal
from dsl.mg.expr import Evaluator, compile_expr, unbound

E_NOT_LL1 = "E520"
"""A Motion Grammar whose LL(1) table has a conflict: the online parser cannot choose a production."""
E_UNBOUND = "E521"
"""A function or action the grammar names is not in the application's registry."""
E_ARITY = "E522"
"""A nonterminal used with a different number of arguments than its head declares, or never defined."""

NT, TERM, GUARD, ACTION = 0, 1, 2, 3
"""Kinds of runtime items (first field of every item tuple)."""


@dataclass(frozen=True, eq=False)
class CompiledAction:
    """A semantic rule ``{…}``: `assigns` are (target, closure) re-evaluated every tick while the rule is in
    force (Fig. 12); `calls` are (name, argument closures, function) run once when the action is reached."""

    assigns: tuple[tuple[str, Evaluator], ...]
    calls: tuple[tuple[str, tuple[Evaluator, ...], Callable[..., Any]], ...]
    text: str


@dataclass(frozen=True, eq=False)
class CompiledProduction:
    index: int
    lhs: str
    params: tuple[str, ...]
    items: tuple[tuple, ...]
    text: str
    rule: str
    source: Production


@dataclass(frozen=True, eq=False)
class CompiledGrammar:
    """A Motion Grammar ready to run: `table[(A, a)]` → production index, `rows[A]` the look-aheads of A in
    production order, `guards[terminal]` the compiled predicate of each guard terminal."""

    grammar: GrammarDecl
    cfg: Cfg
    table: Mapping[tuple[str, str], int]
    rows: Mapping[str, tuple[tuple[str, int], ...]]
    productions: tuple[CompiledProduction, ...]
    guards: Mapping[str, Evaluator]
    heads: Mapping[str, tuple[str, ...]]

    @property
    def start(self) -> str:
        return self.grammar.start

    def alternatives(self, nonterminal: str) -> tuple[int, ...]:
        """Indices of the productions the table can predict for `nonterminal`, in production order."""
        return tuple(sorted({p for _, p in self.rows.get(nonterminal, ())}))


def action_text(action: SemanticAction) -> str:
    parts = []
    for item in action.items:
        if isinstance(item, Assign):
            parts.append(f"{item.target} = {expr_text(item.value)}")
        else:
            parts.append(expr_text(item))
    return "; ".join(parts)


def _symbol_text(item) -> str:
    if isinstance(item, NonterminalRef):
        args = f"({', '.join(expr_text(a) for a in item.args)})" if item.args else ""
        return f"<{item.name}{args}>"
    if isinstance(item, Terminal):
        return item.name
    if isinstance(item, Guard):
        return guard_terminal(item)
    return "{" + action_text(item) + "}"


def production_text(p: Production) -> str:
    head = f"<{p.lhs}({', '.join(p.params)})>" if p.params else f"<{p.lhs}>"
    body = " ".join(_symbol_text(s) for s in p.rhs) or "ε"
    return f"{head} → {body}"


def _check(grammar: GrammarDecl, registry: Mapping[str, Callable]) -> list[Diagnostic]:
    diags: list[Diagnostic] = []
    heads: dict[str, int] = {}
    for p in grammar.productions:
        heads.setdefault(p.lhs, len(p.params))
    seen_unbound: set[str] = set()

    def need(call: Call) -> None:
        if call.name not in registry and call.name not in seen_unbound:
            seen_unbound.add(call.name)
            diags.append(error(E_UNBOUND, f"grammar {grammar.name}: no function or action {call.name!r} is bound",
                               call.span, "bound names: " + (", ".join(sorted(registry)) or "none")))

    for p in grammar.productions:
        for item in p.rhs:
            if isinstance(item, NonterminalRef):
                if item.name not in heads:
                    diags.append(error(E_ARITY, f"grammar {grammar.name}: nonterminal <{item.name}> has no "
                                                "production", item.span))
                elif len(item.args) != heads[item.name]:
                    diags.append(error(E_ARITY, f"grammar {grammar.name}: <{item.name}> takes "
                                                f"{heads[item.name]} argument(s), given {len(item.args)}",
                                       item.span))
                for a in item.args:
                    for c in unbound(a, registry):
                        need(c)
            elif isinstance(item, Guard):
                for c in unbound(item.expr, registry):
                    need(c)
            elif isinstance(item, SemanticAction):
                for a in item.items:
                    expr = a.value if isinstance(a, Assign) else a
                    for c in unbound(expr, registry):
                        need(c)
    return diags


def _compile_action(action: SemanticAction, registry: Mapping[str, Callable]) -> CompiledAction:
    assigns, calls = [], []
    for item in action.items:
        if isinstance(item, Assign):
            assigns.append((item.target, compile_expr(item.value, registry)))
        else:
            calls.append((item.name, tuple(compile_expr(a, registry) for a in item.args), registry[item.name]))
    return CompiledAction(tuple(assigns), tuple(calls), action_text(action))


def compile_grammar(grammar: GrammarDecl, registry: Mapping[str, Callable[..., Any]]) -> CompiledGrammar:
    """Check and compile `grammar` against `registry`; `MgError` with every problem found (E520–E522)."""
    cfg = cfg_from_grammar(grammar)
    table, conflicts = ll1_table(cfg)
    diags = _check(grammar, registry)
    for c in conflicts:
        later = c.productions[-1]
        alts = " and ".join(f"{p}" for p in c.productions)
        diags.append(error(E_NOT_LL1, f"grammar {grammar.name} is not LL(1): look-ahead {c.terminal} on "
                                      f"<{c.nonterminal}> predicts {alts}", later.span,
                           "the online parser reads one sensor token ahead and cannot choose between them; "
                           "make the alternatives begin with different guards or terminals"))
    if diags:
        raise MgError(diags)
    productions = []
    guards: dict[str, Evaluator] = {}
    for i, p in enumerate(grammar.productions):
        items: list[tuple] = []
        for s in p.rhs:
            if isinstance(s, NonterminalRef):
                items.append((NT, s.name, tuple(compile_expr(a, registry) for a in s.args), _symbol_text(s)))
            elif isinstance(s, Terminal):
                items.append((TERM, s.name, None, s.name))
            elif isinstance(s, Guard):
                term = guard_terminal(s)
                fn = compile_expr(s.expr, registry)
                guards.setdefault(term, fn)
                items.append((GUARD, term, fn, term))
            else:
                action = _compile_action(s, registry)
                items.append((ACTION, action, None, "{" + action.text + "}"))
        rule = "; ".join(it[1].text for it in items if it[0] == ACTION)
        productions.append(CompiledProduction(i, p.lhs, p.params, tuple(items), production_text(p), rule, p))
    order = {t: k for k, t in enumerate(cfg.terminals + (END,))}
    rows: dict[str, list[tuple[str, int]]] = {}
    flat: dict[tuple[str, str], int] = {}
    for (a, t), prod in table.items():
        flat[(a, t)] = prod.index
        rows.setdefault(a, []).append((t, prod.index))
    ordered = {a: tuple(sorted(r, key=lambda e: (e[1], order[e[0]]))) for a, r in rows.items()}
    heads: dict[str, tuple[str, ...]] = {}
    for p in grammar.productions:
        heads.setdefault(p.lhs, p.params)
    return CompiledGrammar(grammar, cfg, flat, ordered, tuple(productions), guards, heads)
