"""An ``automaton`` declaration → its minimum DFA, once (`dsl.learn.automaton_dfa`): the strings, the
demonstrations file and the regex forms, against the seed's pipeline written out in the test, and the same DFA
for `mgc simulate`, `mgc verify` and `mgc demo` (seed 001, Section V)."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dsl
from dsl.automata import Dfa, equivalent, from_strings, minimize, parse_regex, thompson, words
from dsl.core import AutomatonDecl, MgError, Span
from dsl.learn import automaton_dfa, automaton_strings, read_demonstrations
from grammars import __file__ as grammars_init
from mgc.cli import main

GRAMMARS = Path(grammars_init).parent
FIG8_FILE = GRAMMARS / "demos" / "fig8.txt"
ASSEMBLY = GRAMMARS / "assembly.mg"


def _same(a: Dfa, b: Dfa) -> bool:
    """Equal as canonical DFAs (the same numbered graph, `Dfa.__eq__`), hence the same language."""
    return a == b and equivalent(a, b)[0]


def test_section_V_the_three_forms_of_fig8_give_one_minimum_dfa():
    domain = dsl.load(str(ASSEMBLY))
    strings, learned = domain.automaton_map["fig8"], domain.automaton_map["fig8_learned"]
    dfa = automaton_dfa(strings)
    assert (dfa.n_states, dfa.n_transitions, len(dfa.accepting)) == (11, 12, 1)   # Fig. 11
    assert _same(automaton_dfa(learned), dfa)
    assert _same(dfa, from_strings(read_demonstrations(FIG8_FILE)))
    assert set(words(dfa, 12)) == set(automaton_strings(strings)) == set(automaton_strings(learned))


def test_a_regex_declaration_is_thompson_then_minimize_by_the_method_asked():
    decl = dsl.load(str(ASSEMBLY)).automaton_map["first_and_last"]
    span = decl.regex_span or decl.span
    expected = minimize(thompson(parse_regex(decl.regex, span.file, span.line, span.column)), method="hopcroft")
    assert _same(automaton_dfa(decl), expected)
    assert _same(automaton_dfa(decl, method="brzozowski"), expected)   # the seed's algorithm, the same DFA
    with pytest.raises(ValueError):
        automaton_strings(decl)                                         # a regex lists no strings


def test_a_relative_demonstrations_path_is_resolved_under_base_dir(tmp_path, monkeypatch):
    shutil.copy(FIG8_FILE, tmp_path / "fig8.txt")
    monkeypatch.chdir(tmp_path.parent)                                 # "fig8.txt" does not exist here
    decl = AutomatonDecl("built_by_hand", "file", path="fig8.txt")
    assert _same(automaton_dfa(decl, base_dir=tmp_path), from_strings(read_demonstrations(FIG8_FILE)))
    absolute = AutomatonDecl("absolute", "file", path=str(FIG8_FILE))
    assert _same(automaton_dfa(absolute, base_dir=tmp_path / "elsewhere"), automaton_dfa(decl, tmp_path))


def test_a_bad_regex_is_an_error_at_its_place_and_a_missing_file_names_the_file(tmp_path):
    bad = AutomatonDecl("a", "regex", regex="x (y", regex_span=Span("task.mg", 3, 5, 3, 9))
    with pytest.raises(MgError) as err:
        automaton_dfa(bad)
    d = err.value.diagnostics[0]
    assert (d.span.file, d.span.line) == ("task.mg", 3)
    with pytest.raises(MgError) as err:
        automaton_dfa(AutomatonDecl("b", "file", path="no_such_demos.txt"), base_dir=tmp_path)
    d = err.value.diagnostics[0]
    assert d.code == "E540" and d.span.file == str(tmp_path / "no_such_demos.txt") and "no such file" in d.message


SYMBOLS = st.sampled_from(["a", "b", "c"])
STRINGS = st.lists(st.lists(SYMBOLS, max_size=5).map(tuple), min_size=1, max_size=6).map(tuple)


@settings(max_examples=60, deadline=None)
@given(STRINGS)
def test_strings_and_their_regex_give_the_same_dfa(strings):
    as_strings = automaton_dfa(AutomatonDecl("s", "strings", strings=strings))
    regex = " | ".join("(" + (" ".join(w) or "eps") + ")" for w in strings)
    as_regex = automaton_dfa(AutomatonDecl("r", "regex", regex=regex))
    assert _same(as_strings, as_regex)
    assert set(words(as_strings, 6)) == set(strings)


def test_verify_and_simulate_run_the_declaration_s_dfa(capsys):
    """The glue lives once: verify's minimum-DFA stage and the string `mgc simulate` runs both come from it."""
    from verify.automata import stage
    from verify.context import Context, VerifyOptions

    domain = dsl.load(str(ASSEMBLY))
    ctx = Context(domain, VerifyOptions())
    for decl in domain.automata:
        assert _same(stage(decl, "min", ctx), automaton_dfa(decl, ASSEMBLY.parent))
    first = next(iter(words(automaton_dfa(domain.automata[0]), 256, 1)))
    assert main(["simulate", str(ASSEMBLY), "--format", "json"]) == 0
    assert tuple(json.loads(capsys.readouterr().out)["string"]) == tuple(first)
