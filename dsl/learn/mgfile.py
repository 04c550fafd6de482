"""Writing a learned automaton as `.mg` source: an ``automaton`` block (docs/language.md).

A finite language is written as ``strings`` (one bracketed list per accepted string, in length-then-
lexicographic order), so the file reads like Fig. 8; an infinite one as a ``regex`` obtained by state
elimination. Every symbol is quoted, so no symbol can be read as a keyword. The CLI writes the text
atomically (`mgc.output.atomic_write`).
"""
from __future__ import annotations

from dsl.automata import Dfa, format_regex, is_finite, to_regex, words
from dsl.automata import longest_word_length
from dsl.automata import MAX_REGEX_SIZE
from dsl.automata import IDENT, format_symbol

RESERVED_NAMES = frozenset({"strings", "learned", "from", "regex", "eps"})
"""Words after ``automaton NAME`` that would read as part of the declaration (with the declaration keywords)."""

MAX_LISTED_STRINGS = 100_000
"""A finite language with more strings than this is written as a regular expression instead."""


def automaton_block(name: str, dfa: Dfa, form: str = "auto", max_regex_size: int = MAX_REGEX_SIZE,
                    strings=None) -> str:
    """The ``automaton NAME strings …`` or ``automaton NAME regex …`` declaration for `dfa`.

    `form` is ``"strings"``, ``"regex"`` or ``"auto"`` (strings when finite and not too many);
    `max_regex_size` bounds state elimination (`LimitExceeded`, E512). `strings`, when given, is the
    language of `dfa` already known as a set of words (the demonstrations, for an exact method): it is
    written sorted, without enumerating the automaton.
    """
    if not is_valid_name(name):
        raise ValueError(f"automaton name {name!r} is not an identifier or is a keyword")
    if strings is not None and form != "regex":
        return _strings_block(name, sorted(set(map(tuple, strings)), key=lambda w: (len(w), w)))
    listed = None
    if form != "regex" and is_finite(dfa):
        longest = longest_word_length(dfa) or 0
        listed = list(words(dfa, longest, MAX_LISTED_STRINGS + 1))
        if len(listed) > MAX_LISTED_STRINGS and form == "auto":
            listed = None
    if form == "strings" and listed is None:
        raise ValueError("an infinite language cannot be written as strings")
    if listed is not None:
        return _strings_block(name, listed)
    text = format_regex(to_regex(dfa, max_size=max_regex_size), quote_all=True)
    if text == "∅":  # the empty language: a strings block with no string
        return f"automaton {name} strings\n"
    return f"automaton {name} regex {text}\n"


def _strings_block(name: str, listed) -> str:
    lines = [f"automaton {name} strings"]
    lines.extend("  [" + ", ".join(format_symbol(s, quote_all=True) for s in w) + "]" for w in listed)
    return "\n".join(lines) + "\n"


def is_valid_name(name: str) -> bool:
    """True when `name` can follow ``automaton``: an identifier and not a keyword of the language."""
    from dsl.core import DECLARATION_KEYWORDS
    return bool(IDENT.match(name)) and name not in RESERVED_NAMES and name not in DECLARATION_KEYWORDS


def mg_document(name: str, dfa: Dfa, source: str = "", method: str = "", form: str = "auto",
                max_regex_size: int = MAX_REGEX_SIZE, strings=None) -> str:
    """A complete `.mg` file holding the automaton, with a comment saying where it came from."""
    header = [f"# learned by `mgc learn`{f' from {source}' if source else ''}"
              f"{f' (method {method})' if method else ''}: trim minimum DFA of {dfa.n_states} states, "
              f"{dfa.n_transitions} transitions, {len(dfa.accepting)} accepting"]
    return "\n".join(header) + "\n" + automaton_block(name, dfa, form, max_regex_size, strings)
