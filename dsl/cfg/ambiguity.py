"""Bounded ambiguity of a context-free grammar: two parse trees for one string of length ≤ n.

Ambiguity is undecidable in general, so the search is bounded by the string length. It builds, length by
length, every string each useful nonterminal derives together with up to two of its parse trees (a dynamic
program over lengths; within one length, nonterminals are visited so that ``A → B`` with nullable context
sees B's entries first). The first length at which the start symbol has a string with two trees gives the
shortest ambiguous sentence. A *cyclic* grammar (``A ⇒+ A``) has infinitely many trees for every sentence
through A; that is reported directly, with such a sentence.

>>> from dsl.cfg import Cfg
>>> g = Cfg.build("E", [("E", ("E", "+", "E")), ("E", ("id",))])
>>> " ".join(find_ambiguity(g, 5).word)
'id + id + id'
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Union

from dsl.cfg.grammar import Cfg, CfgProduction, cyclic_nonterminals, nullable, shortest_words, trim
from dsl.core import LimitExceeded

MAX_AMBIGUITY_ENTRIES = 200_000
"""How many (nonterminal, string) entries the bounded search may hold. The number of strings up to length n
grows exponentially with n for most grammars; past this the search stops with `LimitExceeded` instead of
exhausting memory. Raise it with ``limit=`` (``mgc verify --ambiguity-limit``) or lower the length bound."""


@dataclass(frozen=True)
class ParseTree:
    """A node expanded by `production`; children are subtrees or terminal strings."""

    production: CfgProduction
    children: tuple[Union["ParseTree", str], ...]

    def __str__(self) -> str:
        inner = " ".join(str(c) for c in self.children)
        return f"{self.production.lhs}[{inner}]"

    def to_json(self) -> dict:
        return {"production": self.production.index, "lhs": self.production.lhs,
                "children": [c.to_json() if isinstance(c, ParseTree) else c for c in self.children]}


@dataclass(frozen=True)
class Ambiguity:
    """A sentence with (at least) two parse trees; `cyclic` names the nonterminal of a cycle ``A ⇒+ A``
    when that is the cause (then `trees` is empty: there are infinitely many)."""

    word: tuple[str, ...]
    trees: tuple[ParseTree, ...]
    cyclic: str | None = None

    def __str__(self) -> str:
        text = " ".join(self.word) if self.word else "ε"
        if self.cyclic:
            return f"{text!r} has infinitely many parse trees ({self.cyclic} ⇒+ {self.cyclic})"
        return f"{text!r} has two parse trees: {self.trees[0]} and {self.trees[1]}"


Entry = dict[tuple[str, ...], list]


def find_ambiguity(cfg: Cfg, max_length: int, limit: int = MAX_AMBIGUITY_ENTRIES) -> Ambiguity | None:
    """The shortest sentence of length ≤ `max_length` with two parse trees from the start symbol, or None.

    Only useful (productive and reachable) nonterminals take part. Raises `LimitExceeded` past `limit`
    entries.
    """
    g = trim(cfg)
    if not g.productions:
        return None
    cyclic = cyclic_nonterminals(g)
    if cyclic:
        return _cyclic_witness(g, min(cyclic, key=g.nonterminals.index))
    order = _same_length_order(g)
    by_lhs: dict[str, list[CfgProduction]] = {n: [] for n in g.nonterminals}
    for p in g.productions:
        by_lhs[p.lhs].append(p)
    minimal = {a: len(w) for a, w in shortest_words(g).items()}
    # table[X][l]: string of length l → up to two trees (terminal X: itself)
    table: dict[str, list[Entry]] = {n: [] for n in g.nonterminals}
    for t in g.terminals:
        table[t] = [{}, {(t,): [t]}] + [{} for _ in range(max_length)]
    size = 0
    for length in range(max_length + 1):
        for a in order:
            entry: Entry = {}
            table[a].append(entry)
            for p in by_lhs[a]:
                for word, kids in _expand(g, table, minimal, p.rhs, length).items():
                    trees = entry.setdefault(word, [])
                    for k in kids:
                        if len(trees) >= 2:
                            break
                        trees.append(ParseTree(p, k))
            size += len(entry)
            if size > limit:
                raise LimitExceeded(f"ambiguity search passed {limit} entries at length {length}; raise it "
                                    f"with --ambiguity-limit or lower the bound")
        hits = sorted(w for w, trees in table[g.start][length].items() if len(trees) >= 2)
        if hits:
            trees = table[g.start][length][hits[0]]
            return Ambiguity(hits[0], (trees[0], trees[1]))
    return None


def _expand(g: Cfg, table: dict[str, list[Entry]], minimal: dict[str, int], rhs: tuple[str, ...],
            length: int) -> dict[tuple[str, ...], list[tuple]]:
    """Strings of exactly `length` derived by the symbol string `rhs`, with up to two child tuples each."""
    need = [0] * (len(rhs) + 1)  # the least length the suffix rhs[i:] can derive
    for i in range(len(rhs) - 1, -1, -1):
        need[i] = need[i + 1] + (minimal[rhs[i]] if g.is_nonterminal(rhs[i]) else 1)
    partial: dict[tuple[str, ...], list[tuple]] = {(): [()]}
    for i, s in enumerate(rhs):
        nxt: dict[tuple[str, ...], list[tuple]] = {}
        entries = table[s]
        for word, kids in partial.items():
            room = length - len(word) - need[i + 1]
            for sub in range(min(room, len(entries) - 1) + 1):
                for w, subtrees in entries[sub].items():
                    out = nxt.setdefault(word + w, [])
                    if len(out) >= 2:
                        continue
                    for k in kids:
                        for t in subtrees:
                            if len(out) < 2:
                                out.append(k + (t,))
        partial = nxt
    return {w: k for w, k in partial.items() if len(w) == length}


def _same_length_order(g: Cfg) -> list[str]:
    """Nonterminals so that B comes before A whenever ``A → α B β`` with α, β nullable (a DAG: not cyclic)."""
    null = nullable(g)
    deps: dict[str, set[str]] = {n: set() for n in g.nonterminals}
    for p in g.productions:
        for i, s in enumerate(p.rhs):
            if g.is_nonterminal(s) and all(o in null for j, o in enumerate(p.rhs) if j != i):
                deps[p.lhs].add(s)
    order: list[str] = []
    done: set[str] = set()

    def visit(n: str) -> None:
        stack = [(n, iter(sorted(deps[n])))]
        done.add(n)
        while stack:
            node, it = stack[-1]
            child = next(it, None)
            if child is None:
                stack.pop()
                order.append(node)
            elif child not in done:
                done.add(child)
                stack.append((child, iter(sorted(deps[child]))))

    for n in g.nonterminals:
        if n not in done:
            visit(n)
    return order


def _cyclic_witness(g: Cfg, a: str) -> Ambiguity:
    """A shortest sentence whose derivation passes through the cyclic nonterminal `a`."""
    import heapq

    words = shortest_words(g)

    def w(seq: tuple[str, ...]) -> tuple[str, ...]:
        return tuple(t for s in seq for t in (words[s] if g.is_nonterminal(s) else (s,)))

    best: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {g.start: ((), ())}
    heap = [(0, g.start)]
    done: set[str] = set()
    while heap:
        _, n = heapq.heappop(heap)
        if n in done:
            continue
        done.add(n)
        left, right = best[n]
        for p in g.productions:
            if p.lhs != n:
                continue
            for i, s in enumerate(p.rhs):
                if g.is_nonterminal(s) and s not in done:
                    ctx = (left + w(p.rhs[:i]), w(p.rhs[i + 1:]) + right)
                    cost = len(ctx[0]) + len(ctx[1])
                    if s not in best or cost < len(best[s][0]) + len(best[s][1]):
                        best[s] = ctx
                        heapq.heappush(heap, (cost, s))
    left, right = best[a]
    return Ambiguity(left + words[a] + right, (), cyclic=a)
