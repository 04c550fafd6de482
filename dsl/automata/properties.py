"""Structural properties of automata: trim, complete, minimal (of a `Dfa`), deterministic (of an `Nfa`)."""
from __future__ import annotations

import numpy as np

from dsl.automata.fa import EPS, Dfa, Nfa
from dsl.automata.minimization import canonical, hopcroft


def is_trim(dfa: Dfa) -> bool:
    """Every state reachable from the start and (but the start) able to reach acceptance; no dead state."""
    return canonical(dfa).n_states == dfa.n_states


def is_complete(dfa: Dfa, alphabet=()) -> bool:
    """Every state has a move on every symbol of the alphabet (with `alphabet` added)."""
    k = len(set(dfa.alphabet) | set(alphabet))
    return bool(np.all(np.diff(dfa.offsets) == k))


def is_minimal(dfa: Dfa) -> bool:
    """No smaller partial DFA has the same language (the trim minimal DFA has as many states)."""
    return hopcroft(dfa).n_states == canonical(dfa).n_states == dfa.n_states


def is_deterministic(nfa: Nfa) -> bool:
    """One start state, no ε-move and at most one move per state and symbol."""
    if len(nfa.starts) != 1:
        return False
    seen = set()
    for q, s, _ in nfa.transitions:
        if s is EPS or (q, s) in seen:
            return False
        seen.add((q, s))
    return True
