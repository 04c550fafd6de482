"""What a table of the instance analysis keeps per category (`Cand`), and how a use of it as a member reads it.

A table (`tables.Tables`) maps each category a subset of roots can be the observed part of — its lemma, the
category's variables renamed ``?_k`` — to what it still lacks and what may come next (`Cand`), merged over
every derivation of it (`merge`: the shortest remainder, the union of the next actions). A future node that
uses a table's entry as the subtree of one of its members renames it apart (`apart`) and reads it under the
node's substitution (`used`); the goals a group can be are the most general of its top tables' entries
(`most_general`).
"""
from __future__ import annotations

from typing import NamedTuple

from dsl.core import Atomic
from dsl.recognize.first import renamed_within
from dsl.recognize.lexicon import Subst, instance_of, substitute


class Cand(NamedTuple):
    """What a table's category lacks and may do next, as atoms over the category's own variables (``?_k``, as
    `lemma` names them; any other variable is one nothing binds), so that a use of the category that binds
    its variables binds them here too (`used`); an action without parameters is kept as its text)."""

    missing: tuple[Atomic | str, ...]
    next: frozenset[Atomic | str]


def apart(a: Atomic, position: int) -> Atomic:
    """A table's category (open parameters ``?_k``) renamed apart for one use as the member at `position`."""
    if not a.params or not any(p[0] == "?" for p in a.params):
        return a
    return Atomic(a.name, a.features, tuple(f"?{position}:{p[2:]}" if p[0] == "?" else p for p in a.params))


def used(atoms, position: int, s: Subst, aparts: dict[tuple[Atomic, int], Atomic]):
    """A table entry's atoms (`Cand`) as the member at `position` uses it: renamed apart (`apart`, cached in
    `aparts`), then under the substitution that unified the member with the entry's category."""
    out = []
    for a in atoms:
        if type(a) is str:
            out.append(a)
            continue
        renamed = aparts.get((a, position))
        if renamed is None:
            renamed = aparts[(a, position)] = apart(a, position)
        out.append(substitute(renamed, s))
    return out


def most_general(goals: dict[Atomic, "Cand"], constants: frozenset[str]) -> dict[Atomic, "Cand"]:
    """The goal instances of `goals` that are no instance of another (``T(b1, b1)`` goes when ``T(b1, ?y)`` is
    there: it is that instance with its open parameter bound); what a dropped one lacks and may do next is
    merged into the most general ones it instantiates."""
    if len(goals) < 2:
        return goals
    atoms = list(goals)
    out: dict[Atomic, Cand] = {}
    dropped = []
    for a in atoms:
        general = [b for b in atoms if b != a and instance_of(a, b, constants) and not instance_of(b, a, constants)]
        if general:
            dropped.append((a, general))
        else:
            out[a] = goals[a]
    for a, general in dropped:
        for b in general:
            if b in out:
                merge(out, b, goals[a])
    return out


def shorter(a: tuple[Atomic, ...], b: tuple[Atomic, ...]) -> tuple[Atomic, ...]:
    """The shorter remainder, ties broken by text (so the choice does not depend on the order of arrival)."""
    if len(a) != len(b):
        return a if len(a) < len(b) else b
    return a if tuple(map(str, a)) <= tuple(map(str, b)) else b


def merge(into: dict[Atomic, Cand], atom: Atomic, cand: Cand) -> bool:
    """Keep, per category, the shortest remainder and the union of the next actions; True if that changed."""
    old = into.get(atom)
    if old is None:
        into[atom] = cand
        return True
    missing = old.missing if old.missing == cand.missing else shorter(old.missing, cand.missing)
    nxt = old.next | cand.next
    if missing == old.missing and nxt == old.next:
        return False
    into[atom] = Cand(missing, nxt)
    return True


def loose(a: Atomic, own: frozenset[str]) -> Atomic:
    """A table entry's atom (variables ``?_k``, as `lemma` names them) with every variable that is not one of
    the category's (`own`) renamed within it (`first.renamed_within`): named per atom, equal steps are one atom.

    >>> loose(Atomic("move", params=("?_0", "?_7", "?_9", "?_7")), frozenset({"?_0"}))
    Atomic(name='move', features=(), params=('?_0', '?f:0', '?f:1', '?f:0'))
    """
    return renamed_within(a, lambda p: p[0] != "?" or p in own)
