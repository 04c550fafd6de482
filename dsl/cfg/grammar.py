"""Context-free grammars as plain values, and the classic analyses as plain functions over them.

A `Cfg` is (nonterminals, terminals, productions, start). Symbols are strings; a symbol is a nonterminal
exactly when it is in `cfg.nonterminals`. `cfg_from_grammar` reads a Motion Grammar (seed 001, Figs. 12–13):
``<A(args)>`` references become the nonterminal ``A``, terminals stay terminals, a guard ``[expr]`` is the
terminal ``"[expr]"`` (the token the sensors produce when it holds), and semantic actions ``{…}`` are dropped —
they are no symbols of the language. Production ``i`` of the Cfg is production ``i`` of the `GrammarDecl`, so a
runtime can go from an LL(1) table entry back to the semantic rules it must run.

Analyses (each a function): `nullable`, `productive`, `reachable`, `first_sets`, `follow_sets`, `first_of`,
`ll1_table` (with its conflicts naming the clashing productions), `left_recursion` (direct and indirect).
Bounded ambiguity lives in `dsl.cfg.ambiguity`, inclusion in a regular language in `dsl.cfg.regular`.

>>> g = Cfg.build("S", [("S", ("a", "S")), ("S", ())])
>>> sorted(first_sets(g)["S"])
['a', 'ε']
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from functools import cached_property
from typing import Iterable, Mapping

from dsl.core import MgError, Span, error
from dsl.core import BinOp, Call, Expr, GrammarDecl, Guard, Name, NonterminalRef, Num, SemanticAction, Terminal, UnOp

EPSILON = "ε"
"""The empty string in FIRST sets (as in the dragon book); never a terminal of a `Cfg`."""

END = "$"
"""The end-of-input marker in FOLLOW sets and LL(1) tables; never a terminal of a `Cfg`."""

NO_SPAN = Span.unknown()


# ----------------------------------------------------------------------------------------------- values


@dataclass(frozen=True)
class CfgProduction:
    """``lhs → rhs``; `index` is its number in the source grammar (`GrammarDecl.productions[index]`).

    `Cfg.build` and `cfg_from_grammar` number productions by position; `trim` keeps the numbers, so a
    trimmed grammar's productions still point back at their source."""

    lhs: str
    rhs: tuple[str, ...]
    index: int = 0
    span: Span = field(default=NO_SPAN, compare=False)

    def __str__(self) -> str:
        return f"{self.lhs} → {' '.join(self.rhs) if self.rhs else EPSILON}"


@dataclass(frozen=True)
class Cfg:
    """A context-free grammar. Nonterminals and terminals are disjoint; `start` is a nonterminal."""

    nonterminals: tuple[str, ...]
    terminals: tuple[str, ...]
    productions: tuple[CfgProduction, ...]
    start: str
    name: str = ""
    span: Span = field(default=NO_SPAN, compare=False)

    def __post_init__(self) -> None:
        nts, ts = set(self.nonterminals), set(self.terminals)
        if nts & ts:
            raise ValueError(f"Cfg: symbols both terminal and nonterminal: {sorted(nts & ts)}")
        if self.start not in nts:
            raise ValueError(f"Cfg: start symbol {self.start!r} is not a nonterminal")
        if EPSILON in ts or END in ts:
            raise ValueError(f"Cfg: {EPSILON!r} and {END!r} are reserved")
        for p in self.productions:
            if p.lhs not in nts or any(s not in nts and s not in ts for s in p.rhs):
                raise ValueError(f"Cfg: production {p} uses an undeclared symbol")

    @staticmethod
    def build(start: str, productions: Iterable[tuple[str, Iterable[str]]], name: str = "") -> "Cfg":
        """A grammar from ``(lhs, rhs)`` pairs: nonterminals are the left-hand sides, every other symbol is a
        terminal; symbols keep the order of first appearance."""
        pairs = [(lhs, tuple(rhs)) for lhs, rhs in productions]
        nts = _ordered([start] + [lhs for lhs, _ in pairs])
        nt_set = set(nts)
        ts = _ordered(s for _, rhs in pairs for s in rhs if s not in nt_set)
        prods = tuple(CfgProduction(lhs, rhs, i) for i, (lhs, rhs) in enumerate(pairs))
        return Cfg(tuple(nts), tuple(ts), prods, start, name)

    def is_nonterminal(self, symbol: str) -> bool:
        return symbol in self._nt_set

    @cached_property
    def _nt_set(self) -> frozenset[str]:
        return frozenset(self.nonterminals)

    def productions_of(self, nonterminal: str) -> tuple[CfgProduction, ...]:
        return tuple(p for p in self.productions if p.lhs == nonterminal)

    def to_json(self) -> dict:
        return {
            "name": self.name,
            "start": self.start,
            "nonterminals": list(self.nonterminals),
            "terminals": list(self.terminals),
            "productions": [{"index": p.index, "lhs": p.lhs, "rhs": list(p.rhs)} for p in self.productions],
        }


