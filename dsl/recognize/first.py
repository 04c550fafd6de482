"""The actions that can begin a category (`FirstActions`): what a goal instance's `next` names for a member still
to come (docs/recognition.md, "Reports").

An entry ``A : R / … \\ L1 … \\ Lm`` begins with the first actions of the members of its innermost leftward
layer ``Lm`` (any of them: a set layer's members are unordered), or with its own action when it has no
leftward argument. So the first actions of a category are the least fixpoint of

    first(c) = ⋃ over entries e whose result unifies with c:  {e's action}                 if e has no leftward layer
                                                              ⋃_{m ∈ innermost layer} first(m)   otherwise

over the categories up to the names of their variables (`lexicon.lemma`): finitely many (their parameters are
the lexicon's constants, placeholders, or variables in a pattern of equalities), each set finite (atoms over
the category's own variables, constants and variables nothing binds, ``?f:k``). A recursive lexicon makes
the system cyclic (``S(o) : S(o)\\S(o)``, or a unit recursion that swaps arguments: ``s(y, x)`` begins as
``s(x, y)`` does, with its arguments swapped); the fixpoint is reached by a semi-naive worklist over the
categories reachable from the one asked for (only the atoms new to a category are passed on to its hosts),
each computed once and cached for the lexicon's life. (It was computed
top-down with a category on the path cut off, and only the top's result kept: every category below a cycle
was recomputed for every category above it — 943 of UM-Translog's 1,474 CPU ms of recognition — and the cut
lost what a cycle adds when it moves arguments.)
"""
from __future__ import annotations

from typing import Callable

from dsl.core import Atomic
from dsl.recognize.lexicon import CompiledEntry, Subst, lemma, renamed_in_order, substitute, unify


MAX_CACHED = 1 << 16
"""Most entries each of `FirstActions`' caches of atoms as asked for (`of`, `unbound`, `_back`) keeps; one that
is full is emptied (they are caches: what they hold is computed again when asked for). Their keys carry the
objects of the categories asked for, so a long stream over many objects would grow them without bound."""


def action_atom(e: CompiledEntry, s: Subst, made: bool = True) -> Atomic | str:
    """The entry's action as it would be observed under `s` (unbound parameters stay variables), with `made` its
    feature the name of the category the entry makes — so a group's next actions say which categories the
    next observation can take (`instances.InstanceInfo.follow`; the reports print the action without it);
    one without parameters is its text already, ``NAME()``."""
    if not e.params:
        return f"{e.action}()"
    return substitute(Atomic(e.action, (e.result.name,) if made else (), e.params), s)


def renamed_within(a: Atomic, bound: Callable[[str], bool]) -> Atomic:
    """`a` with every parameter that `bound` does not hold renamed ``?f:0``, ``?f:1`` … in order of first
    appearance within the atom (a repeated one keeps one name): variables nothing binds later, shown by their
    position, so their names outside the atom mean nothing."""
    return renamed_in_order(a, bound, "?f:", {})


def unbound(constants: frozenset[str], a: Atomic | str) -> Atomic | str:
    """`a` with the entry variables its category does not bind (identifiers) and the unbound variables it
    already has (``?f:…``, from the first actions of a member) renamed within it (`renamed_within`):
    variables of no category, which nothing binds later — distinct within the atom, because entries name
    their variables alike (the HDDL methods' ``x_0`` …): a member's unbound ``x_4`` and its host's are two
    variables.

    >>> unbound(frozenset(), Atomic("fill", params=("?_0", "x_4", "?f:x_4", "x_4")))
    Atomic(name='fill', features=(), params=('?_0', '?f:0', '?f:1', '?f:0'))
    """
    if type(a) is str or not a.params:
        return a
    return renamed_within(a, lambda p: p in constants or (p[0] == "?" and not p.startswith("?f:")))


def _named_back(found: frozenset[Atomic | str], back: dict[str, str]) -> frozenset[Atomic | str]:
    """Atoms over a lemma's variables (``?_k``) with those variables named back (`back`) as the category the
    lemma was taken of names them."""
    if not back:
        return found
    return frozenset(_atom_named_back(a, back) for a in found)


def _atom_named_back(a: Atomic | str, back: dict[str, str]) -> Atomic | str:
    """One atom of `_named_back`."""
    return Atomic(a.name, a.features, tuple(back.get(p, p) for p in a.params)) \
        if type(a) is not str and a.params else a


