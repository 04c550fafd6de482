"""The compiled domain: a checked `Domain` as the JSON document ``mgc compile`` writes (operators, methods,
lexicon with λ-terms, recognition lexicon, automata, grammars; docs/cli.md).

Public names:

- `domain_to_json`: The JSON document of a checked Domain (key order is stable)
"""
from __future__ import annotations

from .serialize import domain_to_json

__all__ = ["domain_to_json"]
