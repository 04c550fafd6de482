"""Logical forms inside the chart: hash-consed β-normal terms, built normal (hereditary substitution).

`dsl.core.normalize_lf` normalizes a whole term — β-reduction, the associative connectives made n-ary,
binders renamed canonically — and costs the term's size. Calling it on every combination made a coordination
of n clauses ("wash the cup then …") cost the size of its ``seq(…)`` on each of its O(n³) combinations. A
`TermStore` keeps the logical forms of one parse as integers instead:

- terms use de Bruijn indices (a bound variable is the number of λs between it and its binder), so
  α-equivalent terms are the same term and no binder is ever renamed;
- every node is hash-consed: equal terms are the same integer, so packing chart entries by logical form
  compares integers, and a node is built once however many entries share it;
- nodes are built normal: applying a λ substitutes at once (hereditary substitution), and an application
  whose head is an associative connective splices the arguments that apply the same connective
  (``seq(a, seq(b, c))`` is built as ``seq(a, b, c)``); a substitution walks only the nodes that contain the
  variable, so putting a clause into ``\\a. seq(a, B…)`` costs the length of the argument list, not the size
  of B;
- every node knows its size (`MAX_LF_SIZE` is checked without a walk), how many enclosing binders it refers
  to, and which of its names the canonical binder names must skip.

`term(t)` gives back the `dsl.core` term — equal (``==``) to what `normalize_lf` makes of the same
combination, which `tests/test_ccg_terms.py` checks on random terms — with shared subterms converted once.
A combination whose normalization passes ``BETA_STEP_LIMIT`` steps or Python's recursion limit is done again
by `normalize_lf` on the whole term (normal order), so a term without a normal form gets the same error as
before, and a term whose arguments diverge where normal order discards them still gets its normal form.
"""
from __future__ import annotations

import itertools
import re
from typing import Callable, Sequence

from dsl.core import ASSOCIATIVE, App, BETA_STEP_LIMIT, Const, Lam, Term, Var, normalize_lf

from dsl.ccg.rules import Outcome, application_term, composition_term, raise_term

_CONST, _FREE, _VAR, _LAM, _APP = range(5)
"""Node kinds: a constant, a free (unbound) variable by name, a bound variable by de Bruijn index, λ, application.
An application's head is always a constant or a variable (the term is β-normal and canonically shaped)."""

_CANONICAL_STEMS = ("x", "y", "z", "w", "v", "u")
_CANDIDATE = re.compile(r"[xyzwvu](?:[1-9][0-9]*)?\Z")
"""The names canonical binder naming can choose (x…u, then x1…u1, x2…): only names of a term that match
can change the binder names, so they are the only ones a node remembers."""
_NO_NAMES: frozenset[str] = frozenset()


class _OutOfSteps(Exception):
    """The eager normalization passed the step limit: the combination is redone in normal order."""


