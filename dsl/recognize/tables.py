"""The tables of one group's analysis (`instances`): per subset of the group's roots (a mask) and category name,
the categories of that name the subset can be the observed part of, built on demand, and the least fixpoint
of the unary chains that ask for a table still being built (docs/recognition.md, "The exact semantics")."""
from __future__ import annotations

from typing import Callable

MAX_CHAIN = 16
"""Most rounds one table of the analysis goes while a unary chain at its subset of roots asks for it
unfinished (``L\\L``, or ``A\\B`` with ``B\\A``: recursive lexicons). Tables only grow and the categories
of one subset are finitely many, so the rounds end; the bound keeps a deep recursion quick."""


def sub_key(key: tuple, members: tuple[int, ...]) -> tuple:
    """The `group_key` of the roots at `members` of the group `key`: their indices re-ranked among their own
    (what the analysis of a subset compares), categories and object names as they are.

    >>> from dsl.core import Atomic
    >>> a, b = Atomic("A", params=("#0",)), Atomic("B", params=("#1",))
    >>> sub_key(((0, a, 0, 1), (0, b, 2, 4)), (1,))
    ((0, Atomic(name='B', features=(), params=('#1',)), 0, 1),)
    """
    part = [key[i] for i in members]
    values: set[int] = set()
    for d in part:
        values.update(d[2:4] if d[0] == 0 else d[2:6])
    rank = {v: n for n, v in enumerate(sorted(values))}
    return tuple((0, d[1], rank[d[2]], rank[d[3]]) if d[0] == 0 else
                 (1, d[1], rank[d[2]], rank[d[3]], rank[d[4]], rank[d[5]], d[6]) for d in part)


_NONE = 1 << 30
"""No table still being built was read (a depth larger than any)."""


class Writes:
    """How many times any table of one group's analysis still being built has changed: a shared counter."""

    __slots__ = ("count",)

    def __init__(self) -> None:
        self.count = 0


class _Table(dict):
    """A table (category → `cands.Cand`) that counts its writes on the analysis's `Writes` — a table that read
    unfinished ones is built again when asked for only if some table has changed since (`Tables.get`) — and on
    its own (`own`: a round whose unfinished reads all stayed as they were needs no other, `Tables.get`), and
    keeps what its derivations merged per prefix class and filling (`emitted`: `prefixes`), when each of its
    entries was last written (`stamp`) and its last round searched (`last`: `Tables.fresh`)."""

    __slots__ = ("writes", "own", "emitted", "stamp", "last", "final")

    def __init__(self, writes: Writes):
        super().__init__()
        self.writes = writes
        self.own = 0
        self.emitted: dict[tuple, tuple] = {}
        """Per (prefix class, whether the frontier layer is mixed, filling of the layers up to it): the category
        merged, the length of the remainder's head, and the filling (kept alive: `prefixes.filling` keys by
        identity) — `instances.InstanceAnalysis._emit_node`."""
        self.stamp: dict = {}
        """Per category, the `Writes` count its entry was last written at."""
        self.last: tuple[tuple[int, int], list] | None = None
        """When its last round that searched for its derivations (`instances._search`) began (the `Writes`
        count) and ended (`Tables.finals`), and that round's derivations; None when it was never searched (or
        once it is final)."""
        self.final = 0
        """The `Tables.finals` count it was made final at (0: not final)."""

    def __setitem__(self, key, value) -> None:
        self.writes.count += 1
        self.own += 1
        self.stamp[key] = self.writes.count
        dict.__setitem__(self, key, value)


def _fold(into: dict, read: dict, table: _Table) -> None:
    """Add to a round's reads (`Tables._reads`) an unfinished `table` it read and what that table's last round
    read, each with the fewest writes it was read at (a table only grows: the earliest read is the one that
    may have missed something)."""
    for key, entry in read.items():
        had = into.get(key)
        if had is None or entry[1] < had[1]:
            into[key] = entry
    into.setdefault(id(table), (table, table.own))