def _ordered(items: Iterable[str]) -> list[str]:
    seen: dict[str, None] = {}
    for item in items:
        seen.setdefault(item, None)
    return list(seen)


# ----------------------------------------------------------------------------------------------- from a Motion Grammar

_PRECEDENCE = {"or": 1, "and": 2, "not": 3, "<": 4, "<=": 4, ">": 4, ">=": 4, "==": 4, "!=": 4,
               "+": 5, "-": 5, "*": 6, "/": 6, "neg": 7, "^": 8}


def expr_text(expr: Expr) -> str:
    """The canonical text of an expression, with only the parentheses that precedence needs:
    ``|x - x_r| < eps``, ``not placed(o_i)``, ``x_0 + 0.5 * a_m * t ^ 2``."""
    return _expr(expr, 0)


def _expr(e: Expr, outer: int) -> str:
    if isinstance(e, Num):
        v = e.value
        text = str(int(v)) if float(v).is_integer() and abs(v) < 1e15 else repr(float(v))
        return text
    if isinstance(e, Name):
        return e.name
    if isinstance(e, Call):
        return f"{e.name}({', '.join(_expr(a, 0) for a in e.args)})"
    if isinstance(e, UnOp):
        if e.op == "norm":
            return f"|{_expr(e.operand, 0)}|"
        prec = _PRECEDENCE["not" if e.op == "not" else "neg"]
        inner = _expr(e.operand, prec)
        text = f"not {inner}" if e.op == "not" else f"{e.op}{inner}"
        return f"({text})" if prec < outer else text
    if isinstance(e, BinOp):
        prec = _PRECEDENCE.get(e.op, 4)
        right_assoc = e.op == "^"
        left = _expr(e.left, prec + 1 if right_assoc else prec)
        right = _expr(e.right, prec if right_assoc else prec + 1)
        text = f"{left} {e.op} {right}"
        return f"({text})" if prec < outer else text
    raise TypeError(f"expr_text: not an expression: {e!r}")


def guard_terminal(guard: Guard) -> str:
    """The terminal a guard stands for: its printed expression in brackets, ``[t >= t0]``."""
    return f"[{expr_text(guard.expr)}]"


def guards(grammar: GrammarDecl) -> dict[str, Guard]:
    """Each guard terminal of the grammar (``"[t >= t0]"``) → the `Guard` it stands for, so that a runtime
    holding an LL(1) table row can evaluate the candidate look-aheads against the sensors."""
    return {guard_terminal(item): item for p in grammar.productions for item in p.rhs if isinstance(item, Guard)}


