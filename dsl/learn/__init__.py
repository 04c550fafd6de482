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
"""
from __future__ import annotations

from dsl.learn.demos import Sample, parse_demonstrations, read_demonstrations, read_sample
from dsl.learn.merging import edsm, k_tails, prefix_tree, rpni
from dsl.learn.mgfile import MAX_LISTED_STRINGS, automaton_block, is_valid_name, mg_document
from dsl.learn.pipeline import (GENERALIZING, METHODS, REPORT_LIMIT, Generalization, Learned, SeedStages, count_words,
                       generalization, learn, seed_stages, union_regex)
from dsl.learn.repetition import repetition_regex, repetitions

__all__ = [
    "GENERALIZING", "Generalization", "Learned", "MAX_LISTED_STRINGS", "METHODS", "REPORT_LIMIT", "Sample",
    "SeedStages", "automaton_block", "count_words", "edsm", "generalization", "is_valid_name", "k_tails", "learn", "mg_document",
    "parse_demonstrations", "prefix_tree", "read_demonstrations", "read_sample", "repetition_regex",
    "repetitions", "rpni", "seed_stages", "union_regex",
]