class Tables:
    """The tables of one group's subsets, per (mask, category name), built on demand: `get(mask, name)` builds
    the categories named `name` that the subset can be the observed part of the first time they are asked for
    (or takes them from the analysis's cache by the subset's `sub_key`), after the tables of its own subsets
    that it asks for. A table asked for while it is being built (a unary chain at the same mask, possibly
    through other names: ``L\\L``) is given as far as it is; the table being built then goes round again until
    nothing changes (at most `MAX_CHAIN` rounds), and a table that read an unfinished one further up is final
    only once that one is: until then it is not cached and is built again when asked for. Every table only
    grows (shorter remainders, more next steps), so this is the least fixpoint the bottom-up tables reached."""

    def __init__(self, build: Callable[[list, int, str, "Tables", dict, list], bool], cache: dict[tuple, dict],
                 below: dict[str, frozenset[str]], roots: list, key: tuple, items: dict[tuple, list] | None = None,
                 settle: bool = True):
        self.build = build
        """One round of a table (`InstanceAnalysis._build`: roots, mask, name, these tables, the table so far, a
        list for the round's derivations → whether the table changed)."""
        self.cache = cache
        """The analysis's tables of every group, per (`sub_key`, name): a function of the subset's roots alone."""
        self.items = {} if items is None else items
        """Per (`sub_key`, name) of a final table, the derivations of its last round (`frontier.NodeItem`,
        `frontier.WaitItem`) and the group indices of the subset's roots in the group that found them: what the
        tables of the subset with a root that ends later are built from (`InstanceAnalysis._extend`)."""
        self.below = below
        self.roots = roots
        self.key = key
        self.full = (1 << len(roots)) - 1
        self.done: dict[tuple[int, str], dict] = {}
        self._partial: dict[tuple[int, str], dict] = {}
        self._active: dict[tuple[int, str], int] = {}
        self._stack: list[tuple[int, str]] = []
        """The tables being built, outermost first (`_active` gives each one's depth here)."""
        self._writes = Writes()
        self.delta: tuple[int, int] | None = None
        """While a table whose derivations were searched before is searched again (with `settle`): when that
        earlier round began and ended (`_Table.last`, `fresh`); None otherwise."""
        self.finals = 0
        """How many tables of this analysis were made final: a clock for `fresh`."""
        self.pruned = 0
        """How many distributions left out what a semi-naive round needs not derive (`instances._distribute`):
        ways found then are not all the ways (`prefixes.shared` keeps none of them)."""
        self.settle = settle
        """Give an unfinished table asked for again as it is while nothing changed (False: build it again)."""
        self._settled: dict[tuple[int, str], tuple[int, int, tuple[int, str], dict]] = {}
        """Per table that read an unfinished one and is not final: the `Writes` count when its last round began
        (a round that changed no table at all), the depth of the unfinished table it read that is lowest on the
        stack, that table, and what its last round read (`_reads`) (see `get`)."""
        self._reads: list[dict[int, tuple[_Table, int]]] = []
        """Per table being built (as `_stack`, with `settle`), every unfinished table its current round read —
        directly, or through the tables it read that are not final — with its `own` writes when it was first
        read (by `id`)."""
        self.rounds = 0
        """How many rounds of tables were built (`build` calls)."""
        self.unfinished = 0
        """How many times a table still being built (or not final) was given (`prefixes.shared`)."""
        self.shared: dict[tuple, list] = {}
        """Per (mask, innermost layer, kind), the ways to fill it (`prefixes.shared`)."""
        self.layered: dict[tuple[int, int], list] = {}
        """Per (mask, an entry's leftward layers as atoms: `layering.lefts`), the ways to give the roots of the
        mask to a future node of an entry with those layers (`kept`)."""
        self.renamable: dict[tuple[int, int], tuple[list, tuple[str, ...]]] = {}
        """Per (mask, leftward layers up to the names of their variables), those ways of the first entry that
        found them, and its layers' variables (`kept`)."""
        self.unkept: dict[tuple[int, int], int] = {}
        """Per (mask, leftward layers up to renaming) whose ways were last found without being kept, the
        `finals` count then (`recorded`)."""
        self._low = _NONE
        self._allowed: dict[str, int] = {}
        self._holding: dict[frozenset[str], int] = {}
        self._after: dict[int, int] = {}
        self._kinds: dict[int, tuple[tuple[str, bool], ...]] = {}
        self._names: dict[int, frozenset[str]] = {}
        self._subs: dict[int, tuple] = {}
        self._bits: dict[int, list[int]] = {}
        self._latest: dict[int, int] = {}

    def latest(self, mask: int) -> int:
        """The root of `mask` (its group index) that is complete and ends after every other root of `mask` ends
        and waits for (its `hi` above their `hi` and `bound`): the subset's latest observation is its last;
        -1 when there is none."""
        hit = self._latest.get(mask)
        if hit is None:
            bits = self.bits(mask)
            h = max(bits, key=lambda i: self.roots[i].hi)
            end = self.roots[h].hi
            hit = h if self.roots[h].complete and all(
                max(self.roots[j].hi, self.roots[j].bound) < end for j in bits if j != h) else -1
            self._latest[mask] = hit
        return hit

    def _sub(self, mask: int) -> tuple:
        sub = self._subs.get(mask)
        if sub is None:
            sub = self._subs[mask] = self.key if mask == self.full else sub_key(
                self.key, tuple(i for i in range(len(self.roots)) if mask >> i & 1))
        return sub

    def records(self, mask: int, name: str) -> tuple[list, list[int]] | None:
        """The derivations of the final table (mask, name) (`items`) and the group indices of the subset's
        roots in the group they were found in (their numbering: `frontier.renumbered`); None when they are not
        kept."""
        return self.items.get((self._sub(mask), name))

    def bits(self, mask: int) -> list[int]:
        """The group indices of the roots of `mask`, in order (the subset's numbering: `frontier`)."""
        hit = self._bits.get(mask)
        if hit is None:
            hit = self._bits[mask] = [i for i in range(len(self.roots)) if mask >> i & 1]
        return hit

    def get(self, mask: int, name: str) -> dict:
        """The table (mask, name): final (cached), as far as it is when it is being built (a cycle), or built.

        A table that read one still being built lower on the stack is not final: it is built again when asked
        for — unless its last round changed no table at all (`Writes`), no table has changed since, and the
        unfinished table it read lowest is still being built at the same depth: a round then reads exactly
        what it read and finds exactly what it found (the rounds are deterministic in the tables they read),
        so the table is given as it is. Within one round of a cycle the same unfinished table is asked for by
        many members (Factories-simple: 18 rounds per final table without this).

        For the same reason a round that changed its table is the last one when every unfinished table it read
        (directly, or through the tables it read that are not final: `_reads`) is still as it was when read —
        the next round would read the same and find nothing new (with `settle`): then it counts as a round that
        changed nothing, begun now. In a cycle the tables above its lowest member read that member, which does
        not change while they are built: each of them went one round more only to find that out."""
        at = (mask, name)
        table = self.done.get(at)
        if table is not None:
            return table
        depth = self._active.get(at)
        if depth is not None:                       # a cycle at this mask: the table as far as it is
            self._low = min(self._low, depth)
            self.unfinished += 1
            out = self._partial[at]
            if self._reads:
                self._reads[-1].setdefault(id(out), (out, out.own))
            return out
        settled = self._settled.get(at)
        if settled is not None:
            count, low, below, read = settled
            if count == self._writes.count and low < len(self._stack) and self._stack[low] == below:
                self._low = min(self._low, low)
                self.unfinished += 1
                out = self._partial[at]
                if self._reads:
                    _fold(self._reads[-1], read, out)
                return out
            del self._settled[at]
        sub = self._sub(mask)
        table = self.cache.get((sub, name))
        if table is not None:
            self.done[at] = table
            return table
        depth = len(self._active)
        self._active[at] = depth
        self._stack.append(at)
        out = self._partial.get(at)
        if out is None:
            out = self._partial[at] = _Table(self._writes)
        outer, low, delta = self._low, _NONE, self.delta
        records: list = []
        start = -1
        read: dict[int, tuple[_Table, int]] = {}
        for _ in range(MAX_CHAIN):
            self._low = _NONE
            records = []
            start = self._writes.count
            if self.settle:
                read = {}
                self._reads.append(read)
            self.rounds += 1
            changed = self.build(self.roots, mask, name, self, out, records)
            if self.settle:
                self._reads.pop()
            low = min(low, self._low)
            if not changed or low > depth:          # stable, or it read no table still being built
                break
            if self.settle and all(t.own == own for t, own in read.values()):
                start = self._writes.count          # the next round would find nothing: as if it had begun now
                break
        del self._active[at]
        self._stack.pop()
        self.delta = delta
        if low >= depth:                            # it read only itself unfinished (or nothing): final
            self.done[at] = self.cache[(sub, name)] = out
            self.items[(sub, name)] = (records, self.bits(mask))
            del self._partial[at]
            out.last = None
            self.finals += 1
            out.final = self.finals
            low = _NONE
        else:
            if self.settle and start == self._writes.count:     # its last round changed nothing anywhere
                self._settled[at] = (start, low, self._stack[low], read)
            if self._reads:
                _fold(self._reads[-1], read, out)
        self._low = min(outer, low)
        return out

    def entry_fresh(self, table: dict, atom) -> bool:
        """Whether `table`'s entry for `atom` may have been other when the round `delta` read it: a table still
        being built, when the entry was written since that round began; a final one, when it was made final
        since that round ended (a table that round read while it was not final read one that is still being
        built — this table's cycle — and stays not final as long as this table is being built); a table of
        another group's, final before this one's analysis began, never."""
        if getattr(table, "writes", None) is not self._writes:
            return False
        if table.final:
            return table.final > self.delta[1]
        return table.stamp.get(atom, -1) >= self.delta[0]

    def fresh(self, parts) -> bool:
        """Whether a derivation (its `parts`) reads a table entry written since `delta`: the semi-naive rounds.

        A round of a table that searched for its derivations before (`delta`: when that round began) needs only
        the derivations that read an entry written since: any other reads entries that were as they are all
        through that round, which found it (the search is a function of the roots and the tables' entries) and
        merged it — a table only grows, and merging a derivation again changes nothing. So such a round skips
        them (`instances.InstanceAnalysis._distribute` does not even try a table entry that is not fresh
        where it is the last one a derivation would read) and keeps them from that round's derivations
        (`instances._search`): the same writes in the same order, the same tables, the same derivations (in
        another order). Factories-simple: the tables of its cycle ``get_resource`` ↔ ``construct_factory``
        read the cycle's entries again in every round, most of them unchanged."""
        done, partial = self.done, self._partial
        for p in parts:
            if p is not None and p[0] == "part":
                at = (p.sub, p.atom.name)
                table = done.get(at)
                if table is None:
                    table = partial.get(at)
                if self.entry_fresh(table, p.atom):
                    return True
        return False

    def names(self, mask: int) -> frozenset[str]:
        """The category names of the roots of `mask`."""
        hit = self._names.get(mask)
        if hit is None:
            hit = self._names[mask] = frozenset(r.category.name for i, r in enumerate(self.roots) if mask >> i & 1)
        return hit

    def allowed(self, name: str) -> int:
        """The roots (a mask) whose names a tree of `name` can hold."""
        hit = self._allowed.get(name)
        if hit is None:
            below = self.below.get(name, frozenset((name,)))
            hit = self._allowed[name] = sum(1 << i for i, r in enumerate(self.roots) if r.category.name in below)
        return hit

    def holding(self, names: frozenset[str]) -> int:
        """The roots (a mask) whose category names are among `names`."""
        hit = self._holding.get(names)
        if hit is None:
            hit = self._holding[names] = sum(1 << i for i, r in enumerate(self.roots) if r.category.name in names)
        return hit

    def starting_after(self, bound: int) -> int:
        """The roots (a mask) that start after the index rank `bound`."""
        hit = self._after.get(bound)
        if hit is None:
            hit = self._after[bound] = sum(1 << i for i, r in enumerate(self.roots) if r.lo > bound)
        return hit

    def kinds(self, mask: int) -> tuple[tuple[str, bool], ...]:
        """The roots of `mask` in order of their start, as (category name, complete)."""
        hit = self._kinds.get(mask)
        if hit is None:
            hit = self._kinds[mask] = tuple((r.category.name, r.complete) for i, r in enumerate(self.roots)
                                            if mask >> i & 1)
        return hit