class TermStore:
    """The logical forms of one parse, as integers (see the module docstring); the chart's `Semantics`.

    >>> from dsl.core import format_term
    >>> store = TermStore()
    >>> then = store.lexical(Lam("b", Lam("a", App(Const("seq"), (Var("a"), Var("b"))))))
    >>> wash, rest = Const("wash"), App(Const("seq"), (Const("dry"), Const("stack")))
    >>> format_term(store.term(store.apply(then, store.lexical(rest), store.lexical(wash))))
    'seq(wash, dry, stack)'
    """

    def __init__(self, max_steps: int = BETA_STEP_LIMIT) -> None:
        self._ids: dict[tuple, int] = {}
        self._nodes: list[tuple] = []
        self._sizes: list[int] = []
        self._loose: list[int] = []       # 1 + the highest de Bruijn index free in the node; 0 when closed
        self._clash: list[frozenset[str]] = []
        self._binders: list[bool] = []    # the node contains a λ
        self._open: list[tuple[int, ...]] = []  # of an application: positions of arguments that are not closed
        self._max_steps = max_steps
        self._steps = 0
        self._named: dict[tuple, Term] = {}
        self._binder_names: dict[tuple[int, frozenset[str]], str] = {}
        self._associative = frozenset(self.const(name) for name in ASSOCIATIVE)

    # ------------------------------------------------------------------------------------------ nodes

    def _leaf(self, key: tuple, loose: int, clash: frozenset[str]) -> int:
        t = self._ids.get(key)
        if t is None:
            t = self._ids[key] = len(self._nodes)
            self._nodes.append(key)
            self._sizes.append(1)
            self._loose.append(loose)
            self._clash.append(clash)
            self._binders.append(False)
            self._open.append(())
        return t

    def const(self, name: str) -> int:
        return self._leaf((_CONST, name), 0, frozenset((name,)) if _CANDIDATE.match(name) else _NO_NAMES)

    def free(self, name: str) -> int:
        return self._leaf((_FREE, name), 0, frozenset((name,)) if _CANDIDATE.match(name) else _NO_NAMES)

    def var(self, index: int) -> int:
        return self._leaf((_VAR, index), index + 1, _NO_NAMES)

    def lam(self, body: int) -> int:
        key = (_LAM, body)
        t = self._ids.get(key)
        if t is None:
            t = self._ids[key] = len(self._nodes)
            self._nodes.append(key)
            self._sizes.append(1 + self._sizes[body])
            self._loose.append(max(self._loose[body] - 1, 0))
            self._clash.append(self._clash[body])
            self._binders.append(True)
            self._open.append(())
        return t

    def _app_node(self, head: int, args: tuple[int, ...]) -> int:
        """The application node ``head(args…)``: `head` a name, `args` already spliced."""
        key = (_APP, head, args)
        t = self._ids.get(key)
        if t is None:
            sizes, loose, clash, binders = self._sizes, self._loose, self._clash, self._binders
            size = 1 + sizes[head] + sum(map(sizes.__getitem__, args))
            reach = max(loose[head], max(map(loose.__getitem__, args)))
            names = (clash[head].union(*map(clash.__getitem__, args))
                     if clash[head] or any(map(clash.__getitem__, args)) else _NO_NAMES)
            has_binders = binders[head] or any(map(binders.__getitem__, args))
            opened = tuple(i for i, a in enumerate(args) if loose[a]) if reach else ()
            t = self._ids[key] = len(self._nodes)
            self._nodes.append(key)
            sizes.append(size)
            loose.append(reach)
            clash.append(names)
            binders.append(has_binders)
            self._open.append(opened)
        return t

    def size(self, t: int) -> int:
        """Nodes of the term (as `dsl.core`'s `term_size` counts them)."""
        return self._sizes[t]

    def exceeds(self, t: int, limit: int) -> bool:
        return self._sizes[t] > limit

    # ------------------------------------------------------------------------------------------ normal forms

    def apply(self, f: int, *args: int) -> int:
        """The normal form of ``f(args…)``."""
        self._steps = 0
        return self._apply(f, args)

    def _apply(self, f: int, args: Sequence[int]) -> int:
        nodes = self._nodes
        i, n = 0, len(args)
        while i < n:
            node = nodes[f]
            if node[0] != _LAM:
                break
            self._steps += 1
            if self._steps > self._max_steps:
                raise _OutOfSteps
            body = node[1]
            f = self._subst(body, 0, args[i], {}) if self._loose[body] else body
            i += 1
        if i == n:
            return f
        rest = tuple(args[i:])
        node = nodes[f]
        if node[0] == _APP:
            return self._app_node(node[1], node[2] + self._spliced(node[1], rest))
        return self._app_node(f, self._spliced(f, rest))

    def _spliced(self, head: int, args: tuple[int, ...]) -> tuple[int, ...]:
        """`args` with the applications of `head` replaced by their arguments, when `head` is associative."""
        if head not in self._associative:
            return args
        nodes = self._nodes
        out: list[int] = []
        for a in args:
            node = nodes[a]
            if node[0] == _APP and node[1] == head:
                out.extend(node[2])
            else:
                out.append(a)
        return tuple(out)

    def _subst(self, t: int, depth: int, value: int, memo: dict) -> int:
        """`t` with the variable of index `depth` replaced by `value` (shifted under `depth` binders) and the
        indices above it lowered by one — built normal."""
        if self._loose[t] <= depth:
            return t
        key = (t, depth)
        done = memo.get(key)
        if done is not None:
            return done
        node = self._nodes[t]
        kind = node[0]
        loose = self._loose
        if kind == _VAR:
            if node[1] != depth:
                out = self.var(node[1] - 1)
            else:
                out = value if depth == 0 or not loose[value] else self._shift(value, depth, 0, {})
        elif kind == _LAM:
            out = self.lam(self._subst(node[1], depth + 1, value, memo))
        elif len(self._open[t]) == 1 and loose[node[1]] <= depth:  # one argument holds the variable
            head, args = node[1], node[2]
            p = self._open[t][0]
            if self._nodes[args[p]] == (_VAR, depth):  # … as the argument itself: \\a. seq(a, …)
                b = value if depth == 0 or not loose[value] else self._shift(value, depth, 0, {})
            else:
                b = self._subst(args[p], depth, value, memo)
            inner = self._nodes[b]
            if inner[0] == _APP and inner[1] == head and head in self._associative:
                out = self._app_node(head, args[:p] + inner[2] + args[p + 1:])
            else:
                out = self._app_node(head, args[:p] + (b,) + args[p + 1:])
        else:
            head, args = node[1], node[2]
            new = list(args)
            changed = []
            for p in self._open[t]:
                if loose[args[p]] > depth:
                    new[p] = self._subst(args[p], depth, value, memo)
                    changed.append(p)
            new_head = self._subst(head, depth, value, memo) if loose[head] > depth else head
            if new_head == head:  # the same name: only the arguments that changed can need splicing
                if head in self._associative:
                    out = self._app_node(head, self._spliced_at(head, new, changed))
                else:
                    out = self._app_node(head, tuple(new))
            else:  # the head became another name, an application or a λ
                out = self._apply(new_head, new)
        memo[key] = out
        return out

    def _spliced_at(self, head: int, args: list[int], positions: list[int]) -> tuple[int, ...]:
        """`args` with those at `positions` that apply `head` replaced by their arguments."""
        nodes = self._nodes
        spliced = [p for p in positions if nodes[args[p]][0] == _APP and nodes[args[p]][1] == head]
        if not spliced:
            return tuple(args)
        out: list[int] = []
        last = 0
        for p in spliced:
            out.extend(args[last:p])
            out.extend(nodes[args[p]][2])
            last = p + 1
        out.extend(args[last:])
        return tuple(out)

    def _shift(self, t: int, amount: int, cutoff: int, memo: dict) -> int:
        """`t` with its indices ≥ `cutoff` raised by `amount` (it is put under `amount` more binders)."""
        if amount == 0 or self._loose[t] <= cutoff:
            return t
        key = (t, cutoff)
        done = memo.get(key)
        if done is not None:
            return done
        node = self._nodes[t]
        kind = node[0]
        if kind == _VAR:
            out = self.var(node[1] + amount)
        elif kind == _LAM:
            out = self.lam(self._shift(node[1], amount, cutoff + 1, memo))
        else:
            out = self._app_node(self._shift(node[1], amount, cutoff, memo),
                                 tuple(self._shift(a, amount, cutoff, memo) for a in node[2]))
        memo[key] = out
        return out

    # ------------------------------------------------------------------------------------------ the chart's semantics

    def lexical(self, term: Term) -> int:
        """A lexical logical form (any `dsl.core` term) as a node, normalized."""
        return self._guarded(lambda: self._import(term, ()), lambda: normalize_lf(term))

    def combine(self, outcome: Outcome, left: int, right: int) -> int:
        """The logical form of a binary combination (see `dsl.ccg.rules.Outcome`)."""
        f, a = (left, right) if outcome.functor == 0 else (right, left)
        self._steps = 0
        try:
            if outcome.count == 1 and not outcome.composition:
                node = self._nodes[f]
                if node[0] == _LAM:  # the usual case, f(a) with f a λ: one substitution
                    self._steps = 1
                    return self._subst(node[1], 0, a, {}) if self._loose[node[1]] else node[1]
                return self._apply(f, (a,))
            if outcome.composition:
                return self._compose(f, a)
            return self._apply_member(f, a, outcome.index, outcome.count)
        except (_OutOfSteps, RecursionError):
            if outcome.composition:
                return self._import(normalize_lf(composition_term(self.term(f), self.term(a))), ())
            return self._import(normalize_lf(application_term(self.term(f), self.term(a), outcome.index,
                                                              outcome.count)), ())

    def type_raise(self, a: int) -> int:
        """``λF. F(a)``."""
        return self._guarded(lambda: self.lam(self._app_node(self.var(0), (self._shift(a, 1, 0, {}),))),
                             lambda: normalize_lf(raise_term(self.term(a))))

    def _guarded(self, fast: Callable[[], int], reference: Callable[[], Term]) -> int:
        """`fast()`, or where it runs past the step or recursion limit the node of `reference()` (the term
        normalized whole, in normal order: its result, or its error)."""
        self._steps = 0
        try:
            return fast()
        except (_OutOfSteps, RecursionError):
            return self._import(reference(), ())

    def _compose(self, f: int, g: int) -> int:
        """``λz. f(g(z))``."""
        z = self.var(0)
        inner = self._apply(self._shift(g, 1, 0, {}), (z,))
        return self.lam(self._apply(self._shift(f, 1, 0, {}), (inner,)))

    def _apply_member(self, f: int, a: int, index: int, count: int) -> int:
        """``f(a)``, or for a set functor of `count` members ``λv…. f(v…, a, …)`` with `a` at `index`."""
        if count == 1:
            return self._apply(f, (a,))
        holes = count - 1
        args = [self.var(holes - 1 - k) for k in range(holes)]
        args.insert(index, self._shift(a, holes, 0, {}))
        body = self._apply(self._shift(f, holes, 0, {}), args)
        for _ in range(holes):
            body = self.lam(body)
        return body

    def _import(self, t: Term, bound: tuple[str, ...]) -> int:
        if isinstance(t, Const):
            return self.const(t.name)
        if isinstance(t, Var):
            for k in range(len(bound) - 1, -1, -1):
                if bound[k] == t.name:
                    return self.var(len(bound) - 1 - k)
            return self.free(t.name)
        if isinstance(t, Lam):
            return self.lam(self._import(t.body, bound + (t.var,)))
        return self._apply(self._import(t.fn, bound), [self._import(a, bound) for a in t.args])

    # ------------------------------------------------------------------------------------------ back to terms

    def term(self, t: int) -> Term:
        """The `dsl.core` term of `t`, binders named as `normalize_lf` names them (by λ-depth: x, y, z, …,
        skipping the names of the term's constants and free variables)."""
        return self._term(t, 0, self._clash[t])

    def _term(self, t: int, depth: int, avoid: frozenset[str]) -> Term:
        dependent = self._loose[t] or self._binders[t]
        key = (t, depth if dependent else -1, avoid if dependent else _NO_NAMES)
        done = self._named.get(key)
        if done is not None:
            return done
        node = self._nodes[t]
        kind = node[0]
        if kind == _CONST:
            out: Term = Const(node[1])
        elif kind == _FREE:
            out = Var(node[1])
        elif kind == _VAR:
            out = Var(self._binder_name(depth - 1 - node[1], avoid))
        elif kind == _LAM:
            out = Lam(self._binder_name(depth, avoid), self._term(node[1], depth + 1, avoid))
        else:
            out = App(self._term(node[1], depth, avoid), tuple(self._term(a, depth, avoid) for a in node[2]))
        self._named[key] = out
        return out

    def _binder_name(self, level: int, avoid: frozenset[str]) -> str:
        key = (level, avoid)
        name = self._binder_names.get(key)
        if name is None:
            candidates = (stem if i < len(_CANONICAL_STEMS) else f"{stem}{i // len(_CANONICAL_STEMS)}"
                          for i, stem in enumerate(itertools.cycle(_CANONICAL_STEMS)))
            name = next(itertools.islice((c for c in candidates if c not in avoid), level, None))
            self._binder_names[key] = name
        return name
