"""The recognition lexicon compiled for parsing: each entry split into leftward layers, rightward layers, result.

A recognition category has the ELEXIR shape ``Result / R1 … / Rk \\ L1 … \\ Lm`` (leftward arguments outermost):
the observed action first consumes its leftward arguments — complete categories already in the explanation —
then waits for its rightward ones. Each layer is one argument or an unordered set ``{B, C}``. The outermost
leftward layer is consumed first and covers the *latest* observations, so in ``(A\\{B,C})\\D`` the observations
of D all come after those of B and C; rightward layers are filled outermost first, in observation order.

Parameters: a name that is not a declared object is a variable; a declared object's name is a constant, in an
entry's `params` too (`bind`: such a parameter must be observed as that object; the derived lexicon renames
method variables named like objects, ``?car1`` → ``car1_``, so that this never happens by accident).
Observed actions bind the entry's parameters positionally.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from dsl.core import Atomic, Category, Functor, SetFunctor
from dsl.core import Diagnostic, MgError, Span, error
from dsl.core import Domain, RecEntry, Recognition

Subst = dict[str, str]

_atom = tuple.__new__
"""Builds an `Atomic` from its fields without the NamedTuple's own `__new__` (a Python frame per atom):
``_atom(Atomic, (name, features, params))``."""


@dataclass(frozen=True)
class CompiledEntry:
    """One lexicon entry in parsing form; `left` and `right` list layers outermost first."""

    action: str
    params: tuple[str, ...]
    left: tuple[tuple[Atomic, ...], ...]
    right: tuple[tuple[Atomic, ...], ...]
    result: Atomic
    source: RecEntry

    def __str__(self) -> str:
        return f"{self.action}({', '.join(self.params)}) : {self.source.category}"


@dataclass(frozen=True)
class Observation:
    """One observed ground action ``GO_TO(block1)``; `index` counts observations from 0."""

    action: str
    args: tuple[str, ...]
    index: int = 0
    span: Span | None = None
    alternatives: tuple[tuple[str, ...], ...] = ()

    def __str__(self) -> str:
        if self.alternatives and not self.args:
            return self.action
        return f"{self.action}({', '.join(self.args)})"

    def readings(self) -> tuple["Observation", ...]:
        """The ground observations this one stands for: itself, or one per alternative argument tuple."""
        if self.alternatives and not self.args:
            return tuple(Observation(self.action, a, self.index, self.span) for a in self.alternatives)
        return (self,)


@dataclass(frozen=True)
class Lexicon:
    """The compiled recognition lexicon of one domain: entries by action, goals, priors, constants."""

    entries: tuple[CompiledEntry, ...]
    goals: tuple[str, ...]
    priors: tuple[tuple[str, float], ...]
    constants: frozenset[str]
    arity: tuple[tuple[str, int], ...]
    param_types: tuple[tuple[str, tuple[str, ...]], ...]
    derived: bool = False
    param_names: tuple[tuple[str, tuple[str, ...]], ...] = ()
    """Per category or action name, the names its parameters are shown by when open (``?y``)."""

    def show(self, a: Atomic) -> str:
        """`a` as reports print it: an open parameter as ``?name``, named after its first position.

        >>> lex = Lexicon((), (), (), frozenset({"b1"}), (), (), param_names=(("on", ("x", "y")),))
        >>> lex.show(Atomic("on", params=("b1", "?y.4"))), lex.show(Atomic("on", params=("?_0", "?_0")))
        ('on(b1, ?y)', 'on(?x, ?x)')
        """
        return show(a, self.constants, dict(self.param_names))

    def by_action(self, action: str) -> tuple[CompiledEntry, ...]:
        return tuple(e for e in self.entries if e.action == action)

    def prior(self, goal: str) -> float:
        return dict(self.priors).get(goal, 0.0)

    def is_goal(self, name: str) -> bool:
        return name in self.goals


# --------------------------------------------------------------------------------------------- unification


def show(a: Atomic, constants: frozenset[str], names: dict[str, tuple[str, ...]]) -> str:
    """`a` with every open parameter printed ``?name`` (`names`: per category, its parameters' names; a
    variable is named after its first position, so ``on(?x, ?x)`` and ``on(?x, ?y)`` stay apart)."""
    if not a.params or all(p in constants for p in a.params):
        return str(a)
    given = names.get(a.name, ())
    seen: dict[str, str] = {}
    out = []
    for j, p in enumerate(a.params):
        if p not in constants:
            p = seen.setdefault(p, "?" + (given[j] if j < len(given) else str(j + 1)))
        out.append(p)
    return str(Atomic(a.name, a.features, tuple(out)))


def is_variable(name: str, constants: frozenset[str]) -> bool:
    return name not in constants


def walk(term: str, subst: Subst) -> str:
    """What `term` stands for under `subst` (a variable bound to a variable is followed to the end)."""
    while term in subst:
        term = subst[term]
    return term


def unify(pattern: Atomic, ground: Atomic, subst: Subst, constants: frozenset[str]) -> Subst | None:
    """Extend `subst` so that `pattern` and `ground` are equal (names, features and parameters), or None.

    Two-sided: a variable on either side may be bound, to a constant or to a variable of the other side (a
    root's parameter that its own observations left open, ``?y.3``, is bound when a later category fixes it).
    The two sides' variables must be distinct names (an entry's are identifiers, a root's begin with ``?``).

    >>> unify(Atomic("P", params=("x", "b")), Atomic("P", params=("a", "?y.0")), {}, frozenset({"a", "b"}))
    {'x': 'a', '?y.0': 'b'}
    """
    if pattern.name != ground.name or len(pattern.params) != len(ground.params):
        return None
    if pattern.features != ground.features:
        return None
    out = subst
    for p, g in zip(pattern.params, ground.params):
        while p in out:                             # `walk`, inline
            p = out[p]
        while g in out:
            g = out[g]
        if p == g:
            continue
        if p not in constants:
            if out is subst:
                out = dict(subst)
            out[p] = g
        elif g not in constants:
            if out is subst:
                out = dict(subst)
            out[g] = p
        else:
            return None
    return out


def substitute(a: Atomic, subst: Subst) -> Atomic:
    """`a` with every parameter replaced by what it stands for under `subst` (`walk`); `a` itself when none is
    bound (the analysis substitutes the same few atoms over and over, mostly under bindings of others).

    >>> substitute(Atomic("P", params=("x", "b")), {"x": "y", "y": "a"})
    Atomic(name='P', features=(), params=('a', 'b'))
    >>> p = Atomic("P", params=("x",))
    >>> substitute(p, {"y": "a"}) is p
    True
    """
    params = a.params
    if not params or not subst:
        return a
    for p in params:
        if p in subst:
            break
    else:
        return a
    out = []
    for p in params:
        while p in subst:                           # `walk`, inline: called for every parameter of every atom
            p = subst[p]
        out.append(p)
    return _atom(Atomic, (a.name, a.features, tuple(out)))


def freshen(a: Atomic, constants: frozenset[str], index: int) -> Atomic:
    """`a` with every entry variable (an identifier that is no declared object) renamed ``?name.index``: a
    parameter the observation at `index` leaves open becomes a variable of the root it makes, distinct from
    every other root's. Variables already renamed (``?…``) stay."""
    if not a.params:
        return a
    out = tuple(p if p in constants or p[0] == "?" else f"?{p}.{index}" for p in a.params)
    return a if out == a.params else Atomic(a.name, a.features, out)


def has_variables(a: Atomic, constants: frozenset[str]) -> bool:
    return any(p not in constants for p in a.params)


MAX_LEMMAS = 1 << 16
"""Most atoms whose lemma `lemma` keeps (all sets of constants together); the cache is emptied when full."""

_lemmas: dict[frozenset[str], dict[Atomic, tuple[Atomic, tuple[tuple[str, str], ...]]]] = {}
_lemma_count = [0]


def lemma(a: Atomic, constants: frozenset[str], names: dict[str, str] | None = None) -> Atomic:
    """`a` with its variables renamed ``?_0``, ``?_1`` … in order of appearance (`names` is extended with
    the renaming when given, so several atoms can share one): equal up to the names of variables ⇔ equal.

    A function of `a` and `constants` alone when `names` is None or empty, so kept per (constants, atom) (at most
    `MAX_LEMMAS`): the instance analysis asks for the lemma of the same few results over and over
    (Minecraft-Regular: 39,528 lemmas of 782 atoms over its first three observations).

    >>> names = {}
    >>> lemma(Atomic("At", (), ("x", "home", "y")), frozenset({"home"}), names), names
    (Atomic(name='At', features=(), params=('?_0', 'home', '?_1')), {'x': '?_0', 'y': '?_1'})
    """
    if not a.params:
        return a
    if names:                                       # a renaming shared with other atoms: not kept
        return renamed_in_order(a, constants.__contains__, "?_", names)
    per = _lemmas.get(constants)
    if per is None:
        per = _lemmas[constants] = {}
    hit = per.get(a)
    if hit is None:
        if _lemma_count[0] >= MAX_LEMMAS:
            _lemmas.clear()
            per = _lemmas[constants] = {}
            _lemma_count[0] = 0
        table: dict[str, str] = {}
        hit = per[a] = (renamed_in_order(a, constants.__contains__, "?_", table), tuple(table.items()))
        _lemma_count[0] += 1
    if names is not None:
        names.update(hit[1])
    return hit[0]


def renamed_in_order(a: Atomic, kept: Callable[[str], bool], prefix: str, table: dict[str, str]) -> Atomic:
    """`a` with every parameter `kept` does not hold renamed `prefix` + 0, 1 … in order of first appearance
    (`table`, extended, holds the renaming; a repeated parameter keeps one name); `a` itself when nothing
    changes.

    >>> renamed_in_order(Atomic("At", (), ("x", "home", "x", "y")), {"home"}.__contains__, "?_", {})
    Atomic(name='At', features=(), params=('?_0', 'home', '?_0', '?_1'))
    """
    out = []
    for p in a.params:
        if not kept(p):
            q = table.get(p)
            if q is None:
                q = table[p] = f"{prefix}{len(table)}"
            p = q
        out.append(p)
    out = tuple(out)
    return a if out == a.params else _atom(Atomic, (a.name, a.features, out))     # (equal: the atom itself)


def instance_of(special: Atomic, general: Atomic, constants: frozenset[str]) -> bool:
    """`special` is `general` with some of its variables bound (the variables of `special` held fixed)."""
    if special.name != general.name or len(special.params) != len(general.params) or \
            special.features != general.features:
        return False
    match: dict[str, str] = {}
    for s, g in zip(special.params, general.params):
        if g in constants:
            if s != g:
                return False
        elif match.setdefault(g, s) != s:
            return False
    return True


# --------------------------------------------------------------------------------------------- compile


def _layer(c: Functor | SetFunctor, entry: RecEntry, diags: list[Diagnostic]) -> tuple[Atomic, ...] | None:
    members = c.arguments if isinstance(c, SetFunctor) else (c.argument,)
    out = []
    for m in members:
        if not isinstance(m, Atomic):
            diags.append(error("E852", f"recognition entry for {entry.action}: argument {m} is not an atomic "
                                       "category (higher-order arguments are not recognised)", entry.span))
            return None
        out.append(m)
    return tuple(out)


def compile_entry(entry: RecEntry, diags: list[Diagnostic]) -> CompiledEntry | None:
    """Split an entry's category into layers; report categories outside the ELEXIR shape (E851, E852)."""
    left: list[tuple[Atomic, ...]] = []
    right: list[tuple[Atomic, ...]] = []
    c: Category = entry.category
    while isinstance(c, (Functor, SetFunctor)) and c.direction == "\\":
        layer = _layer(c, entry, diags)
        if layer is None:
            return None
        left.append(layer)
        c = c.result
    while isinstance(c, (Functor, SetFunctor)):
        if c.direction == "\\":
            diags.append(error("E851", f"recognition entry for {entry.action}: leftward argument inside a "
                                       f"rightward one in {entry.category}; write leftward arguments outermost, "
                                       "as in Result/{R}\\{L}", entry.span))
            return None
        layer = _layer(c, entry, diags)
        if layer is None:
            return None
        right.append(layer)
        c = c.result
    return CompiledEntry(entry.action, tuple(p.name for p in entry.params), tuple(left), tuple(right), c, entry)


def compile_lexicon(domain: Domain, recognition: Recognition,
                    priors: dict[str, float] | None = None) -> Lexicon:
    """Compile `recognition` for `domain`; raises `MgError` when an entry has no parsing form.

    Goals default to every result category that no entry consumes; priors default to uniform over goals
    and are renormalised to sum to 1 over the goals.
    """
    diags: list[Diagnostic] = []
    entries = []
    for e in recognition.entries:
        c = compile_entry(e, diags)
        if c is not None:
            entries.append(c)
    if diags:
        raise MgError(diags)
    goals = tuple(recognition.goals)
    if not goals:
        consumed = {m.name for e in entries for layer in e.left + e.right for m in layer}
        goals = tuple(dict.fromkeys(e.result.name for e in entries if e.result.name not in consumed))
    given = dict(priors or {})
    unknown = [g for g in given if g not in goals]
    if unknown:
        raise MgError(f"prior given for {', '.join(unknown)}, which is not a goal (goals: {', '.join(goals)})",
                      code="E856")
    raw = {g: float(given.get(g, 1.0 if not given else 0.0)) for g in goals}
    if any(not 0 <= v < math.inf for v in raw.values()) or (goals and sum(raw.values()) <= 0):
        raise MgError("goal priors must be finite, non-negative and not all zero", code="E856")
    total = sum(raw.values()) or 1.0
    arity: dict[str, int] = {}
    types: dict[str, tuple[str, ...]] = {}
    for op in domain.operators:
        arity[op.name] = len(op.params)
        types[op.name] = tuple(p.type for p in op.params)
    for e in entries:
        arity.setdefault(e.action, len(e.params))
        types.setdefault(e.action, tuple(p.type for p in e.source.params))
    constants = frozenset(o.name for o in domain.objects)
    return Lexicon(tuple(entries), goals, tuple((g, raw[g] / total) for g in goals), constants,
                   tuple(arity.items()), tuple(types.items()), recognition.derived,
                   _param_names(domain, entries, constants))


def _param_names(domain: Domain, entries: list[CompiledEntry], constants: frozenset[str]
                 ) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """Names for open parameters: a task's or operator's declared ones, else those of the first entry that
    writes the category with distinct variables."""
    out: dict[str, tuple[str, ...]] = {}
    for t in domain.tasks:
        out[t.name] = tuple(p.name for p in t.params)
    for op in domain.operators:
        out[op.name] = tuple(p.name for p in op.params)
    for e in entries:
        out.setdefault(e.action, e.params)
        for a in (e.result,) + tuple(m for layer in e.left + e.right for m in layer):
            if a.name not in out and len(set(a.params)) == len(a.params) and not set(a.params) & constants:
                out[a.name] = a.params
    return tuple(out.items())


# --------------------------------------------------------------------------------------------- observations


def parse_observation(text: str, index: int, span: Span) -> Observation:
    """Parse ``NAME(arg, …)`` or a bare ``NAME``; raises a located `MgError` (E853) on bad syntax."""
    s = text.strip()
    name, args = s, ()
    if "(" in s:
        if not s.endswith(")"):
            raise MgError(error("E853", f"cannot read observed action {s!r}: expected NAME(arg, ...)", span))
        name, inner = s[:-1].split("(", 1)
        name = name.strip()
        args = tuple(a.strip() for a in inner.split(",")) if inner.strip() else ()
    if not _identifier(name) or not all(_identifier(a) for a in args):
        raise MgError(error("E853", f"cannot read observed action {s!r}: expected NAME(arg, ...)", span))
    return Observation(name, args, index, span)


def _identifier(s: str) -> bool:
    return bool(s) and (s[0].isalpha() or s[0] == "_") and all(ch.isalnum() or ch == "_" for ch in s)


MAX_BARE_ALTERNATIVES = 64
"""Most argument tuples a bare action name may stand for (the product of the fitting objects per parameter);
each is one more lexical choice for the observation, so the bound keeps one observation from swamping the
beam. Name the arguments (``GO_TO(block1)``) to go past it."""


def complete_arguments(domain: Domain, lexicon: Lexicon, obs: Observation) -> Observation:
    """A bare action name (``GO_TO``, as the seed writes observations) for an action with parameters stands
    for every fitting choice of objects — declared type, and affordances (Section V.D) — as lexical
    ambiguity that later observations resolve. Returns the observation with `alternatives` filled in."""
    arity = dict(lexicon.arity).get(obs.action)
    types = dict(lexicon.param_types).get(obs.action, ())
    if obs.args or not arity or len(types) != arity or not domain.objects:
        return obs
    per_param = []
    for t in types:
        fits = domain.objects_of_type(t) if t else tuple(o.name for o in domain.objects)
        per_param.append([o for o in fits if domain.affords(domain.object_map[o].type, obs.action)])
    combos = [()]
    for fits in per_param:
        combos = [c + (o,) for c in combos for o in fits]
        if len(combos) > MAX_BARE_ALTERNATIVES:
            raise MgError(error("E855", f"{obs.action} without arguments stands for more than "
                                        f"{MAX_BARE_ALTERNATIVES} choices of objects; name them", obs.span
                                or Span.unknown("<observations>")))
    if not combos:
        return obs
    return Observation(obs.action, (), obs.index, obs.span, tuple(combos))


def check_observation(domain: Domain, lexicon: Lexicon, obs: Observation) -> None:
    """Unknown action (E854), wrong arity or unknown/mistyped object (E855) → located `MgError`."""
    span = obs.span or Span.unknown("<observations>")
    arity = dict(lexicon.arity)
    if obs.action not in arity:
        known = ", ".join(sorted(arity)) or "none"
        raise MgError(error("E854", f"unknown action {obs.action!r}", span, f"known actions: {known}"))
    if obs.alternatives and not obs.args:
        for reading in obs.readings():
            check_observation(domain, lexicon, reading)
        return
    if len(obs.args) != arity[obs.action]:
        raise MgError(error("E855", f"{obs.action} takes {arity[obs.action]} argument(s), "
                                    f"observed {len(obs.args)} in {obs}", span))
    if not domain.objects:
        return
    for arg, typ in zip(obs.args, dict(lexicon.param_types).get(obs.action, ())):
        decl = domain.object_map.get(arg)
        if decl is None:
            raise MgError(error("E855", f"unknown object {arg!r} in {obs}", span,
                                f"declared objects: {', '.join(o.name for o in domain.objects)}"))
        if typ and domain.type_map and not domain.is_subtype(decl.type, typ):
            raise MgError(error("E855", f"{arg} is a {decl.type}, but {obs.action} expects a {typ} here", span))