def kept(built: Tables, mask: int, left: tuple[int, int, tuple[str, ...]]) -> list | None:
    """The ways to give the roots of `mask` to the leftward members of a future node of an entry whose layers
    are `left` (`layering.lefts`) that another entry with the same layers found (`recorded`; Minecraft's
    ``buildhouse`` entries differ mostly in their anchor and rightward members): found once per mask and layers
    up to the names of their variables, renamed for the others (`renamed`); None when none was kept."""
    exact, cls, names = left
    hit = built.layered.get((mask, exact))
    if hit is not None:
        return hit
    found = built.renamable.get((mask, cls))
    if found is not None:
        hit = built.layered[(mask, exact)] = renamed(found[0], found[1], names)
    return hit


def renamed(ways: list, names: tuple[str, ...], into: tuple[str, ...]) -> list:
    """`ways` of an entry whose leftward layers' variables are `names`, for one whose layers are the same with
    the variables `into` (in the same order): each substitution's variables renamed (`parts` hold none of them).

    >>> renamed([(["p"], {"x": "?1:0", "?1:0": "o1"}, None, 0)], ("x",), ("y",))
    [(['p'], {'y': '?1:0', '?1:0': 'o1'}, None, 0)]
    """
    if names == into:
        return ways
    rename = dict(zip(names, into))
    get = rename.get
    return [(parts, {get(k, k): get(v, v) for k, v in s.items()}, mixed, future) for parts, s, mixed, future in ways]


