"""Finite automata as frozen values: `Nfa` (with ε) and `Dfa` (partial, CSR arrays), over opaque symbols.

Symbols are arbitrary strings (``"1.0-0→0.0-0"`` is one symbol); states are the integers ``0..n-1``.
A `Dfa` is *partial*: a missing transition goes to an implicit dead state, which is never stored, so the
trim minimal DFA of a language has no dead state (DESIGN.md; Fig. 11 of seed 001 is drawn that way).

The `Dfa` keeps its transitions in compressed sparse rows (numpy, read-only) so that automata with
hundreds of thousands of states (learned from 10,000 demonstrations) cost a few arrays, not a million
Python objects; `table`, `out` and `step` give the Python view the other algorithms use.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Iterable, Iterator, Sequence

import numpy as np

from dsl.core import automaton_drawing

Word = tuple[str, ...]
"""A word (string of the language): a tuple of symbols."""

EPS = None
"""The label of an ε-transition in an `Nfa`."""


def _frozen(array: np.ndarray, dtype) -> np.ndarray:
    out = np.ascontiguousarray(array, dtype=dtype)
    if out is array:
        out = out.copy()
    out.flags.writeable = False
    return out


SVG_STATES = 60
"""Largest automaton a notebook draws (past it the drawing is no easier to read than the transition table)."""


@dataclass(frozen=True)
class Nfa:
    """A nondeterministic automaton with ε-moves: states ``0..n_states-1``, several start states allowed.

    `transitions` holds ``(source, symbol, target)`` with symbol `EPS` (None) for ε. `alphabet` is sorted
    and contains every symbol that labels a transition (and may contain more).
    """

    n_states: int
    alphabet: tuple[str, ...]
    starts: frozenset[int]
    accepting: frozenset[int]
    transitions: tuple[tuple[int, str | None, int], ...]

    def __post_init__(self) -> None:
        used = {s for _, s, _ in self.transitions if s is not None}
        if not used <= set(self.alphabet):
            raise ValueError(f"symbols {sorted(used - set(self.alphabet))} are not in the alphabet")
        if list(self.alphabet) != sorted(set(self.alphabet)):
            raise ValueError("the alphabet must be sorted and without repetition")

    @property
    def n_transitions(self) -> int:
        return len(self.transitions)

    @cached_property
    def successors(self) -> tuple[dict[str | None, tuple[int, ...]], ...]:
        """For each state, symbol (or `EPS`) → targets, in transition order."""
        table: list[dict[str | None, list[int]]] = [{} for _ in range(self.n_states)]
        for src, sym, dst in self.transitions:
            table[src].setdefault(sym, []).append(dst)
        return tuple({k: tuple(v) for k, v in row.items()} for row in table)

    def __repr__(self) -> str:
        return (f"Nfa(states={self.n_states}, transitions={self.n_transitions}, starts={len(self.starts)}, "
                f"accepting={len(self.accepting)}, alphabet={len(self.alphabet)})")

    def _repr_svg_(self) -> str | None:
        """The notebook display: the automaton drawn (ε-moves labelled ε), up to `SVG_STATES` states."""
        if self.n_states > SVG_STATES or not self.starts:
            return None
        edges = [(s, "ε" if sym is None else sym, d) for s, sym, d in self.transitions]
        return automaton_drawing(self.n_states, min(self.starts), self.accepting, edges)

    def to_json(self) -> dict:
        return {
            "kind": "nfa",
            "states": self.n_states,
            "alphabet": list(self.alphabet),
            "starts": sorted(self.starts),
            "accepting": sorted(self.accepting),
            "transitions": [[s, sym, d] for s, sym, d in self.transitions],
        }


@dataclass(frozen=True, eq=False)
class Dfa:
    """A partial deterministic automaton; equal values (``==``) are equal as numbered graphs.

    Transitions of state ``q`` are ``symbols[offsets[q]:offsets[q+1]]`` (indices into the sorted
    `alphabet`, ascending) with matching `targets`. `final` is a boolean array over states. Use
    `Dfa.from_edges` to build one from Python data; after `minimize` or `canonical`, two automata of the
    same language over the same alphabet are ``==`` and print identically.
    """

    alphabet: tuple[str, ...]
    start: int
    final: np.ndarray
    offsets: np.ndarray
    symbols: np.ndarray
    targets: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "final", _frozen(self.final, np.bool_))
        object.__setattr__(self, "offsets", _frozen(self.offsets, np.int64))
        object.__setattr__(self, "symbols", _frozen(self.symbols, np.int32))
        object.__setattr__(self, "targets", _frozen(self.targets, np.int32))
        n = len(self.final)
        if len(self.offsets) != n + 1 or not 0 <= self.start < max(n, 1) or n == 0:
            raise ValueError("a Dfa needs at least one state, a start state and offsets of length n+1")
        m = len(self.targets)
        if (self.offsets[0] != 0 or self.offsets[-1] != m or len(self.symbols) != m
                or np.any(np.diff(self.offsets) < 0)):
            raise ValueError("Dfa offsets must rise from 0 to the number of transitions")
        if m and (self.targets.min() < 0 or self.targets.max() >= n or self.symbols.min() < 0
                  or self.symbols.max() >= len(self.alphabet)):
            raise ValueError("a Dfa transition names a state or symbol that does not exist")

    # ------------------------------------------------------------------ construction

    @staticmethod
    def from_edges(alphabet: Iterable[str], n_states: int, start: int, accepting: Iterable[int],
                   edges: Iterable[tuple[int, str, int]]) -> "Dfa":
        """Build from ``(source, symbol, target)`` triples; raises ValueError when two edges clash."""
        alpha = tuple(sorted(set(alphabet)))
        index = {s: i for i, s in enumerate(alpha)}
        seen: dict[tuple[int, int], int] = {}
        for src, sym, dst in edges:
            if sym not in index:
                raise ValueError(f"symbol {sym!r} is not in the alphabet")
            if not (0 <= src < n_states and 0 <= dst < n_states):
                raise ValueError(f"edge {src} -{sym}-> {dst} names a state outside 0..{n_states - 1}")
            key = (src, index[sym])
            if seen.setdefault(key, dst) != dst:
                raise ValueError(f"state {src} has two transitions on {sym!r}: not deterministic")
        final = np.zeros(n_states, dtype=bool)
        final[list(accepting)] = True
        keys = sorted(seen)
        src = np.fromiter((k[0] for k in keys), dtype=np.int64, count=len(keys))
        sym = np.fromiter((k[1] for k in keys), dtype=np.int32, count=len(keys))
        dst = np.fromiter((seen[k] for k in keys), dtype=np.int32, count=len(keys))
        return Dfa.from_arrays(alpha, start, final, src, sym, dst)

    @staticmethod
    def from_arrays(alphabet: Sequence[str], start: int, final: np.ndarray, src: np.ndarray,
                    sym: np.ndarray, dst: np.ndarray) -> "Dfa":
        """Build from parallel edge arrays (any order, no duplicates); `alphabet` must be sorted."""
        n = len(final)
        src, sym, dst = np.asarray(src, dtype=np.int64), np.asarray(sym), np.asarray(dst)
        key = src * max(len(alphabet), 1) + sym
        if len(key) and not np.all(key[1:] >= key[:-1]):
            order = np.argsort(key, kind="stable")
            src, sym, dst = src[order], sym[order], dst[order]
        offsets = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(np.bincount(src, minlength=n), out=offsets[1:])
        return Dfa(tuple(alphabet), int(start), final, offsets, sym, dst)

    # ------------------------------------------------------------------ views

    @property
    def n_states(self) -> int:
        return len(self.final)

    @property
    def n_transitions(self) -> int:
        return len(self.targets)

    @cached_property
    def accepting(self) -> frozenset[int]:
        return frozenset(np.flatnonzero(self.final).tolist())

    @cached_property
    def table(self) -> tuple[dict[str, int], ...]:
        """For each state, symbol → target (Python dicts; built once, on first use)."""
        alpha = self.alphabet
        syms = [alpha[i] for i in self.symbols.tolist()]
        dsts = self.targets.tolist()
        off = self.offsets.tolist()
        return tuple(dict(zip(syms[off[q]:off[q + 1]], dsts[off[q]:off[q + 1]]))
                     for q in range(self.n_states))

    def out(self, state: int) -> list[tuple[str, int]]:
        """The transitions leaving `state` as ``(symbol, target)``, by ascending symbol."""
        return list(self.table[state].items())

    def step(self, state: int, symbol: str) -> int | None:
        """The successor of `state` on `symbol`, or None (the implicit dead state)."""
        return self.table[state].get(symbol)

    def edges(self) -> Iterator[tuple[int, str, int]]:
        """Every transition as ``(source, symbol, target)``, by source then symbol."""
        for q, row in enumerate(self.table):
            for sym, dst in row.items():
                yield q, sym, dst

    def to_json(self) -> dict:
        """``{"states", "start", "accepting", "alphabet", "transitions": [[src, symbol, dst], …]}``."""
        return {
            "states": self.n_states,
            "start": self.start,
            "accepting": sorted(self.accepting),
            "alphabet": list(self.alphabet),
            "transitions": [[s, sym, d] for s, sym, d in self.edges()],
        }

    # ------------------------------------------------------------------ equality

    def _key(self) -> tuple:
        return (self.alphabet, self.start, self.final.tobytes(), self.offsets.tobytes(),
                self.symbols.tobytes(), self.targets.tobytes())

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Dfa) and self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def __repr__(self) -> str:
        return (f"Dfa(states={self.n_states}, transitions={self.n_transitions}, "
                f"accepting={len(self.accepting)}, alphabet={len(self.alphabet)})")

    def _repr_svg_(self) -> str | None:
        """The notebook display: the automaton drawn (`dsl.core.automaton_drawing`), up to `SVG_STATES`."""
        if self.n_states > SVG_STATES:
            return None
        return automaton_drawing(self.n_states, self.start, self.accepting, self.edges())


def epsilon_closure(nfa: Nfa, states: Iterable[int]) -> frozenset[int]:
    """The states reachable from `states` by ε-moves alone (including `states`)."""
    succ = nfa.successors
    seen = set(states)
    stack = list(seen)
    while stack:
        q = stack.pop()
        for d in succ[q].get(EPS, ()):
            if d not in seen:
                seen.add(d)
                stack.append(d)
    return frozenset(seen)


def accepts(automaton: "Dfa | Nfa", word: Iterable[str]) -> bool:
    """True when the automaton accepts `word` (a sequence of symbols)."""
    if isinstance(automaton, Nfa):
        current = epsilon_closure(automaton, automaton.starts)
        succ = automaton.successors
        for sym in word:
            nxt = {d for q in current for d in succ[q].get(sym, ())}
            current = epsilon_closure(automaton, nxt)
            if not current:
                return False
        return bool(current & automaton.accepting)
    table = automaton.table
    q: int | None = automaton.start
    for sym in word:
        q = table[q].get(sym)
        if q is None:
            return False
    return bool(automaton.final[q])


def dfa_to_nfa(dfa: Dfa) -> Nfa:
    """The same automaton seen as an `Nfa` (one start state, no ε)."""
    return Nfa(dfa.n_states, dfa.alphabet, frozenset({dfa.start}), dfa.accepting, tuple(dfa.edges()))
