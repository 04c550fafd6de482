"""A CKY chart for CCG with Eisner (1996) normal-form constraints and packing by logical form.

Each chart entry is one (span, category, normalized logical form): however many derivations build the same
category with the same meaning over the same words, the entry exists once and is combined once, so spurious
ambiguity never multiplies work. Entries remember *how* they were built (their backpointers, with the kind of
the last rule) so that

- the normal form of Eisner (1996) is enforced: the result of forward composition is never the primary
  functor of a forward application or composition, the result of a backward (harmonic or crossed) composition
  never that of a backward one; and (Hockenmaier & Bisk) a forward-raised category is never the primary
  functor of forward application, a backward-raised one never that of backward application; and
  type-raised categories never take part in backward crossed composition (raising followed by crossing
  permutes arguments: it would reorder the conjuncts of "A and B and C", or feed a verb its arguments in
  the wrong order);
- one derivation per logical form can be read back (`Forest.derivation`), or all of them (`derivations`).

`build_chart` also skips composition and raising when no word of the input takes a functor argument, as
none of their results could then be part of a complete parse (its docstring gives the argument).

Complete parses are the entries over the whole command whose category is the start category (``S``); their
logical forms are the command's *distinct readings*.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterator, Mapping, Sequence

from dsl.core import Atomic, Category, SetFunctor
from dsl.core import LimitExceeded
from dsl.core import Term, size_exceeds

from dsl.ccg.rules import BINARY_RULES, BACKWARD, FORWARD, RaiseTargets, Sign, backward_raise, forward_raise

MAX_CHART_ITEMS = 50_000
"""Most chart entries (span, category, logical form) one parse may build before it stops.

With packing the chart grows polynomially in the command's length for the lexicons we ship (a 42-word
coordination needs 144 entries, 796 with composition and raising kept on; docs/benchmarks.md), but a lexicon with many genuinely ambiguous entries can make the
number of distinct logical forms per span exponential. ``mgc parse --max-chart-items N`` raises the limit.
"""

MAX_LF_SIZE = 5_000
"""Most nodes of one chart entry's logical form.

A lexicon term that uses its argument twice (``\\x. f(x, x)``) doubles the size of what it is composed with,
so a few dozen words can ask for a logical form of billions of nodes; β-normalization alone would not stop
that (its step limit counts reductions, not size). Operator commands need a few hundred nodes.
``mgc parse --max-lf-size N`` raises the limit.
"""

MAX_DERIVATIONS = 1_000
"""Most derivations listed by ``--all-derivations`` (their number can grow like the Catalan numbers).

