"""A supervisor: a DFA that the online parser consults before it consumes a token (MGK's supervised parser).

Tokens outside the supervisor's alphabet are not its business and pass. A token of its alphabet passes only
when the DFA has a transition for it in its current state; otherwise the parser refuses it and stops the arm.
A supervisor is a value: `advance` returns the next one.

>>> from dsl.automata import from_strings
>>> s = Supervisor(from_strings([["a", "b"]]), "spec")
>>> s.allows("b"), s.allows("a"), s.allows("zzz")
(False, True, True)
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

from dsl.automata import Dfa


@dataclass(frozen=True, eq=False)
class Supervisor:
    dfa: Dfa
    name: str = "supervisor"
    state: int | None = None

    def __post_init__(self) -> None:
        if self.state is None:
            object.__setattr__(self, "state", self.dfa.start)

    def supervises(self, token: str) -> bool:
        return token in self._alphabet

    @cached_property
    def _alphabet(self) -> frozenset[str]:
        return frozenset(self.dfa.alphabet)

    def allows(self, token: str) -> bool:
        """True when `token` is not supervised or the DFA moves on it from the current state."""
        return not self.supervises(token) or token in self.dfa.table[self.state]

    def allowed(self) -> tuple[str, ...]:
        """The supervised tokens allowed now, sorted."""
        return tuple(sorted(self.dfa.table[self.state]))

    def advance(self, token: str) -> "Supervisor":
        """The supervisor after `token` (unchanged for unsupervised tokens); ValueError if it is refused."""
        if not self.supervises(token):
            return self
        table = self.dfa.table[self.state]
        if token not in table:
            raise ValueError(f"supervisor {self.name} refuses {token!r} in state {self.state}")
        return Supervisor(self.dfa, self.name, table[token])

    @property
    def accepting(self) -> bool:
        return self.state in self.dfa.accepting