def cfg_from_grammar(grammar: GrammarDecl) -> Cfg:
    """The context-free skeleton of a Motion Grammar (see the module docstring for the mapping).

    A nonterminal referenced but never defined stays a nonterminal (without productions, so unproductive).
    A bare terminal spelled like a nonterminal of the same grammar is renamed ``"name"`` (quoted) so that the two
    stay distinct. Raises `MgError` for an empty grammar.
    """
    if not grammar.productions:
        raise MgError([error("E523", f"grammar {grammar.name!r} has no productions", grammar.span)])
    nts = _ordered([p.lhs for p in grammar.productions]
                   + [s.name for p in grammar.productions for s in p.rhs if isinstance(s, NonterminalRef)])
    nt_set = set(nts)
    terminals: list[str] = []
    prods: list[CfgProduction] = []
    for i, p in enumerate(grammar.productions):
        rhs: list[str] = []
        for item in p.rhs:
            if isinstance(item, NonterminalRef):
                rhs.append(item.name)
            elif isinstance(item, Terminal):
                name = f'"{item.name}"' if item.name in nt_set else item.name
                rhs.append(name)
                terminals.append(name)
            elif isinstance(item, Guard):
                name = guard_terminal(item)
                rhs.append(name)
                terminals.append(name)
            elif isinstance(item, SemanticAction):
                continue
            else:  # pragma: no cover - the IR admits nothing else
                raise TypeError(f"cfg_from_grammar: unknown symbol {item!r}")
        prods.append(CfgProduction(p.lhs, tuple(rhs), i, p.span))
    for t in terminals:
        if t in (EPSILON, END):
            raise MgError([error("E524", f"terminal {t!r} is reserved in grammar {grammar.name!r}",
                                 grammar.span)])
    return Cfg(tuple(nts), tuple(_ordered(terminals)), tuple(prods), grammar.start, grammar.name, grammar.span)


# ----------------------------------------------------------------------------------------------- basic sets


def nullable(cfg: Cfg) -> frozenset[str]:
    """Nonterminals that derive the empty string."""
    out: set[str] = set()
    changed = True
    while changed:
        changed = False
        for p in cfg.productions:
            if p.lhs not in out and all(s in out for s in p.rhs):
                out.add(p.lhs)
                changed = True
    return frozenset(out)


def productive(cfg: Cfg) -> frozenset[str]:
    """Nonterminals that derive at least one string of terminals."""
    out: set[str] = set()
    changed = True
    while changed:
        changed = False
        for p in cfg.productions:
            if p.lhs not in out and all(s in out or not cfg.is_nonterminal(s) for s in p.rhs):
                out.add(p.lhs)
                changed = True
    return frozenset(out)


def reachable(cfg: Cfg) -> frozenset[str]:
    """Nonterminals that occur in some sentential form derived from the start symbol."""
    seen = {cfg.start}
    queue = deque([cfg.start])
    by_lhs = _by_lhs(cfg)
    while queue:
        a = queue.popleft()
        for p in by_lhs.get(a, ()):
            for s in p.rhs:
                if cfg.is_nonterminal(s) and s not in seen:
                    seen.add(s)
                    queue.append(s)
    return frozenset(seen)


def undefined(cfg: Cfg) -> tuple[str, ...]:
    """Nonterminals that are referenced but have no production at all."""
    defined = {p.lhs for p in cfg.productions}
    return tuple(n for n in cfg.nonterminals if n not in defined)


def trim(cfg: Cfg) -> Cfg:
    """The grammar restricted to useful nonterminals (productive, then reachable); same language.

    If the start symbol is unproductive the language is empty and the result has no productions.
    """
    prod = productive(cfg)
    keep = [p for p in cfg.productions if p.lhs in prod and all(s in prod or not cfg.is_nonterminal(s)
                                                                  for s in p.rhs)]
    step = Cfg(cfg.nonterminals, cfg.terminals, tuple(keep), cfg.start, cfg.name, cfg.span)
    reach = reachable(step)
    kept = [p for p in keep if p.lhs in reach]
    nts = tuple(n for n in cfg.nonterminals if n in reach and (n in prod or n == cfg.start))
    ts = tuple(t for t in cfg.terminals if any(t in p.rhs for p in kept))
    return Cfg(nts, ts, tuple(kept), cfg.start, cfg.name, cfg.span)


def _by_lhs(cfg: Cfg) -> dict[str, list[CfgProduction]]:
    out: dict[str, list[CfgProduction]] = {}
    for p in cfg.productions:
        out.setdefault(p.lhs, []).append(p)
    return out


# ----------------------------------------------------------------------------------------------- FIRST / FOLLOW