``mgc parse --max-derivations N`` raises it; the count itself is always exact (computed on the packed chart).
"""

_PRIMARY = {
    # rule: (index of the primary functor among (left, right), kinds the primary must not have been built
    # by, kinds the secondary must not have been built by)
    ">": (0, frozenset({"fc", "ft"}), frozenset()),
    ">B": (0, frozenset({"fc"}), frozenset()),
    "<": (1, frozenset({"bc", "bt"}), frozenset()),
    "<B": (1, frozenset({"bc"}), frozenset()),
    "<Bx": (1, frozenset({"bc", "bt"}), frozenset({"ft"})),
}
_KIND = {">": "app", "<": "app", ">B": "fc", "<B": "bc", "<Bx": "bc", ">T": "ft", "<T": "bt", "lex": "lex"}
_NOTHING: frozenset[str] = frozenset()


@dataclass(frozen=True)
class Derivation:
    """One derivation tree: `rule` is ``lex`` for a word, else the combinator that built this node."""

    rule: str
    category: Category
    lf: Term
    start: int
    end: int
    children: tuple["Derivation", ...] = ()


@dataclass(eq=False)
class _Back:
    rule: str
    kind: str
    children: tuple["Entry", ...]
    forbids: tuple[frozenset[str], ...]


@dataclass(eq=False)
class Entry:
    """A packed chart entry; `backs` are the ways it was built (filled only while its span is processed)."""

    start: int
    end: int
    sign: Sign
    backs: list[_Back] = field(default_factory=list)
    kinds: frozenset[str] = frozenset()
    looks: str = ""

    def seal(self) -> None:
        """Record the kinds of rule that built this entry, once its span is complete."""
        self.kinds = frozenset(b.kind for b in self.backs)
        c = self.sign.category
        self.looks = c.direction if not isinstance(c, Atomic) else ""

    def usable(self, forbidden: frozenset[str]) -> bool:
        return not self.kinds <= forbidden if self.kinds else any(b.kind not in forbidden for b in self.backs)


@dataclass(frozen=True)
class Forest:
    """The packed chart of one command: ``cells[(i, j)]`` maps each sign over tokens i..j-1 to its entry."""

    length: int
    cells: Mapping[tuple[int, int], Mapping[Sign, Entry]] = field(hash=False, compare=False)
    items: int = 0

    def complete(self, start: str = "S") -> list[Entry]:
        """Entries over the whole input whose category is the atomic `start` (any features)."""
        cell = self.cells.get((0, self.length), {})
        return [e for e in cell.values() if isinstance(e.sign.category, Atomic) and e.sign.category.name == start]

    def derivation(self, entry: Entry, forbidden: frozenset[str] = _NOTHING) -> Derivation:
        """One normal-form derivation of `entry` (the first found)."""
        memo: dict[tuple[int, frozenset[str]], Derivation] = {}
        return _first(entry, forbidden, memo)

    def count(self, entry: Entry, forbidden: frozenset[str] = _NOTHING) -> int:
        """The exact number of normal-form derivations of `entry`, by dynamic programming on the forest."""
        memo: dict[tuple[int, frozenset[str]], int] = {}
        return _count(entry, forbidden, memo)

    def derivations(self, entry: Entry, limit: int = MAX_DERIVATIONS) -> list[Derivation]:
        """Every normal-form derivation of `entry`; LimitExceeded when there are more than `limit`."""
        total = self.count(entry)
        if total > limit:
            raise too_many_derivations(total, limit)
        return list(_all(entry, _NOTHING))


def too_many_derivations(total: int, limit: int) -> LimitExceeded:
    """The E612 error for a listing of `total` derivations past `limit`."""
    return LimitExceeded(f"{total} derivations exceed the listing limit of {limit} (MAX_DERIVATIONS); "
                         f"pass --max-derivations {total} to list them all", code="E612")


def _first(entry: Entry, forbidden: frozenset[str], memo: dict) -> Derivation:
    key = (id(entry), forbidden)
    if key not in memo:
        back = next(b for b in entry.backs if b.kind not in forbidden)
        children = tuple(_first(c, f, memo) for c, f in zip(back.children, back.forbids))
        memo[key] = Derivation(back.rule, entry.sign.category, entry.sign.lf, entry.start, entry.end, children)
    return memo[key]


def _count(entry: Entry, forbidden: frozenset[str], memo: dict) -> int:
    key = (id(entry), forbidden)
    if key not in memo:
        total = 0
        for back in entry.backs:
            if back.kind in forbidden:
                continue
            product = 1
            for child, f in zip(back.children, back.forbids):
                product *= _count(child, f, memo)
            total += product
        memo[key] = total
    return memo[key]


def _all(entry: Entry, forbidden: frozenset[str]) -> Iterator[Derivation]:
    for back in entry.backs:
        if back.kind in forbidden:
            continue
        for children in _product([(c, f) for c, f in zip(back.children, back.forbids)]):
            yield Derivation(back.rule, entry.sign.category, entry.sign.lf, entry.start, entry.end, children)


def _product(parts: list[tuple[Entry, frozenset[str]]]) -> Iterator[tuple[Derivation, ...]]:
    if not parts:
        yield ()
        return
    (entry, forbidden), rest = parts[0], parts[1:]
    for head in _all(entry, forbidden):
        for tail in _product(rest):
            yield (head,) + tail


def takes_functor_argument(c: Category) -> bool:
    """True when some argument on `c`'s result chain is itself a functor (``(N\\N)/(S/NP)``)."""
    while not isinstance(c, Atomic):
        members = c.arguments if isinstance(c, SetFunctor) else (c.argument,)
        if any(not isinstance(m, Atomic) for m in members):
            return True
        c = c.result
    return False


