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

**Cost.** The work is the number of entries and of combinations of adjacent entries that succeed, each at a
cost that does not grow with the command:

- logical forms live in a `Semantics` — by default a `dsl.ccg.lf.TermStore`, where they are hash-consed
  integers built already normal, so a combination builds only the nodes it changes and packing compares
  integers (`rules.NamedSemantics`, which normalizes each combination's whole term, is the reference the
  tests compare it with);
- categories are numbered once per chart, and which combinators join two categories (with their result
  categories) is computed once per pair of categories, not per pair of entries: two cells are joined
  category group by category group, and only the pairs of entries whose categories combine are visited
  (in the order of the entries, so the entries, their backpointers and hence the readings' order and the
  derivation read back are what entry-by-entry combination gives);
- only spans with two adjacent complete cells are visited (each cell, once complete, lists the spans it
  makes with its complete neighbours), and a span is joined only at split points where both halves have
  entries, so the empty cells of a long command cost nothing.

A coordination of n clauses ("wash the cup then dry it then …") has O(n²) entries and O(n³) combinations;
docs/benchmarks.md has the measurements (`benchmarks/bench_ccg.py`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from operator import itemgetter
from typing import Iterator, Mapping, NamedTuple, Sequence

from dsl.core import Atomic, Category, SetFunctor
from dsl.core import LimitExceeded, Term

from dsl.ccg.lf import TermStore
from dsl.ccg.rules import BACKWARD, BINARY_OUTCOMES, FORWARD, Outcome, RaiseTargets, Semantics, Sign, raised_category

MAX_CHART_ITEMS = 50_000
"""Most chart entries (span, category, logical form) one parse may build before it stops.

With packing the chart grows polynomially in the command's length for the lexicons we ship (a 42-word
coordination needs 144 entries, 796 with composition and raising kept on; docs/benchmarks.md), but a lexicon with many genuinely ambiguous entries can make the
number of distinct logical forms per span exponential. ``mgc parse --max-chart-items N`` raises the limit.
"""

STEPS_PER_ITEM = 5
"""Derivation steps (ways of building an entry, packed or new) allowed per chart entry of the limit: a long
coordination has few entries but a number of ways to build them that grows with the fourth power of its
length (804 tokens: 41,000 entries, 1.4 M steps, half a minute), so a parse also stops past
``STEPS_PER_ITEM × MAX_CHART_ITEMS`` steps (E607), within seconds."""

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
_FORBIDDEN = frozenset(f for _, primary, secondary in _PRIMARY.values() for f in (primary, secondary))
_BLOCKED = {frozenset(kinds): frozenset(f for f in _FORBIDDEN if frozenset(kinds) <= f)
            for kinds in ({"lex"}, {"app"}, {"fc"}, {"bc"}, {"ft"}, {"bt"})}
"""The forbidden sets that leave an entry built only by one kind of rule without a derivation (the common
case; other sets of kinds are worked out when they occur)."""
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


class _Back(NamedTuple):
    rule: str
    kind: str
    children: tuple["Entry", ...]
    forbids: tuple[frozenset[str], ...]


class Entry:
    """A packed chart entry: one (span, `category`, logical form `lf`, a handle of the chart's `Semantics`);
    `backs` are the ways it was built (filled only while its span is processed)."""

    __slots__ = ("start", "end", "category", "lf", "backs", "kinds", "looks", "group", "blocked", "_semantics")

    def __init__(self, start: int, end: int, category: Category, group: int, lf: object,
                 semantics: Semantics) -> None:
        self.start, self.end, self.category, self.group, self.lf = start, end, category, group, lf
        self._semantics = semantics
        self.backs: list[_Back] = []
        self.kinds: frozenset[str] = frozenset()
        self.blocked: frozenset[frozenset[str]] = frozenset()
        self.looks = category.direction if not isinstance(category, Atomic) else ""

    @property
    def logical_form(self) -> Term:
        """The logical form as a `dsl.core` term."""
        return self._semantics.term(self.lf)

    @property
    def sign(self) -> Sign:
        """The category with the logical form as a `dsl.core` term."""
        return Sign(self.category, self._semantics.term(self.lf))

    def seal(self) -> None:
        """Record the kinds of rule that built this entry, once its span is complete (and which of the
        normal form's forbidden sets of kinds leave it no derivation)."""
        self.kinds = kinds = frozenset([b.kind for b in self.backs])
        blocked = _BLOCKED.get(kinds)
        self.blocked = blocked if blocked is not None else frozenset(f for f in _FORBIDDEN if kinds <= f)

    def usable(self, forbidden: frozenset[str]) -> bool:
        return not self.kinds <= forbidden if self.kinds else any(b.kind not in forbidden for b in self.backs)


@dataclass(frozen=True)
class Forest:
    """The packed chart of one command: ``cells[(i, j)]`` maps each (category number, logical form) over
    tokens i..j-1 to its entry."""

    length: int
    cells: Mapping[tuple[int, int], Mapping[tuple[int, object], Entry]] = field(hash=False, compare=False)
    items: int = 0
    _counts: dict = field(default_factory=dict, hash=False, compare=False, repr=False)
    _derivations: dict = field(default_factory=dict, hash=False, compare=False, repr=False)

    def complete(self, start: str = "S") -> list[Entry]:
        """Entries over the whole input whose category is the atomic `start` (any features)."""
        cell = self.cells.get((0, self.length), {})
        return [e for e in cell.values() if isinstance(e.category, Atomic) and e.category.name == start]

    def derivation(self, entry: Entry, forbidden: frozenset[str] = _NOTHING) -> Derivation:
        """One normal-form derivation of `entry` (the first found)."""
        return _first(entry, forbidden, self._derivations)

    def count(self, entry: Entry, forbidden: frozenset[str] = _NOTHING) -> int:
        """The exact number of normal-form derivations of `entry`, by dynamic programming on the forest
        (shared by every count on this forest)."""
        return _count(entry, forbidden, self._counts)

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


def _bottom_up(root: Entry, forbidden: frozenset[str], memo: dict, needs, make):
    """``memo[(id(entry), f)]`` for `root` and all it depends on, dependencies first, on an explicit stack
    (a derivation can be deeper than Python's recursion limit): `needs(entry, f)` lists the (child,
    forbidden) pairs whose values ``make(entry, f)`` reads from `memo`."""
    stack = [(root, forbidden, False)]
    while stack:
        entry, f, ready = stack.pop()
        key = (id(entry), f)
        if key in memo:
            continue
        if ready:  # everything it needs was above it on the stack, so it is done
            memo[key] = make(entry, f)
            continue
        stack.append((entry, f, True))
        stack.extend((c, cf, False) for c, cf in reversed(list(needs(entry, f))) if (id(c), cf) not in memo)
    return memo[(id(root), forbidden)]


def _first(root: Entry, forbidden: frozenset[str], memo: dict) -> Derivation:
    """The derivation through the first allowed backpointer of each entry."""
    def first_back(entry: Entry, f: frozenset[str]) -> _Back:
        return next(b for b in entry.backs if b.kind not in f)

    def needs(entry: Entry, f: frozenset[str]):
        back = first_back(entry, f)
        return zip(back.children, back.forbids)

    def make(entry: Entry, f: frozenset[str]) -> Derivation:
        back = first_back(entry, f)
        children = tuple(memo[(id(c), cf)] for c, cf in zip(back.children, back.forbids))
        return Derivation(back.rule, entry.category, entry.logical_form, entry.start, entry.end, children)

    return _bottom_up(root, forbidden, memo, needs, make)


def _count(root: Entry, forbidden: frozenset[str], memo: dict) -> int:
    """Normal-form derivations of `root`: the sum over allowed backpointers of the products of the
    children's counts."""
    def needs(entry: Entry, f: frozenset[str]):
        return [(c, cf) for b in entry.backs if b.kind not in f for c, cf in zip(b.children, b.forbids)]

    def make(entry: Entry, f: frozenset[str]) -> int:
        total = 0
        for back in entry.backs:
            if back.kind in f:
                continue
            product = 1
            for child, cf in zip(back.children, back.forbids):
                product *= memo[(id(child), cf)]
            total += product
        return total

    return _bottom_up(root, forbidden, memo, needs, make)


def postorder(d: Derivation) -> list[Derivation]:
    """The nodes of `d`, each after its children (left to right); iterative, for derivations of any depth."""
    out: list[Derivation] = []
    stack: list[tuple[Derivation, int]] = [(d, 0)]
    while stack:
        node, k = stack.pop()
        if k < len(node.children):
            stack.append((node, k + 1))
            stack.append((node.children[k], 0))
        else:
            out.append(node)
    return out


def _all(entry: Entry, forbidden: frozenset[str]) -> Iterator[Derivation]:
    for back in entry.backs:
        if back.kind in forbidden:
            continue
        for children in _product([(c, f) for c, f in zip(back.children, back.forbids)]):
            yield Derivation(back.rule, entry.category, entry.logical_form, entry.start, entry.end, children)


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
                max_items: int = MAX_CHART_ITEMS, rules: Sequence[str] = tuple(BINARY_OUTCOMES),
                prune: bool = True, max_lf_size: int = MAX_LF_SIZE, semantics: Semantics | None = None) -> Forest:
    """Fill the chart for tokens whose lexical signs are `lexical[i]`; LimitExceeded past `max_items`.

    `rules` names the binary combinators to use (all by default); pass empty `targets` to disable raising.
    LimitExceeded past `max_items` entries (E607) or a logical form of more than `max_lf_size` nodes (E614).
    `semantics` builds the logical forms (a fresh `dsl.ccg.lf.TermStore` by default).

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
    active = tuple(r for r in BINARY_OUTCOMES if r in rules)
    filling = _Filling(len(lexical), targets, active, semantics if semantics is not None else TermStore(),
                       max_items, max_lf_size)
    return filling.run(lexical)


class _Step(NamedTuple):
    """One combinator result for a pair of categories, with its normal-form constraints."""

    rule: str
    kind: str
    primary: int
    forbidden: frozenset[str]
    secondary_forbidden: frozenset[str]
    forbids: tuple[frozenset[str], frozenset[str]]
    outcome: Outcome
    group: int


class _Raising(NamedTuple):
    rule: str
    kind: str
    category: Category
    group: int


class _Cell(NamedTuple):
    """A complete cell: its entries by category number, with their positions in the cell; `shape` numbers
    the cell's list of category numbers, so that what two cells can combine is worked out once per pair of
    shapes."""

    groups: dict[int, list[tuple[int, Entry]]]
    shape: int


class _Source(NamedTuple):
    """Category numbers of a left and a right cell that combine: the entries of `left` with those of
    `right` (`phase` 0: `left` looks forward, 1: `right` looks backward) by `steps`."""

    phase: int
    left: int
    right: int
    steps: tuple[_Step, ...]


_ORDER = itemgetter(0, 1, 2)


class _Filling:
    """The state of one `build_chart` run (see the module docstring for the order of the work)."""

    def __init__(self, n: int, targets: RaiseTargets, active: tuple[str, ...], semantics: Semantics,
                 max_items: int, max_lf_size: int) -> None:
        self.n, self.targets, self.active, self.semantics = n, targets, active, semantics
        self.max_items, self.max_lf_size = max_items, max_lf_size
        self.max_steps, self.steps_taken = STEPS_PER_ITEM * max_items, 0
        self.cells: dict[tuple[int, int], dict[tuple[int, object], Entry]] = {}
        self.starting: list[dict[int, _Cell]] = [{} for _ in range(n + 1)]  # [i][j]: the complete cell (i, j)
        self.ending: list[dict[int, _Cell]] = [{} for _ in range(n + 1)]    # [j][i], i descending
        self.pending: list[set[int]] = [set() for _ in range(n + 1)]  # [length]: i of spans with two adjacent cells
        self.group_of: dict[Category, int] = {}
        self.categories: list[Category] = []
        self.steps: dict[tuple[int, int], tuple[_Step, ...]] = {}
        self.raisings: dict[int, tuple[_Raising, ...]] = {}
        self.shapes: dict[tuple[int, ...], int] = {}
        self.items = 0

    def run(self, lexical: Sequence[Sequence[Sign]]) -> Forest:
        semantics = self.semantics
        for i, signs in enumerate(lexical):
            for sign in signs:
                self.add(i, i + 1, sign.category, self.group(sign.category), semantics.lexical(sign.lf),
                         _Back("lex", "lex", (), ()))
            self.close(i, i + 1)
        starting, ending, cells = self.starting, self.ending, self.cells
        plans: dict[tuple[int, int], tuple[_Source, ...]] = {}
        n = self.n
        pending = self.pending
        for length in range(2, n + 1):
            for i in sorted(pending[length]):
                j = i + length
                lefts, rights = starting[i], ending[j]
                if len(lefts) <= len(rights):  # split points ascending
                    splits = [(lefts[k], rights[k]) for k in lefts if k in rights]
                else:
                    splits = [(lefts[k], rights[k]) for k in reversed(rights) if k in lefts]
                for left, right in splits:
                    sources = plans.get((left.shape, right.shape))
                    if sources is None:
                        sources = plans[(left.shape, right.shape)] = self._sources(tuple(left.groups),
                                                                                   tuple(right.groups))
                    if sources:
                        self.join(left, right, sources, i, j)
                if (i, j) in cells:
                    self.close(i, j)
        return Forest(n, self.cells, self.items)

    def group(self, category: Category) -> int:
        """The number of `category` in this chart."""
        g = self.group_of.get(category)
        if g is None:
            g = self.group_of[category] = len(self.categories)
            self.categories.append(category)
        return g

    def add(self, i: int, j: int, category: Category, group: int, lf: object, back: _Back) -> None:
        if self.semantics.exceeds(lf, self.max_lf_size):
            raise LimitExceeded(f"a logical form over tokens {i + 1}–{j} has more than {self.max_lf_size} nodes "
                                f"(MAX_LF_SIZE); pass --max-lf-size to raise the limit", code="E614")
        cell = self.cells.get((i, j))
        if cell is None:
            cell = self.cells[(i, j)] = {}
        key = (group, lf)
        entry = cell.get(key)
        self.steps_taken += 1
        if self.steps_taken > self.max_steps:
            raise LimitExceeded(f"the chart passed {self.max_steps} derivation steps ({STEPS_PER_ITEM} × "
                                f"MAX_CHART_ITEMS) over {self.n} tokens (a very ambiguous command); pass "
                                f"--max-chart-items to raise the limit", code="E607")
        if entry is None:
            self.items += 1
            if self.items > self.max_items:
                raise LimitExceeded(f"the chart passed {self.max_items} items (MAX_CHART_ITEMS) over {self.n} "
                                    f"tokens; pass --max-chart-items to raise the limit", code="E607")
            entry = cell[key] = Entry(i, j, category, group, lf, self.semantics)
        entry.backs.append(back)

    def close(self, i: int, j: int) -> None:
        """Raise the entries of the complete cell (i, j), seal them and index them by category."""
        cell = self.cells.get((i, j))
        if not cell:
            return
        if self.targets.forward or self.targets.backward:
            for entry in list(cell.values()):
                raisings = self.raisings.get(entry.group)
                if raisings is None:
                    raisings = self.raisings[entry.group] = self._raisings(entry.category)
                if raisings:
                    lf = self.semantics.type_raise(entry.lf)
                    for r in raisings:
                        self.add(i, j, r.category, r.group, lf, _Back(r.rule, r.kind, (entry,), (_NOTHING,)))
        groups: dict[int, list[tuple[int, Entry]]] = {}
        for position, entry in enumerate(cell.values()):
            entry.seal()
            groups.setdefault(entry.group, []).append((position, entry))
        layout = tuple(groups)
        shape = self.shapes.get(layout)
        if shape is None:
            shape = self.shapes[layout] = len(self.shapes)
        self.starting[i][j] = self.ending[j][i] = _Cell(groups, shape)
        for end in self.starting[j]:      # spans this cell begins, joined with a complete cell to its right
            self.pending[end - i].add(i)
        for begin in self.ending[i]:      # … and with one to its left
            self.pending[j - begin].add(begin)

    def _sources(self, left: tuple[int, ...], right: tuple[int, ...]) -> tuple[_Source, ...]:
        """What cells with category numbers `left` and `right` combine, in the order entry-by-entry
        combination visits them: every forward-looking left entry with every right entry, then the other
        left entries with the backward-looking right ones (no other pair combines)."""
        categories = self.categories
        out = []
        for lg in left:
            forward = categories[lg].direction == FORWARD if not isinstance(categories[lg], Atomic) else False
            for rg in right:
                c = categories[rg]
                if not forward and (isinstance(c, Atomic) or c.direction != BACKWARD):
                    continue
                steps = self.steps.get((lg, rg))
                if steps is None:
                    steps = self._steps(lg, rg)
                if steps:
                    out.append(_Source(0 if forward else 1, lg, rg, steps))
        out.sort(key=lambda s: s.phase)  # stable: left groups in cell order inside each phase
        return tuple(out)

    def _raisings(self, category: Category) -> tuple[_Raising, ...]:
        out = [_Raising(">T", "ft", c, self.group(c)) for c in
               (raised_category(category, t, FORWARD) for t in self.targets.for_category(category, FORWARD))]
        out += [_Raising("<T", "bt", c, self.group(c)) for c in
                (raised_category(category, t, BACKWARD) for t in self.targets.for_category(category, BACKWARD))]
        return tuple(out)

    def _steps(self, left: int, right: int) -> tuple[_Step, ...]:
        """Every combinator result for categories number `left` and `right`, in rule order."""
        out = []
        for rule in self.active:
            primary, forbidden, secondary = _PRIMARY[rule]
            forbids = (forbidden, secondary) if primary == 0 else (secondary, forbidden)
            for outcome in BINARY_OUTCOMES[rule](self.categories[left], self.categories[right]):
                out.append(_Step(rule, _KIND[rule], primary, forbidden, secondary, forbids, outcome,
                                 self.group(outcome.category)))
        steps = self.steps[(left, right)] = tuple(out)
        return steps

    def join(self, left_cell: _Cell, right_cell: _Cell, sources: tuple[_Source, ...], i: int, j: int) -> None:
        """Combine the entries of two adjacent complete cells into (i, j) as `sources` says, pair by pair in
        the order entry-by-entry combination would (left entry, then right entry, phase by phase)."""
        lg, rg = left_cell.groups, right_cell.groups
        if len(sources) == 1:
            source = sources[0]
            lefts, rights = lg[source.left], rg[source.right]
            if len(lefts) == 1 and len(rights) == 1:
                pairs = [(lefts[0][1], rights[0][1], source.steps)]
            else:
                pairs = [(left, right, source.steps) for _, left in lefts for _, right in rights]
        else:
            found = sorted(((s.phase, lpos, rpos, left, right, s.steps) for s in sources
                            for lpos, left in lg[s.left] for rpos, right in rg[s.right]), key=_ORDER)
            pairs = [(left, right, steps) for _, _, _, left, right, steps in found]
        combine, add = self.semantics.combine, self.add
        for left, right, steps in pairs:
            pair = (left, right)
            for step in steps:
                if step.forbidden in pair[step.primary].blocked or \
                        step.secondary_forbidden in pair[1 - step.primary].blocked:
                    continue
                add(i, j, step.outcome.category, step.group, combine(step.outcome, left.lf, right.lf),
                    _Back(step.rule, step.kind, pair, step.forbids))


def fragments(forest: Forest) -> list[tuple[int, int, list[Category]]]:
    """A left-to-right cover of the input by the longest spans that parsed, with their categories (those
    built by lexical look-up or application when there are any, not the by-products of raising)."""
    out: list[tuple[int, int, list[Category]]] = []
    i = 0
    while i < forest.length:
        j = max(j for j in range(i + 1, forest.length + 1) if forest.cells.get((i, j)))
        entries = list(forest.cells[(i, j)].values())
        plain = [e for e in entries if any(b.kind in ("lex", "app") for b in e.backs)] or entries
        cats = list(dict.fromkeys(e.category for e in plain))
        out.append((i, j, cats))
        i = j
    return out