def recorded(built: Tables, mask: int, left: tuple[int, int, tuple[str, ...]], ways):
    """The ways `ways` (a generator of `instances.InstanceAnalysis._layered`) of an entry whose leftward layers
    are `left`, yielded and kept for the other entries with those layers (`kept`) — when every table they read
    was final (`Tables.unfinished`: a table still being built may grow, so ways that read one are found again)
    and none was left out by a semi-naive round (`Tables.pruned`). They are then a function of the layers, the
    roots and final tables alone (unification does not look at the names of variables), so the same in any
    later round: a semi-naive round (`Tables.fresh`) keeps those of them that read a fresh entry, which are the
    ones its own search would not have left out (one it prunes reads no fresh entry). After ways that were not
    kept, those of the same mask and layers are not recorded again until some table is made final
    (`Tables.finals`): until then every table read unfinished still is (Factories-simple's cycles)."""
    at = (mask, left[1])
    if built.unkept.get(at) == built.finals:
        return ways
    return _recorded(built, mask, left, ways, at)


def _recorded(built: Tables, mask: int, left: tuple[int, int, tuple[str, ...]], ways, at: tuple[int, int]):
    def keep(found: list) -> None:
        built.layered[(mask, left[0])] = found
        built.renamable[at] = (found, left[2])

    return settled(built, ways, keep, lambda: built.unkept.__setitem__(at, built.finals))


def settled(built: Tables, ways, keep: Callable[[list], object], otherwise: Callable[[], object] = lambda: None):
    """Yield `ways`; once they are spent, `keep(found)` (the ways, in order) if no table was read unfinished and
    nothing was pruned meanwhile — they are then what any later search of the same question finds — else
    `otherwise()`. (A consumer that stops early keeps nothing.)"""
    reads, pruned = built.unfinished, built.pruned
    found = []
    for way in ways:
        found.append(way)
        yield way
    if built.unfinished == reads and built.pruned == pruned:
        keep(found)
    else:
        otherwise()
