"""One observation's packed step: every kept explanation's extensions told into their classes as they are
found, each shared group's changes gathered once for every explanation that holds it (docs/recognition.md,
"Packing").

*The changes.* What `explain.blocks` finds for an explanation — per choice of the observation's category,
the new group's placings, then those of each group the choice may enter, by position (of several groups with
one key the first, counted as many times) — is, for each group, a function of the group object, the choices
and the observation: the choices it is tried with (`admits` of its key, the choice's category name), whether
its key can take a choice at all (`StepMemo.dead`) and its placings (`StepMemo.placings`). So once one
explanation holding a group was searched, the group's changes by choice are kept (`_Shared`), and another
explanation whose groups all were is given its blocks without a search: the new group's and its own groups'
changes merged in the same order (by choice, then by position). An explanation with a group not seen yet is
searched as before (`explain.blocks`), in order, so keys are numbered and analysed in the same order.

*The classes.* The class of an extension is the parent's signature with one group's key number replaced
(`pack.signature_after`), and its weight the parent's plus the move's change (`explain.Move.delta`). Both are
made here from what each parent and group give once — the parent's key numbers without the group, and its
finished roots' multiset by number (equal multisets, equal numbers, so a class is looked up by a tuple of
ints and one number, not by the multiset itself) — in the same order of moves and with the same arithmetic as
telling each move apart, so the classes, their order, weights and counts are the same.
"""
from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from operator import itemgetter

from dsl.core import LimitExceeded
from dsl.recognize.explain import _placings, blocks, done_key_with, Move


class _Shared:
    """Per reading of one observation: each searched group's changes by choice ([(choice, placings)], kept
    with the group object), the new group's, the key numbers whose `admits` was asked for and those some
    choice may try; `off` once a search stopped at a limit (nothing is known from then on). `blocks` keeps,
    per (group object, position, multiplicity), the group's changes as `_known` merges them (kept with the
    group object), and `alone` the new group's, for the explanations that hold no group the choices enter;
    each placing there with its change of log weight (`Move.delta`: the choice's `log_p` plus the placing's
    log weight less the group's), the same for every explanation that holds the group."""

    __slots__ = ("groups", "new", "checked", "live", "off", "blocks", "alone", "log_p")

    def __init__(self, log_p: float = 0.0) -> None:
        self.log_p = log_p
        self.groups: dict[int, tuple] = {}
        self.new: list | None = None
        self.checked: set[int] = set()
        self.live: set[int] = set()
        self.off = False
        self.blocks: dict[tuple[int, int, int], tuple] = {}
        self.alone: list = []


def _searched(parent, found: list, admits, shared: _Shared) -> None:
    """Keep what `explain.blocks` found for `parent`: for each first group of a key that a choice may try,
    its changes by choice (the blocks at its position), and the new group's."""
    if shared.new is None:
        shared.new = [(b[3], b[2]) for b in found if b[0] is None]
        shared.alone = [(k, -1, None, 1, _moved(placings, shared.log_p, 0.0)) for k, placings in shared.new]
    known, checked, live, seen = shared.groups, shared.checked, shared.live, set()
    for i, g in enumerate(parent.groups):
        kid = g.kid
        if kid in seen:
            continue
        seen.add(kid)
        if kid not in checked:
            checked.add(kid)
            if admits(kid):
                live.add(kid)
        if kid in live and id(g) not in known:
            known[id(g)] = (g, [(b[3], b[2]) for b in found if b[0] == i])


def _changes(group, chosen, reading, constants, weigh, inert, admits, memo) -> list:
    """One group's changes by choice, as `explain.blocks` finds them for it: [(choice, placings)]."""
    made, kid, act, args, dead = admits(group.kid), group.kid, reading.action, reading.args, memo.dead
    found, at, out = memo.placings.get, id(chosen), []
    for k, (entry, subst) in enumerate(chosen):
        name = entry.result.name
        if name not in made and None not in made or (kid, act, args, k) in dead:
            continue
        hit = found((id(group), at, k))
        placings = hit[1] if hit is not None and hit[0] is group else \
            _placings(group, entry, subst, k, chosen, reading, constants, weigh, inert, memo)
        if placings:
            out.append((k, placings))
    return out


def _known(parent, chosen, reading, constants, weigh, inert, admits, memo, shared: _Shared) -> list | None:
    """`explain.blocks`' result for `parent` from what `shared` keeps — searching one group not seen yet, whose
    searches then come in the order `blocks` makes them — or None (two groups not seen yet, or a limit). The
    blocks come as (choice, position or −1 for the new group, position or None, multiplicity, [(change of log
    weight, placing)]), in the order `blocks` finds them: by choice, then the new group's, then by position (the pairs (choice,
    position) are distinct, so a plain sort orders them)."""
    if shared.new is None or shared.off:
        return None
    kinds = parent.kinds
    checked, live = shared.checked, shared.live
    if not checked.issuperset(kinds):       # `admits` asked in the order `blocks` asks it
        for g in parent.groups:
            if g.kid not in checked:
                checked.add(g.kid)
                if admits(g.kid):
                    live.add(g.kid)
    hits = live.intersection(kinds)
    if not hits:
        return shared.alone
    groups = parent.groups
    kids = list(map(_KID, groups))
    known, made = shared.groups, shared.blocks
    parts = []
    unseen = None
    for kid in hits:
        gi = kids.index(kid)
        g = groups[gi]
        mult = kinds.count(kid)
        at = (id(g), gi, mult)
        hit = made.get(at)
        if hit is not None and hit[0] is g:
            parts.append(hit[1])
            continue
        hit = known.get(id(g))
        if hit is None or hit[0] is not g:
            if unseen is not None:
                return None
            unseen = gi, mult
            continue
        part = [(k, gi, gi, mult, _moved(placings, shared.log_p, g.log_weight)) for k, placings in hit[1]]
        made[at] = (g, part)
        parts.append(part)
    if unseen is not None:
        gi, mult = unseen
        g = groups[gi]
        try:
            changes = _changes(g, chosen, reading, constants, weigh, inert, admits, memo)
        except LimitExceeded:               # searched again by `blocks`, which stops where this did
            shared.off = True
            return None
        known[id(g)] = (g, changes)
        part = [(k, gi, gi, mult, _moved(placings, shared.log_p, g.log_weight)) for k, placings in changes]
        made[(id(g), gi, mult)] = (g, part)
        parts.append(part)
    new = shared.alone
    if len(parts) == 1 and not new:
        return parts[0]
    out = new + parts[0]
    for part in parts[1:]:
        out.extend(part)
    out.sort()
    return out


