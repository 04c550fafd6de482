"""Learning an automaton from demonstrations: the seed's pipeline and the generalizations beyond it.

Seed 001, Section V: strings → union regular expression R = ⋃σ (V.A) → NFA by McNaughton–Yamada–Thompson
(V.B) → minimum DFA by Brzozowski (V.C). `seed_stages` gives every stage; `learn` picks the method:

=============  ==============================================================================
``acyclic``    minimal acyclic DFA straight from the strings (linear time; the default)
``hopcroft``   regex → NFA → subset construction → Hopcroft
``brzozowski`` regex → NFA → Brzozowski's double reversal (the seed's algorithm)
``ktails``     state merging by k-tails (positive demonstrations; `k`)
``rpni``       RPNI red-blue merging (negative demonstrations keep it from over-generalizing)
``edsm``       evidence-driven state merging
``repetition`` back-to-back repeated blocks become one-or-more
=============  ==============================================================================

The first three accept exactly the demonstrations. The others generalize, and the result says exactly
which new strings they admit: every accepted string up to a length bound that no demonstration is,
with their exact number (`Generalization`).
"""
from __future__ import annotations

from dataclasses import dataclass

from dsl.automata import (Dfa, Nfa, Regex, determinize, difference, from_strings, minimize, thompson, word_regex,
                        words)
from dsl.automata import MAX_SUBSET_STATES
from dsl.automata import Word
from dsl.automata import regex_union
from dsl.core import MgError, Span, error
from dsl.learn.demos import Sample
from dsl.learn.merging import edsm, k_tails, rpni
from dsl.learn.repetition import repetitions

METHODS = ("acyclic", "hopcroft", "brzozowski", "ktails", "rpni", "edsm", "repetition")
GENERALIZING = ("ktails", "rpni", "edsm", "repetition")

REPORT_LIMIT = 50
"""Most new strings a generalization report lists (their total number is always exact)."""


@dataclass(frozen=True)
class SeedStages:
    """Every stage of seed 001's pipeline for one set of strings (`subset` None when it was not built)."""

    regex: Regex
    nfa: Nfa
    subset: Dfa | None
    minimal: Dfa


@dataclass(frozen=True)
class Generalization:
    """What a generalization admits beyond the demonstrations, up to strings of length `bound`."""

    bound: int
    count: int
    admitted: tuple[Word, ...]

    @property
    def complete(self) -> bool:
        """True when `admitted` lists every new string up to the bound."""
        return self.count == len(self.admitted)

    def to_json(self) -> dict:
        return {"bound": self.bound, "count": self.count, "complete": self.complete,
                "admitted": [list(w) for w in self.admitted]}


@dataclass(frozen=True)
class Learned:
    """The learned automaton (canonical trim minimal DFA), with the seed stages when they were built."""

    method: str
    dfa: Dfa
    sample: Sample
    stages: SeedStages | None = None
    generalization: Generalization | None = None


def union_regex(strings) -> Regex:
    """Section V.A: the union of the demonstrations as a regular expression."""
    return regex_union(*(word_regex(w) for w in dict.fromkeys(tuple(w) for w in strings)))


def seed_stages(strings, method: str = "brzozowski", max_states: int = MAX_SUBSET_STATES) -> SeedStages:
    """Regex, Thompson NFA, subset-construction DFA and minimum DFA (by `method`)."""
    regex = union_regex(strings)
    nfa = thompson(regex)
    subset = determinize(nfa, max_states=max_states)
    minimal = minimize(nfa if method == "brzozowski" else subset, method=method, max_states=max_states)
    return SeedStages(regex, nfa, subset, minimal)


def count_words(dfa: Dfa, max_length: int) -> int:
    """The exact number of accepted strings of length ≤ `max_length` (dynamic programming over lengths)."""
    table = dfa.table
    ways = {dfa.start: 1}
    total = 0
    for length in range(max_length + 1):
        total += sum(c for q, c in ways.items() if dfa.final[q])
        if length == max_length:
            break
        nxt: dict[int, int] = {}
        for q, c in ways.items():
            for d in table[q].values():
                nxt[d] = nxt.get(d, 0) + c
        ways = nxt
    return total


def generalization(learned: Dfa, demonstrations: Dfa, bound: int, limit: int = REPORT_LIMIT) -> Generalization:
    """The strings of length ≤ `bound` that `learned` accepts and `demonstrations` does not."""
    new = difference(learned, demonstrations, minimal=False)
    return Generalization(bound, count_words(new, bound), tuple(words(new, bound, limit)))


def learn(sample: Sample, method: str = "acyclic", *, k: int = 2, max_states: int = MAX_SUBSET_STATES,
          stages: bool = False, report_length: int | None = None, report_limit: int = REPORT_LIMIT) -> Learned:
    """Learn the canonical trim minimal DFA from `sample` by `method` (see the module docstring).

    With `stages` the seed pipeline's regex, NFA and subset DFA are built too (they are for the
    ``hopcroft`` and ``brzozowski`` methods anyway). Generalizing methods report the new strings up to
    `report_length` (default: the longest demonstration plus two).
    """
    if method not in METHODS:
        raise ValueError(f"unknown learning method {method!r} ({', '.join(METHODS)})")
    positive = list(dict.fromkeys(sample.positive))
    negative = list(dict.fromkeys(sample.negative))
    clash = set(positive) & set(negative)
    if clash:
        word = min(clash)
        index = sample.negative.index(word)
        span = sample.negative_spans[index] if index < len(sample.negative_spans) else Span.unknown(sample.source)
        raise MgError(error("E545", f"demonstration {' '.join(word) or '-'} is both positive and negative", span))
    if negative and method not in ("rpni", "edsm"):
        raise MgError(error("E546", f"negative demonstrations need --method rpni or edsm, not {method}",
                            Span.unknown(sample.source)))
    alphabet = sample.alphabet
    built = None
    if stages or method in ("hopcroft", "brzozowski"):
        built = seed_stages(positive, "brzozowski" if method == "brzozowski" else "hopcroft", max_states)
    exact = from_strings(positive, alphabet=alphabet)
    if method in ("acyclic", "hopcroft", "brzozowski"):
        dfa = built.minimal if built is not None and method != "acyclic" else exact
        if built is not None and method == "acyclic":
            built = SeedStages(built.regex, built.nfa, built.subset, exact)
        return Learned(method, dfa, sample, built)
    if method == "ktails":
        dfa = k_tails(positive, k, alphabet)
    elif method == "rpni":
        dfa = rpni(positive, negative, alphabet)
    elif method == "edsm":
        dfa = edsm(positive, negative, alphabet)
    else:
        dfa = minimize(determinize(thompson(repetitions(positive), alphabet), max_states=max_states))
    bound = report_length if report_length is not None else max((len(w) for w in positive), default=0) + 2
    return Learned(method, dfa, sample, built, generalization(dfa, exact, bound, report_limit))