def build_chart(lexical: Sequence[Sequence[Sign]], targets: RaiseTargets,
                max_items: int = MAX_CHART_ITEMS, rules: Sequence[str] = tuple(BINARY_RULES),
                prune: bool = True, max_lf_size: int = MAX_LF_SIZE) -> Forest:
    """Fill the chart for tokens whose lexical signs are `lexical[i]`; LimitExceeded past `max_items`.

    `rules` names the binary combinators to use (all by default); pass empty `targets` to disable raising.
    LimitExceeded past `max_items` entries (E607) or a logical form of more than `max_lf_size` nodes (E614).

    With `prune`, composition and type raising are skipped when no lexical category of the input takes a
    functor argument, because then none of their results can be part of a complete parse of an atomic
    category: in normal form a composed category is never the primary functor of anything but the
    secondary of a composition (it is a functor whose slash points the wrong way, or its kind is
    forbidden), so a chain of compositions must end as the argument of an application whose primary
    takes a functor argument; raised categories are never primary in application, so such a primary
    would have to come from the lexicon (arguments of derived categories are arguments of their parts).
    """
    if prune and not any(takes_functor_argument(s.category) for signs in lexical for s in signs):
        rules = tuple(r for r in rules if r in (">", "<"))
        targets = RaiseTargets({}, {})
    active = tuple(r for r in BINARY_RULES if r in rules)
    n = len(lexical)
    cells: dict[tuple[int, int], dict[Sign, Entry]] = {}
    counter = [0]

    def add(i: int, j: int, sign: Sign, back: _Back) -> None:
        if size_exceeds(sign.lf, max_lf_size):
            raise LimitExceeded(f"a logical form over tokens {i + 1}–{j} has more than {max_lf_size} nodes "
                                f"(MAX_LF_SIZE); pass --max-lf-size to raise the limit", code="E614")
        cell = cells.setdefault((i, j), {})
        entry = cell.get(sign)
        if entry is None:
            counter[0] += 1
            if counter[0] > max_items:
                raise LimitExceeded(f"the chart passed {max_items} items (MAX_CHART_ITEMS) over {n} tokens; "
                                    f"pass --max-chart-items to raise the limit", code="E607")
            entry = cell[sign] = Entry(i, j, sign)
        entry.backs.append(back)

    def raise_all(i: int, j: int) -> None:
        for entry in list(cells.get((i, j), {}).values()):
            for target in targets.for_category(entry.sign.category, FORWARD):
                add(i, j, forward_raise(entry.sign, target), _Back(">T", "ft", (entry,), (_NOTHING,)))
            for target in targets.for_category(entry.sign.category, BACKWARD):
                add(i, j, backward_raise(entry.sign, target), _Back("<T", "bt", (entry,), (_NOTHING,)))

    def close(i: int, j: int) -> None:
        raise_all(i, j)
        for entry in cells.get((i, j), {}).values():
            entry.seal()

    for i, signs in enumerate(lexical):
        for sign in signs:
            add(i, i + 1, sign, _Back("lex", "lex", (), ()))
        close(i, i + 1)
    for length in range(2, n + 1):
        for i in range(0, n - length + 1):
            j = i + length
            for k in range(i + 1, j):
                lefts = cells.get((i, k))
                rights = cells.get((k, j))
                if not lefts or not rights:
                    continue
                forward = [e for e in lefts.values() if e.looks == FORWARD]
                backward = [e for e in rights.values() if e.looks == BACKWARD]
                if forward:
                    for left in forward:
                        for right in rights.values():
                            _combine(i, j, left, right, add, active)
                if backward:
                    for left in lefts.values():
                        if left.looks == FORWARD and forward:
                            continue  # already tried above with every right entry
                        for right in backward:
                            _combine(i, j, left, right, add, active)
            close(i, j)
    return Forest(n, cells, counter[0])


def _combine(i: int, j: int, left: Entry, right: Entry, add, rules: tuple[str, ...]) -> None:
    for rule in rules:
        combinator = BINARY_RULES[rule]
        primary, forbidden, secondary_forbidden = _PRIMARY[rule]
        pair = (left, right)
        if not (pair[primary].usable(forbidden) and pair[1 - primary].usable(secondary_forbidden)):
            continue
        results = combinator(left.sign, right.sign)
        if not results:
            continue
        forbids = (forbidden, secondary_forbidden) if primary == 0 else (secondary_forbidden, forbidden)
        for sign in results:
            add(i, j, sign, _Back(rule, _KIND[rule], (left, right), forbids))


def fragments(forest: Forest) -> list[tuple[int, int, list[Category]]]:
    """A left-to-right cover of the input by the longest spans that parsed, with their categories (those
    built by lexical look-up or application when there are any, not the by-products of raising)."""
    out: list[tuple[int, int, list[Category]]] = []
    i = 0
    while i < forest.length:
        j = max(j for j in range(i + 1, forest.length + 1) if forest.cells.get((i, j)))
        entries = list(forest.cells[(i, j)].values())
        plain = [e for e in entries if any(b.kind in ("lex", "app") for b in e.backs)] or entries
        cats = list(dict.fromkeys(e.sign.category for e in plain))
        out.append((i, j, cats))
        i = j
    return out
