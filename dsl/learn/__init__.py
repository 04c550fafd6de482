"""Learning task automata from demonstrations (seed 001, Section V, and its future work).

Reading
    ``read_sample(path, negative=None) -> Sample``     text (Fig. 8's format) or JSON, located errors
    ``read_demonstrations(path) -> tuple[Word, ...]``  the positive demonstrations only
    ``parse_demonstrations(text, path) -> Sample``

The seed's pipeline, every stage available
    ``union_regex(strings) -> Regex`` → ``thompson`` → ``determinize`` → ``minimize``;
    ``seed_stages(strings, method) -> SeedStages(regex, nfa, subset, minimal)``

Learning and generalizing
    ``learn(sample, method="acyclic"|"hopcroft"|"brzozowski"|"ktails"|"rpni"|"edsm"|"repetition") -> Learned``
    ``k_tails(positive, k)``, ``rpni(positive, negative)``, ``edsm(positive, negative)``,
    ``repetitions(positive) -> Regex``; a `Generalization` lists the new strings each admits.

Writing
    ``automaton_block(name, dfa)`` / ``mg_document(name, dfa, …)``: `.mg` source text.

Reading back
    ``automaton_dfa(decl, base_dir=None, method="hopcroft") -> Dfa``: an ``automaton`` declaration's minimum
    DFA (what `mgc simulate`, `mgc verify` and `mgc demo` run), ``automaton_strings(decl, base_dir)``.

Public names:

- `GENERALIZING`: the learning methods that may accept strings beyond the sample
- `Generalization`: What a generalization admits beyond the demonstrations, up to strings of length `bound`
- `Learned`: The learned automaton (canonical trim minimal DFA), with the seed stages when they were built
- `MAX_LISTED_STRINGS`: A finite language with more strings than this is written as a regular expression instead
- `METHODS`: every learning method `learn` accepts
- `REPORT_LIMIT`: Most new strings a generalization report lists (their total number is always exact)
- `Sample`: Positive (and optionally negative) demonstrations, each with the span of its line
- `SeedStages`: Every stage of seed 001's pipeline for one set of strings (`subset` None when it was not built)
- `automaton_block`: The ``automaton NAME strings …`` or ``automaton NAME regex …`` declaration for `dfa`
- `automaton_dfa`: The canonical trim minimal DFA of an ``automaton`` declaration (strings, demonstrations, regex)
- `automaton_strings`: The strings of a ``strings`` declaration, or the demonstrations of a ``learned from`` one
- `count_words`: The exact number of accepted strings of length ≤ `max_length` (dynamic programming over lengths)
- `edsm`: blue-fringe evidence-driven state merging (EDSM)
- `generalization`: The strings of length ≤ `bound` that `learned` accepts and `demonstrations` does not
- `is_valid_name`: whether `name` can follow ``automaton`` in a `.mg` file
- `k_tails`: Merge prefix-tree states with equal k-tails
- `learn`: Learn the canonical trim minimal DFA from `sample` by `method` (see the module docstring)
- `mg_document`: A complete `.mg` file holding the automaton, with a comment saying where it came from
- `parse_demonstrations`: Demonstrations from text (or JSON when it starts with ``[`` or ``{``)
- `prefix_tree`: Nodes numbered in length-lexicographic order of their prefixes (breadth first by sorted symbol)
- `read_demonstrations`: The positive demonstrations of a file, each a tuple of symbols (the verifier's entry point)
- `read_sample`: Read a file of demonstrations (and optionally a file of negative ones)
- `repetition_regex`: `word` with every back-to-back run (≥ `min_repeats` copies of a block ≤ `max_block` long) as ``+``
- `repetitions`: The union of the demonstrations with their repetitions generalized
- `rpni`: RPNI state merging from positive and negative strings
- `seed_stages`: Regex, Thompson NFA, subset-construction DFA and minimum DFA (by `method`)
- `union_regex`: Section V.A: the union regex of the demonstration strings
"""
from __future__ import annotations

from .declaration import automaton_dfa, automaton_strings
from .demos import parse_demonstrations, read_demonstrations, read_sample, Sample
from .merging import edsm, k_tails, prefix_tree, rpni
from .mgfile import automaton_block, is_valid_name, MAX_LISTED_STRINGS, mg_document
from .pipeline import (count_words, Generalization, generalization, GENERALIZING, learn, Learned, METHODS,
    REPORT_LIMIT, seed_stages, SeedStages, union_regex)
from .repetition import repetition_regex, repetitions

__all__ = [
    "automaton_block", "automaton_dfa", "automaton_strings", "count_words", "edsm", "Generalization",
    "generalization", "GENERALIZING",
    "is_valid_name", "k_tails", "learn", "Learned", "MAX_LISTED_STRINGS", "METHODS", "mg_document",
    "parse_demonstrations", "prefix_tree", "read_demonstrations", "read_sample", "repetition_regex",
    "repetitions", "REPORT_LIMIT", "rpni", "Sample", "seed_stages", "SeedStages", "union_regex",
]
