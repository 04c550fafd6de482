"""Jupyter users get short reprs and rich displays (issue 21): a Domain, automata, plans and recognition
reports print in one line and show as HTML or SVG."""
from __future__ import annotations

import dsl
import grammars
from dsl.automata import from_strings, thompson, word_regex
from dsl.htn import plan, task_network
from dsl.core import TaskInstance
from dsl.recognize import Recognizer


def test_domain_repr_is_one_short_line_and_its_html_lists_the_declarations():
    domain = dsl.load(str(grammars.path("pick_up.mg")))
    text = repr(domain)
    assert len(text) < 200 and "\n" not in text
    assert text.startswith("<Domain pick_up (") and "5 operators" in text and "21 lexicon" in text
    html = domain._repr_html_()
    assert "GO_TO" in html and "pick_up" in html and "<table>" in html and len(html) < 5000


def test_automata_reprs_and_drawings():
    dfa = from_strings([("a", "b"), ("a", "c")])
    assert repr(dfa) == "Dfa(states=3, transitions=3, accepting=1, alphabet=3)"
    assert dfa._repr_svg_().startswith("<svg") and dfa._repr_svg_().count("<circle") == 4
    nfa = thompson(word_regex(("a", "b")))
    assert repr(nfa).startswith("Nfa(states=") and len(repr(nfa)) < 120
    assert nfa._repr_svg_().startswith("<svg")


def test_plan_and_recognition_report_reprs():
    domain = dsl.load(str(grammars.path("pick_up.mg")))
    found = plan(domain, task_network(domain, [TaskInstance("pick_up", ("block1",))]))
    assert repr(found) == ("<Plan: 5 actions, verified: GO_TO(block1), SEARCH(block1), MOVE_HAND_TO(block1), "
                           "CLOSE_FINGERS(block1), …>")
    assert found._repr_html_().count("<li>") == 5
    reports = Recognizer(domain).run(["GO_TO(block1)", "SEARCH(block1)"])
    text = repr(reports[-1])
    assert text.startswith("<Report ") and "SEARCH(block1)" in text and len(text) < 300 and "\n" not in text
    assert "<table>" in reports[-1]._repr_html_()
