"""Tokenization of operator commands against a lexicon (seed 000, Section III.A).

Case-insensitive longest match of (multi-word) lexicon phrases: "Move to the block" → ``move to`` ``the``
``block`` when ``move to`` is a phrase. ``,`` and ``;`` are tokens (a lexicon may give them categories, as
sequence markers like ``then``); every other punctuation character is ignored. A word that starts no lexicon
phrase is an error located at its column, with the nearest lexicon phrases (`dsl.core.nearest`) as suggestions.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Iterable

from dsl.core import Diagnostic, MgError, Span, error, nearest

WORD = re.compile(r"\w+(?:['’-]\w+)*|[,;]")
"""A word (letters, digits, underscores, inner apostrophes and hyphens) or one of the token punctuations."""

COMMAND_FILE = "<command>"
"""The file name of spans located in the command text."""


@dataclass(frozen=True)
class Word:
    text: str
    column: int
    end_column: int


@dataclass(frozen=True)
class Token:
    """One lexicon phrase as it occurs in the command: `phrase` is the lexicon key, `text` as typed."""

    index: int
    phrase: str
    text: str
    column: int
    end_column: int

    def span(self, file: str = COMMAND_FILE) -> Span:
        return Span(file, 1, self.column, 1, self.end_column)

    def to_json(self) -> dict:
        return {"text": self.text, "phrase": self.phrase, "column": self.column, "end_column": self.end_column}


def split_words(text: str) -> list[Word]:
    """Words and ``,``/``;`` of a one-line command with 1-based code-point columns (end exclusive)."""
    return [Word(m.group(0), m.start() + 1, m.end() + 1) for m in WORD.finditer(text)]


def tokenize(text: str, phrases: Iterable[tuple[str, ...]], file: str = COMMAND_FILE) -> tuple[Token, ...]:
    """Longest-match tokens of `text` over lexicon `phrases` (lower-case word tuples); MgError E601 otherwise."""
    table = {tuple(p) for p in phrases}
    longest = max((len(p) for p in table), default=1)
    flat = " ".join(text.splitlines())
    words = split_words(flat)
    lowered = [w.text.lower() for w in words]
    tokens: list[Token] = []
    problems: list[Diagnostic] = []
    i = 0
    while i < len(words):
        for k in range(min(longest, len(words) - i), 0, -1):
            if tuple(lowered[i:i + k]) in table:
                first, last = words[i], words[i + k - 1]
                tokens.append(Token(len(tokens), " ".join(lowered[i:i + k]),
                                    flat[first.column - 1:last.end_column - 1], first.column, last.end_column))
                i += k
                break
        else:
            problems.append(_unknown(words[i], lowered[i:], table, file))
            i += 1
    if problems:
        raise MgError(problems)
    if not tokens:
        raise MgError(error("E600", "empty command: no words to parse", Span(file, 1, 1, 1, 1)))
    return tuple(tokens)


def _unknown(word: Word, rest: list[str], table: set[tuple[str, ...]], file: str) -> Diagnostic:
    phrases = sorted(" ".join(p) for p in table)
    close = nearest(word.text.lower(), phrases, n=3)
    starting = [p for p in phrases if p.split(" ")[0] == rest[0]]
    suggestions = list(dict.fromkeys(starting + close))[:4]
    notes = (f"did you mean: {', '.join(repr(s) for s in suggestions)}?",) if suggestions else ()
    message = (f"unknown word '{word.text}'" if not starting
               else f"'{word.text}' is not a complete lexicon phrase here")
    return error("E601", message, Span(file, 1, word.column, 1, word.end_column), *notes)
