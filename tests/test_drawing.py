"""dsl.core.drawing and verify.drawing: every report has a picture of its automata, with or without Graphviz (a stand-in `dot` made
here plays the installed one), and the built-in drawing's labels never overlap one another or a state."""
from __future__ import annotations

import itertools
import os
import stat

from hypothesis import given, settings
from hypothesis import strategies as st

import grammars
from dsl.automata import from_strings
from dsl.learn import read_demonstrations
from dsl.core import automaton_drawing as draw_svg, automaton_layout as drawing_layout
from verify import automaton_svg


def _no_overlaps(lay) -> None:
    boxes = [lab.box for lab in lay.labels]
    for a, b in itertools.combinations(boxes, 2):
        assert not a.overlaps(b), (a, b)
    for lab in lay.labels:
        for x, y in lay.states.values():
            assert not (lab.box.x0 < x < lab.box.x1 and lab.box.y0 < y < lab.box.y1), lab
        assert lay.x0 <= lab.box.x0 and lab.box.x1 <= lay.x0 + lay.width
        assert lay.y0 <= lab.box.y0 and lab.box.y1 <= lay.y0 + lay.height


def test_section_V_fig11_dfa_is_drawn_with_no_label_over_another():
    dfa = from_strings(read_demonstrations(str(grammars.path("demos", "fig8.txt"))))
    lay = drawing_layout(dfa.n_states, dfa.start, dfa.accepting, dfa.edges())
    assert len(lay.states) == 11 and len(lay.labels) == 12
    _no_overlaps(lay)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 9).flatmap(lambda n: st.tuples(
    st.just(n), st.lists(st.tuples(st.integers(0, n - 1), st.sampled_from(["a", "bb", "1.0-0→0.0-0", "x<y&z"]),
                                   st.integers(0, n - 1)), max_size=25))))
def test_random_automata_have_no_overlapping_labels(case):
    n, edges = case
    edges = list({(s, sym): (s, sym, d) for s, sym, d in edges}.values())
    lay = drawing_layout(n, 0, {n - 1}, edges)
    _no_overlaps(lay)
    svg = draw_svg(n, 0, {n - 1}, edges)
    assert svg.count('class="label"') == len({(s, d) for s, _, d in edges})
    assert "x<y" not in svg  # labels escaped


def test_graphviz_is_used_when_installed_and_the_builtin_drawing_otherwise(tmp_path, monkeypatch):
    fake = tmp_path / "dot"
    fake.write_text("#!/bin/sh\ncat >/dev/null\necho '<?xml version=\"1.0\"?>'\necho '<svg id=\"graphviz\"></svg>'\n")
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    edges = [(0, "a", 1)]
    monkeypatch.setenv("PATH", str(tmp_path))
    assert automaton_svg(2, 0, {1}, edges, dot_text="digraph{}") == '<svg id="graphviz"></svg>\n'
    assert 'class="dfa"' in automaton_svg(2, 0, {1}, edges, dot_text="digraph{}", graphviz=False)
    fake.write_text("#!/bin/sh\nexit 3\n")  # a failing dot falls back too
    assert 'class="dfa"' in automaton_svg(2, 0, {1}, edges, dot_text="digraph{}")
    monkeypatch.setenv("PATH", os.devnull)
    assert 'class="dfa"' in automaton_svg(2, 0, {1}, edges, dot_text="digraph{}")