class FirstActions:
    """The actions that can be the first observation of a category, over the category's own variables (any
    other variable, ``?f:k``, is one nothing binds); cached per category up to the names of its variables (the
    fixpoint's results, `_done`), and as asked for (at most `MAX_CACHED` each)."""

    def __init__(self, makers: dict[str, list[CompiledEntry]], constants: frozenset[str]):
        self.makers = makers
        """Per category name, the usable entries with that result."""
        self.constants = constants
        self._done: dict[Atomic, frozenset[Atomic | str]] = {}
        self._of: dict[Atomic, frozenset[Atomic | str]] = {}
        self._unbound: dict[Atomic | str, Atomic | str] = {}
        """`unbound`, cached per atom: the fixpoint maps the few atoms of a lexicon's first actions into every
        host over and over (UM-Translog: 2,716 times, 105 atoms)."""

        self._backs: dict[tuple, Atomic | str] = {}
        """`_back`, cached per atom and renaming (UM-Translog: 2,759 atoms mapped, 255 distinct)."""

    def unbound(self, a: Atomic | str) -> Atomic | str:
        """`unbound(constants, a)`, cached."""
        hit = self._unbound.get(a)
        if hit is None:
            if len(self._unbound) >= MAX_CACHED:
                self._unbound.clear()
            hit = self._unbound[a] = unbound(self.constants, a)
        return hit

    def _back(self, found, back: dict[str, str], key: tuple) -> list[Atomic | str]:
        """The atoms of `found` named back (`_named_back`: `back`, whose items are `key`) and then `unbound`:
        what a member's first actions are in its host, cached per atom and renaming."""
        memo, out = self._backs, []
        for a in found:
            hit = memo.get((a, key))
            if hit is None:
                if len(memo) >= MAX_CACHED:
                    memo.clear()
                hit = memo[(a, key)] = self.unbound(_atom_named_back(a, back))
            out.append(hit)
        return out

    def of(self, cat: Atomic) -> frozenset[Atomic | str]:
        """The first actions of `cat`, its variables as `cat` names them (cached per category: the analysis
        asks for the same members under the same bindings over and over)."""
        hit = self._of.get(cat)
        if hit is None:
            if len(self._of) >= MAX_CACHED:
                self._of.clear()
            names: dict[str, str] = {}
            general = lemma(cat, self.constants, names)
            found = self._done.get(general)
            if found is None:
                found = self._solve(general)
            hit = self._of[cat] = _named_back(found, {v: k for k, v in names.items()})
        return hit

    def _solve(self, top: Atomic) -> frozenset[Atomic | str]:
        """The least fixpoint for `top` and every category reachable from it that is not yet known.

        Semi-naive: what a member's category begins with reaches its hosts atom by atom (each renamed back into
        the host's variables, `unbound`, once per edge), so only the atoms new to a category are passed on to
        the categories whose innermost members it is — not its whole set again whenever one of them grew
        (UM-Translog: a quarter of its recognition time went to mapping the same sets again). Each atom is
        mapped on its own, so the sets are those of the plain iteration (`tests/test_recognize_first.py`)."""
        consts = self.constants
        base: dict[Atomic, set[Atomic | str]] = {}
        hosts: dict[Atomic, list[tuple[Atomic, dict[str, str], tuple]]] = {}
        """Per category not yet known, the categories whose innermost members it is, with each edge's renaming
        (and its items)."""
        known_edges: list[tuple[Atomic, frozenset[Atomic | str], dict[str, str], tuple]] = []
        todo = [top]
        while todo:
            cat = todo.pop()
            if cat in base:
                continue
            own: set[Atomic | str] = set()
            for e in self.makers.get(cat.name, ()):
                s = unify(e.result, cat, {}, consts)
                if s is None:
                    continue
                if not e.left:
                    own.add(self.unbound(action_atom(e, s)))
                    continue
                for m in e.left[-1]:
                    names: dict[str, str] = {}
                    child = lemma(substitute(m, s), consts, names)
                    back = {v: k for k, v in names.items()}
                    key = tuple(back.items())
                    known = self._done.get(child)
                    if known is not None:
                        known_edges.append((cat, known, back, key))
                    else:
                        hosts.setdefault(child, []).append((cat, back, key))
                        if child not in base:
                            todo.append(child)
            base[cat] = own
        value = {cat: set(own) for cat, own in base.items()}
        for cat, known, back, key in known_edges:       # what a known category begins with, once
            value[cat].update(self._back(known, back, key))
        new = {cat: set(found) for cat, found in value.items() if found}
        work = list(new)
        while work:
            cat = work.pop()
            delta = frozenset(new.pop(cat))
            for host, back, key in hosts.get(cat, ()):
                mine = value[host]
                grown = {a for a in self._back(delta, back, key) if a not in mine}
                if grown:
                    mine |= grown
                    if host in new:
                        new[host] |= grown
                    else:
                        new[host] = grown
                        work.append(host)
        for cat, found in value.items():
            self._done[cat] = frozenset(found)
        return self._done[top]
