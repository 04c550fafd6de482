"""Did-you-mean: the names nearest to a misspelled one, shared by the checker, the CCG command parser, the
command line and the language server's quick fixes.

Nearness is difflib's ratio (matching blocks over length) on lower-cased names, so ``SERACH`` finds
``SEARCH`` and ``locatd`` finds ``located``; a case-only difference is the nearest of all.

    >>> nearest("SERACH", ["GO_TO", "SEARCH", "MOVE_HAND_TO"])
    ['SEARCH']
    >>> did_you_mean("locatd", ["near", "located", "lifted"])
    "did you mean 'located'?"
    >>> did_you_mean("zzz", ["near"]) is None
    True
    >>> suggestions("did you mean 'SEARCH', 'SEARCH_ALL' or 'REACH'?")
    ['SEARCH', 'SEARCH_ALL', 'REACH']
"""
from __future__ import annotations

import difflib
import re
from typing import Iterable

SUGGESTION_CUTOFF = 0.6
"""Least difflib ratio for a name to be suggested: below it the suggestions are noise."""


def nearest(word: str, candidates: Iterable[str], n: int = 3, cutoff: float = SUGGESTION_CUTOFF) -> list[str]:
    """Up to `n` of `candidates` nearest to `word` (best first, `word` itself excluded), compared without case."""
    by_lower: dict[str, list[str]] = {}
    for c in candidates:
        if c != word:
            by_lower.setdefault(c.lower(), []).append(c)
    exact = by_lower.pop(word.lower(), [])
    close = difflib.get_close_matches(word.lower(), list(by_lower), n=n, cutoff=cutoff)
    return (exact + [c for low in close for c in by_lower[low]])[:n]


def did_you_mean(word: str, candidates: Iterable[str], n: int = 3) -> str | None:
    """A note ``did you mean 'X'?`` (or ``'X', 'Y' or 'Z'``) for a misspelled `word`, or None when nothing is
    near."""
    found = nearest(word, candidates, n)
    if not found:
        return None
    shown = [f"'{c}'" for c in found]
    text = shown[0] if len(shown) == 1 else ", ".join(shown[:-1]) + " or " + shown[-1]
    return f"did you mean {text}?"


_QUOTED = re.compile(r"'([^']*)'")


def suggestions(note: str) -> list[str]:
    """The names a `did_you_mean` note suggests (empty for any other note): for quick fixes in editors."""
    if not note.startswith("did you mean "):
        return []
    return _QUOTED.findall(note)
