"""An ``automaton`` declaration of a `.mg` file turned into its language: the strings it lists or learns
from, and its minimum DFA — the one function `mgc simulate`, `mgc verify` and `mgc demo` share.

A declaration (`dsl.core.AutomatonDecl`) gives its language as inline strings, as a file of demonstrations
(``automaton A learned from "demos.txt"``, read by `read_demonstrations`), or as a regular expression.
Strings become the canonical trim minimal DFA directly (the minimal acyclic construction,
`dsl.automata.from_strings`); a regular expression goes through the seed's pipeline (Thompson's NFA, then
`dsl.automata.minimize` by `method`). Both constructions give the same canonical DFA for the same language.
"""
from __future__ import annotations

from pathlib import Path

from dsl.automata import Dfa, Word, from_strings, minimize, parse_regex, thompson
from dsl.core import AutomatonDecl

from dsl.learn.demos import read_demonstrations


def automaton_strings(decl: AutomatonDecl, base_dir: str | Path | None = None) -> tuple[Word, ...]:
    """The strings of a ``strings`` declaration, or the positive demonstrations of a ``learned from`` one
    (its file read, `MgError` with the file's location when it cannot be); a regex declaration has none to
    list (`ValueError`). The file is the declaration's path as written (the checker has already resolved it
    against the `.mg` file's folder), or — when that does not exist and is relative, as in a declaration built
    by hand — that path under `base_dir`.

    >>> from dsl.core import AutomatonDecl
    >>> automaton_strings(AutomatonDecl("a", "strings", strings=(("x", "y"),)))
    (('x', 'y'),)
    """
    if decl.source == "strings":
        return tuple(tuple(w) for w in decl.strings)
    if decl.source == "file":
        path = Path(decl.path or "")
        if base_dir is not None and not path.is_absolute() and not path.exists():
            path = Path(base_dir) / path
        return tuple(tuple(w) for w in read_demonstrations(path))
    raise ValueError(f"automaton {decl.name} is a regular expression, not strings")


def automaton_dfa(decl: AutomatonDecl, base_dir: str | Path | None = None, method: str = "hopcroft") -> Dfa:
    """The canonical trim minimal DFA of an automaton declaration: its strings (or demonstrations) by the
    minimal acyclic construction, its regular expression by Thompson's NFA minimized by `method`
    (``"hopcroft"``, the default, or ``"brzozowski"``, the seed's). `base_dir` resolves a relative
    demonstrations path (`automaton_strings`); a bad regex or an unreadable file is an `MgError` at its place.

    >>> from dsl.core import AutomatonDecl
    >>> dfa = automaton_dfa(AutomatonDecl("a", "regex", regex="x y*"))
    >>> dfa.n_states, sorted(dfa.alphabet)
    (2, ['x', 'y'])
    """
    if decl.source != "regex":
        return from_strings(automaton_strings(decl, base_dir))
    span = decl.regex_span or decl.span
    return minimize(thompson(parse_regex(decl.regex or "", span.file, span.line, span.column)), method=method)
