"""HDDL symbols → `.mg` names: case-insensitive look-up, the declaration's spelling, safe and unique.

HDDL symbols are case-insensitive and may contain ``-`` (``city-loc-0``); `.mg` names are
``[A-Za-z_][A-Za-z0-9_]*`` and case-sensitive. Each symbol is looked up by its lower-cased text and written
with the spelling of its declaration, other characters replaced by ``_``; a name that collides with another
of its namespace, or with a `.mg` keyword, gets ``_`` appended. `NameTable.original` maps back, so output
for HDDL tools (the IPC plan format) uses the HDDL spelling.
"""
from __future__ import annotations

import re

from dsl.core import DECLARATION_KEYWORDS

RESERVED = frozenset(DECLARATION_KEYWORDS) | {
    "pre", "add", "del", "vars", "order", "not", "forall", "exists", "tasks", "and", "or", "goals", "strings",
    "learned", "regex", "eps", "from"}
"""Words a `.mg` parser may read as keywords; imported names never take them."""

_BAD = re.compile(r"[^A-Za-z0-9_]")


def safe_name(text: str) -> str:
    """``city-loc-0`` → ``city_loc_0``; a leading digit gets a ``_`` in front."""
    name = _BAD.sub("_", text.lstrip("?")) or "_"
    return "_" + name if name[0].isdigit() else name


class NameTable:
    """One namespace per kind (``type``, ``object``, ``predicate``, ``schema`` for tasks and actions,
    ``method``); a scratch value owned by one import."""

    def __init__(self) -> None:
        self._by_lower: dict[tuple[str, str], str] = {}
        self._used: dict[str, set[str]] = {}
        self.original: dict[tuple[str, str], str] = {}

    def declare(self, kind: str, text: str) -> str:
        key = (kind, text.lower())
        if key in self._by_lower:
            return self._by_lower[key]
        used = self._used.setdefault(kind, set())
        name = safe_name(text)
        while name in used or name in RESERVED:
            name += "_"
        used.add(name)
        self._by_lower[key] = name
        self.original[(kind, name)] = text
        return name

    def get(self, kind: str, text: str) -> str | None:
        return self._by_lower.get((kind, text.lower()))

    def by_lower(self) -> dict[tuple[str, str], str]:
        """``(kind, lower-cased symbol) → .mg name`` for every declared symbol."""
        return dict(self._by_lower)


class VarScope:
    """Variables of one schema: ``?x`` → ``x``, never an object's name, a keyword or another variable's."""

    def __init__(self, taken: set[str], parent: "VarScope | None" = None):
        self._taken = taken
        self._vars: dict[str, tuple[str, str]] = dict(parent._vars) if parent else {}
        self._names: set[str] = set(parent._names) if parent else set()

    def declare(self, text: str, type_name: str) -> str | None:
        """The variable's `.mg` name, None if the scope already has it (a duplicate parameter)."""
        key = text.lower()
        if key in self._vars and key not in getattr(self, "_shadowable", ()):
            return None
        name = safe_name(text)
        while name in self._taken or name in self._names or name in RESERVED:
            name += "_"
        self._names.add(name)
        self._vars[key] = (name, type_name)
        return name

    def get(self, text: str) -> tuple[str, str] | None:
        """``(name, type)`` of a declared variable."""
        return self._vars.get(text.lower())

    def child(self) -> "VarScope":
        """A nested scope (a forall): new variables may reuse outer HDDL names but get fresh `.mg` names."""
        scope = VarScope(self._taken, self)
        scope._shadowable = set(self._vars)
        return scope