def first_sets(cfg: Cfg) -> dict[str, frozenset[str]]:
    """FIRST(X) for every symbol X (terminals map to themselves); `EPSILON` ∈ FIRST(A) iff A is nullable.

    Solved as set-inclusion constraints FIRST(A) ⊇ FIRST(B) (B after a nullable prefix of one of A's
    productions) over the strongly connected components of their graph, so the cost is linear in the grammar
    plus the size of the sets — not one pass per level of nesting, as the textbook fixpoint iteration.
    """
    null = nullable(cfg)
    base: dict[str, set[str]] = {n: set() for n in cfg.nonterminals}
    edges: dict[str, set[str]] = {n: set() for n in cfg.nonterminals}
    for p in cfg.productions:
        for s in p.rhs:
            if not cfg.is_nonterminal(s):
                base[p.lhs].add(s)
                break
            edges[p.lhs].add(s)
            if s not in null:
                break
    solved = _propagate(cfg.nonterminals, base, edges)
    first: dict[str, frozenset[str]] = {t: frozenset({t}) for t in cfg.terminals}
    for n in cfg.nonterminals:
        first[n] = solved[n] | ({EPSILON} if n in null else frozenset())
    return first


def _propagate(nodes: Iterable[str], base: Mapping[str, set[str]],
               edges: Mapping[str, set[str]]) -> dict[str, frozenset[str]]:
    """The least sets with S(a) ⊇ base(a) and S(a) ⊇ S(b) for every edge a → b (one pass over the SCCs)."""
    import networkx as nx

    graph = nx.DiGraph()
    graph.add_nodes_from(nodes)
    graph.add_edges_from((a, b) for a, bs in edges.items() for b in bs)
    dag = nx.condensation(graph)
    members = nx.get_node_attributes(dag, "members")
    value: dict[int, frozenset[str]] = {}
    for c in reversed(list(nx.topological_sort(dag))):
        acc: set[str] = set()
        for n in members[c]:
            acc |= base[n]
        for d in dag.successors(c):
            acc |= value[d]
        value[c] = frozenset(acc)
    mapping = dag.graph["mapping"]
    return {n: value[mapping[n]] for n in graph.nodes}


def _first_seq(first: Mapping[str, set[str] | frozenset[str]], seq: Iterable[str]) -> set[str]:
    out: set[str] = set()
    for s in seq:
        fs = first[s]
        out |= fs - {EPSILON}
        if EPSILON not in fs:
            return out
    out.add(EPSILON)
    return out


def first_of(first: Mapping[str, frozenset[str]], seq: Iterable[str]) -> frozenset[str]:
    """FIRST of a string of symbols, given `first_sets`; contains `EPSILON` iff every symbol is nullable."""
    return frozenset(_first_seq(first, seq))


def follow_sets(cfg: Cfg, first: Mapping[str, frozenset[str]] | None = None) -> dict[str, frozenset[str]]:
    """FOLLOW(A) for every nonterminal; `END` ∈ FOLLOW(start). Solved like `first_sets`: FOLLOW(B) ⊇
    FIRST(β) − {ε} for ``A → α B β``, and FOLLOW(B) ⊇ FOLLOW(A) when β is nullable."""
    first = first if first is not None else first_sets(cfg)
    base: dict[str, set[str]] = {n: set() for n in cfg.nonterminals}
    edges: dict[str, set[str]] = {n: set() for n in cfg.nonterminals}
    base[cfg.start].add(END)
    for p in cfg.productions:
        rest: set[str] = {EPSILON}  # FIRST of the suffix after position i, built right to left
        for s in reversed(p.rhs):
            if cfg.is_nonterminal(s):
                base[s] |= rest - {EPSILON}
                if EPSILON in rest:
                    edges[s].add(p.lhs)
            fs = first[s]
            rest = (set(fs) - {EPSILON}) | (rest if EPSILON in fs else set())
    return _propagate(cfg.nonterminals, base, edges)


def first_follow(cfg: Cfg) -> tuple[dict[str, frozenset[str]], dict[str, frozenset[str]]]:
    """``(FIRST, FOLLOW)`` — the pair an LL(1) parser generator needs."""
    first = first_sets(cfg)
    return first, follow_sets(cfg, first)


