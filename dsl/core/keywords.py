"""The reserved words of the `.mg` language that start a top-level declaration: the front end resynchronises at
each of them, and every writer of `.mg` names (HDDL import, learned automata) keeps clear of them."""
from __future__ import annotations

DECLARATION_KEYWORDS = ("domain", "types", "objects", "predicates", "init", "operator", "task", "method",
                        "categories", "raisable", "lexicon", "recognize", "affordance", "automaton", "grammar",
                        "check")
"""Reserved words that start a top-level declaration; the parser resynchronises at each of them."""