def _moved(placings: list, log_p: float, old: float) -> list[tuple[float, tuple]]:
    """Each placing with its change of log weight (`Move.delta`, the same sum: ``log_p + its − old``)."""
    return [(log_p + p[1] - old, p) for p in placings]


_KID = itemgetter(3)
"""A `Group`'s key number (`Group.kid`), read in C."""


def classes(entries, choices, admitted, memo, constants, weigh, inert, interchangeable: bool, log_p: float,
            limited: list[bool]) -> dict:
    """The classes of the extensions of `entries` ((class log weight, parent, count), in order) by the
    observation's `choices` ((reading, bound entries), `admitted` each reading's `admits`), in the order they
    arise: per class [parent, gi, placing, multiplicity, log weights, count, kinds, done_key] — the first
    extension's parent and move (`move` makes it: only the classes kept need one), each extension's log weight
    (the parent's plus the change, plus log multiplicity; one float while there is one, a list from the
    second: `weights`), the summed count and the class's signature (`pack.signature_after`). Most classes
    have one extension and most are cut by the beam, so a class is one list until it is kept. An extension
    past `instances.MAX_INSTANCE_ROOTS` is dropped alone (`memo.within`; the recognizer sets `limited` from the
    step's memo)."""
    out: dict = {}
    get = out.get
    numbers: dict[tuple, int] = {}            # finished roots' multiset → its number in this step
    by_id: dict[int, int] = {}                # a parent's multiset (by id: the parents live all step) → number
    after: dict[tuple, tuple] = {}            # (number, closed category) → (multiset after, its number)
    sharing = interchangeable and len(entries) > 1 and all(a is not None for a in admitted)
    shared = [_Shared(log_p) for _ in choices]
    log = math.log
    for lw, parent, n in entries:
        groups, kinds, done_key = parent.groups, parent.kinds, parent.done_key
        dn = by_id.get(id(done_key))
        if dn is None:
            dn = by_id[id(done_key)] = numbers.setdefault(done_key, len(numbers))
        rests: dict = {}                      # group position → kinds without it
        for (reading, chosen), admits, kept in zip(choices, admitted, shared):
            found = None
            if sharing:
                found = _known(parent, chosen, reading, constants, weigh, inert, admits, memo, kept)
            if found is None:
                found = []
                try:
                    blocks(parent, chosen, reading, constants, weigh, inert, interchangeable, admits, memo, found)
                    if sharing:
                        _searched(parent, found, admits, kept)
                except LimitExceeded:         # the moves found before it are kept
                    limited[0] = kept.off = True
                found = [(None, None, b[0], b[1],
                          _moved(b[2], log_p, 0.0 if b[0] is None else groups[b[0]].log_weight)) for b in found]
            for _, _, gi, mult, moved in found:
                if gi is None:
                    rest = kinds
                else:
                    rest = rests.get(gi)
                    if rest is None:
                        i = bisect_left(kinds, groups[gi].kid)
                        rest = rests[gi] = kinds[:i] + kinds[i + 1:]
                count = n * mult
                for delta, placing in moved:
                    _, _, kid, finished, closed, _ = placing
                    lw_new = lw + delta
                    if mult != 1:
                        lw_new += log(mult)
                    if finished:
                        a = (dn, closed)
                        hit = after.get(a)
                        if hit is None:
                            key_after = done_key_with(done_key, closed)
                            hit = after[a] = (key_after, numbers.setdefault(key_after, len(numbers)))
                        new_kinds, new_done, key = rest, hit[0], (rest, hit[1])
                    else:
                        i = bisect_right(rest, kid)
                        new_kinds = rest[:i] + (kid,) + rest[i:]
                        new_done, key = done_key, (new_kinds, dn)
                    c = get(key)
                    if c is None:
                        out[key] = [parent, gi, placing, mult, lw_new, count, new_kinds, new_done]
                    else:
                        lws = c[4]
                        if type(lws) is list:
                            lws.append(lw_new)
                        else:
                            c[4] = [lws, lw_new]
                        c[5] += count
    return out


def move(told: list) -> Move:
    """A class's first move, as `classes` keeps it."""
    return new_move(Move, (told[1], told[2], told[3]))


def weights(told: list) -> list[float]:
    """Each extension's log weight of a class, in the order they arose, as `classes` keeps them."""
    lws = told[4]
    return lws if type(lws) is list else [lws]


new_move = tuple.__new__