# ----------------------------------------------------------------------------------------------- LL(1)


@dataclass(frozen=True)
class Ll1Conflict:
    """Two or more productions of `nonterminal` both predicted by the look-ahead `terminal`."""

    nonterminal: str
    terminal: str
    productions: tuple[CfgProduction, ...]

    def __str__(self) -> str:
        alts = " | ".join(str(p) for p in self.productions)
        return f"LL(1) conflict at ({self.nonterminal}, {self.terminal}): {alts}"

    def to_json(self) -> dict:
        return {"nonterminal": self.nonterminal, "terminal": self.terminal,
                "productions": [{"index": p.index, "text": str(p)} for p in self.productions]}


Ll1Table = dict[tuple[str, str], CfgProduction]


def ll1_table(cfg: Cfg) -> tuple[Ll1Table, tuple[Ll1Conflict, ...]]:
    """The predictive parsing table M[A, a] and its conflicts (dragon book, Algorithm 4.31).

    ``table[(A, a)]`` is the production to expand A with when the look-ahead is `a` (a terminal or `END`).
    Where several productions clash, the table keeps the earliest one (so the dangling *else* binds to the
    nearest *then*) and the conflict lists all of them, in production order. The grammar is LL(1) iff
    `conflicts` is empty.
    """
    first, follow = first_follow(cfg)
    order = {t: i for i, t in enumerate(cfg.terminals + (END,))}
    rows: dict[str, dict[str, list[CfgProduction]]] = {n: {} for n in cfg.nonterminals}
    for p in cfg.productions:
        fs = first_of(first, p.rhs)
        look = fs - {EPSILON}
        if EPSILON in fs:
            look = look | follow[p.lhs]
        row = rows[p.lhs]
        for a in look:
            row.setdefault(a, []).append(p)
    table: Ll1Table = {}
    conflicts: list[Ll1Conflict] = []
    for n in cfg.nonterminals:
        row = rows[n]
        for a in sorted(row, key=order.__getitem__):
            prods = row[a]
            table[(n, a)] = prods[0]
            if len(prods) > 1:
                conflicts.append(Ll1Conflict(n, a, tuple(prods)))
    return table, tuple(conflicts)


# ----------------------------------------------------------------------------------------------- left recursion


@dataclass(frozen=True)
class LeftRecursion:
    """A cycle ``A ⇒ B… ⇒ … ⇒ A…`` through leftmost (after nullable symbols) positions.

    `cycle` lists the nonterminals starting and ending at the same one; `productions` the productions used,
    one per step. `direct` is True for a single step ``A → A α`` (up to a nullable prefix).
    """

    cycle: tuple[str, ...]
    productions: tuple[CfgProduction, ...]

    @property
    def direct(self) -> bool:
        return len(self.productions) == 1

    def __str__(self) -> str:
        kind = "direct" if self.direct else "indirect"
        steps = "; ".join(str(p) for p in self.productions)
        return f"{kind} left recursion {' ⇒ '.join(self.cycle)} ({steps})"

    def to_json(self) -> dict:
        return {"direct": self.direct, "cycle": list(self.cycle),
                "productions": [{"index": p.index, "text": str(p)} for p in self.productions]}


def left_corner_edges(cfg: Cfg, null: frozenset[str] | None = None) -> dict[str, list[tuple[str, CfgProduction]]]:
    """A → B whenever ``A → α B β`` with α nullable: the graph whose cycles are left recursion."""
    null = nullable(cfg) if null is None else null
    edges: dict[str, list[tuple[str, CfgProduction]]] = {n: [] for n in cfg.nonterminals}
    for p in cfg.productions:
        for s in p.rhs:
            if not cfg.is_nonterminal(s):
                break
            edges[p.lhs].append((s, p))
            if s not in null:
                break
    return edges


def left_recursion(cfg: Cfg) -> tuple[LeftRecursion, ...]:
    """Every left-recursive nonterminal's shortest cycle, each cycle reported once (rotations merged).

    Direct recursion ``E → E + T`` gives a one-step cycle; indirect ``A → B a``, ``B → A b`` a two-step one.
    """
    edges = left_corner_edges(cfg)
    out: list[LeftRecursion] = []
    seen: set[frozenset[tuple[str, int]]] = set()
    for a in cfg.nonterminals:
        path = _shortest_cycle(edges, a)
        if path is None:
            continue
        key = frozenset((p.lhs, p.index) for p in path)
        if key in seen:
            continue
        seen.add(key)
        cycle = tuple(p.lhs for p in path) + (a,)
        out.append(LeftRecursion(cycle, tuple(path)))
    return tuple(out)


def _shortest_cycle(edges: Mapping[str, list[tuple[str, CfgProduction]]], a: str) -> list[CfgProduction] | None:
    parent: dict[str, tuple[str, CfgProduction]] = {}
    queue = deque()
    for b, p in edges[a]:
        if b == a:
            return [p]
        if b not in parent:
            parent[b] = (a, p)
            queue.append(b)
    while queue:
        n = queue.popleft()
        for b, p in edges[n]:
            if b == a:
                steps = [p]
                cur = n
                while cur != a:
                    prev, q = parent[cur]
                    steps.append(q)
                    cur = prev
                return list(reversed(steps))
            if b not in parent and b != a:
                parent[b] = (n, p)
                queue.append(b)
    return None


def cyclic_nonterminals(cfg: Cfg) -> frozenset[str]:
    """Nonterminals A with ``A ⇒+ A`` (a unit cycle up to nullable symbols): infinitely many parse trees."""
    null = nullable(cfg)
    edges: dict[str, set[str]] = {n: set() for n in cfg.nonterminals}
    for p in cfg.productions:
        if all(cfg.is_nonterminal(s) for s in p.rhs):
            for i, s in enumerate(p.rhs):
                if all(o in null for j, o in enumerate(p.rhs) if j != i):
                    edges[p.lhs].add(s)
    out: set[str] = set()
    for a in cfg.nonterminals:
        stack, seen = list(edges[a]), set()
        while stack:
            n = stack.pop()
            if n == a:
                out.add(a)
                break
            if n in seen:
                continue
            seen.add(n)
            stack.extend(edges[n])
    return frozenset(out)


# ----------------------------------------------------------------------------------------------- shortest words


def shortest_words(cfg: Cfg) -> dict[str, tuple[str, ...]]:
    """A shortest terminal string for every productive nonterminal (Knuth's generalization of Dijkstra).

    Ties go to the earlier production. Unproductive nonterminals are absent from the result.
    """
    import heapq

    prods = cfg.productions
    remaining = [sum(1 for s in p.rhs if cfg.is_nonterminal(s)) for p in prods]
    watchers: dict[str, list[int]] = {}
    for k, p in enumerate(prods):
        for s in p.rhs:
            if cfg.is_nonterminal(s):
                watchers.setdefault(s, []).append(k)
    length: dict[str, int] = {}
    chosen: dict[str, CfgProduction] = {}
    heap: list[tuple[int, int, str]] = []
    order: list[str] = []

    def cost(p: CfgProduction) -> int:
        return sum(length[s] if cfg.is_nonterminal(s) else 1 for s in p.rhs)

    for k, p in enumerate(prods):
        if remaining[k] == 0:
            heapq.heappush(heap, (cost(p), k, p.lhs))
    while heap:
        n, index, lhs = heapq.heappop(heap)
        if lhs in length:
            continue
        length[lhs] = n
        order.append(lhs)
        chosen[lhs] = prods[index]
        for k in watchers.get(lhs, ()):
            remaining[k] -= 1
            if remaining[k] == 0 and prods[k].lhs not in length:
                heapq.heappush(heap, (cost(prods[k]), k, prods[k].lhs))
    words: dict[str, tuple[str, ...]] = {}

    def word(a: str) -> tuple[str, ...]:
        if a not in words:
            words[a] = tuple(t for s in chosen[a].rhs for t in (word(s) if cfg.is_nonterminal(s) else (s,)))
        return words[a]

    for a in order:  # finalization order: every dependency is already computed
        word(a)
    return words
