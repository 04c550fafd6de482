"""Seed 001 Section V through every stage and `mgc learn`; generalization by k-tails, RPNI, EDSM, repetition."""
from __future__ import annotations

import io
import itertools
import json
import re
from contextlib import redirect_stdout
from pathlib import Path

import pytest

import dsl
from dsl.automata import accepts, determinize, minimize, parse_regex, thompson, words
from dsl.learn import (Sample, automaton_block, count_words, edsm, k_tails, learn, mg_document, read_sample,
                       repetition_regex, rpni, seed_stages)
from dsl.automata import format_regex
from grammars import __file__ as grammars_init
from mgc.cli import main

FIG8_FILE = Path(grammars_init).parent / "demos" / "fig8.txt"


def _cli(*argv: str) -> tuple[int, str]:
    out = io.StringIO()
    with redirect_stdout(out):
        code = main(list(argv))
    return code, out.getvalue()


def test_section_V_fig8_through_every_stage():
    sample = read_sample(FIG8_FILE)
    stages = seed_stages(sample.positive)
    assert format_regex(stages.regex).count("|") == 2  # V.A: the union of the three strings
    assert all(accepts(stages.nfa, w) for w in sample.positive)  # V.B: MYT NFA
    assert stages.subset.n_states == 16  # the prefix tree: no two strings share a suffix state yet
    results = {m: learn(sample, m).dfa for m in ("acyclic", "hopcroft", "brzozowski")}
    for method, dfa in results.items():  # V.C, Fig. 11: trim, 11 states, 12 transitions
        assert (dfa.n_states, dfa.n_transitions, len(dfa.accepting)) == (11, 12, 1), method
        assert set(words(dfa, 12)) == set(sample.positive), method
    assert results["acyclic"] == results["hopcroft"] == results["brzozowski"] == stages.minimal


def test_section_V_fig8_through_the_cli(tmp_path):
    out_mg, out_dot = tmp_path / "task.mg", tmp_path / "task.dot"
    code, text = _cli("learn", str(FIG8_FILE), "-o", str(out_mg), "--dot", str(out_dot), "--format", "json")
    assert code == 0
    result = json.loads(text)
    assert (result["states"], result["transitions"], result["accepting"]) == (11, 12, 1)
    assert len(result["alphabet"]) == 8 and result["dfa"]["states"] == 11
    assert len(result["dfa"]["transitions"]) == 12
    domain = dsl.load(str(out_mg))  # the written block parses back to the same three strings
    (decl,) = domain.automata
    assert decl.name == "task_automaton" and decl.source == "strings"
    assert set(decl.strings) == set(read_sample(FIG8_FILE).positive)
    assert out_dot.read_text(encoding="utf-8").startswith('digraph "task_automaton"')
    for method in ("hopcroft", "brzozowski"):
        code, text = _cli("learn", str(FIG8_FILE), "--method", method, "--format", "json", "--stage", "nfa")
        result = json.loads(text)
        assert code == 0 and result["states"] == 11 and result["nfa"]["states"] > 11
    code, text = _cli("learn", str(FIG8_FILE), "--stage", "regex", "--format", "json")
    assert parse_regex(json.loads(text)["regex"]) is not None


def test_cli_reports_bad_input_with_a_location(tmp_path, capsys):
    bad = tmp_path / "bad.txt"
    bad.write_text('a b\n"c\n', encoding="utf-8")
    assert main(["learn", str(bad)]) == 1
    assert f"{bad}:2:1: error[E541]" in capsys.readouterr().err
    assert main(["learn", str(tmp_path / "missing.txt")]) == 1
    neg = tmp_path / "neg.txt"
    neg.write_text("a b\n", encoding="utf-8")
    assert main(["learn", str(neg), "--negative", str(neg), "--method", "rpni"]) == 1  # E545: contradiction
    assert "E545" in capsys.readouterr().err
    assert main(["learn", str(neg), "--negative", str(neg)]) == 1  # E546: negatives need rpni or edsm
    assert main(["learn", str(neg), "--name", "check"]) == 1  # E547: a keyword cannot name the automaton


# ----------------------------------------------------------------------------------------------- Tomita

def _tomita3(w: str) -> bool:
    runs = [(k, len(list(g))) for k, g in itertools.groupby(w)]
    return not any(a == "1" and n % 2 and m % 2 for (a, n), (_, m) in zip(runs, runs[1:]))


TOMITA = {
    1: (lambda w: "0" not in w, '"1"*'),
    2: (lambda w: w == "10" * (len(w) // 2), '("1" "0")*'),
    3: (_tomita3, None),
    4: (lambda w: "000" not in w, None),
    5: (lambda w: w.count("0") % 2 == 0 and w.count("1") % 2 == 0, None),
    6: (lambda w: (w.count("0") - w.count("1")) % 3 == 0, None),
    7: (lambda w: re.fullmatch("0*1*0*1*", w) is not None, '"0"* "1"* "0"* "1"*'),
}
TOMITA_STATES = {1: 1, 2: 2, 3: 4, 4: 3, 5: 4, 6: 3, 7: 4}  # trim minimal DFAs (no dead state)


def _strings(max_len: int) -> list[str]:
    return ["".join(p) for n in range(max_len + 1) for p in itertools.product("01", repeat=n)]


@pytest.mark.parametrize("number", sorted(TOMITA))
def test_rpni_identifies_tomita_languages_from_all_strings_up_to_8(number):
    member, regex = TOMITA[number]
    sample = _strings(8)
    positive = [tuple(w) for w in sample if member(w)]
    negative = [tuple(w) for w in sample if not member(w)]
    for algorithm in (rpni, edsm):
        dfa = algorithm(positive, negative, "01")
        assert dfa.n_states == TOMITA_STATES[number], algorithm.__name__
        assert all(accepts(dfa, tuple(w)) == member(w) for w in _strings(12)), algorithm.__name__
        if regex is not None:
            assert dfa == minimize(thompson(parse_regex(regex), "01"))


# ----------------------------------------------------------------------------------------------- generalization


def test_k_tails_generalizes_less_as_k_grows_and_is_exact_beyond_the_longest():
    positive = [tuple("ab"), tuple("aab"), tuple("aaab")]
    exact = learn(Sample(tuple(positive)), "acyclic").dfa
    assert k_tails(positive, k=4) == exact
    loose = k_tails(positive, k=1)
    assert accepts(loose, tuple("aaaaab")) and not accepts(exact, tuple("aaaaab"))
    assert all(accepts(k_tails(positive, k), w) for k in range(5) for w in positive)


def test_generalization_report_is_exact():
    sample = Sample((tuple("ab"), tuple("aab"), tuple("aaab")))
    result = learn(sample, "ktails", k=1, report_length=7, report_limit=100)
    gen = result.generalization
    expected = [w for w in words(result.dfa, 7) if w not in sample.positive]
    assert list(gen.admitted) == expected and gen.count == len(expected) and gen.complete
    assert gen.count == count_words(result.dfa, 7) - 3
    capped = learn(sample, "ktails", k=1, report_length=7, report_limit=2).generalization
    assert capped.admitted == gen.admitted[:2] and not capped.complete and capped.count == gen.count


def test_repetition_inference_and_fig8_admits_nothing_new():
    assert format_regex(repetition_regex(tuple("abbbc"))) == "a b+ c"
    assert format_regex(repetition_regex(("a", "x", "y", "x", "y", "c"))) == "a (x y)+ c"
    result = learn(read_sample(FIG8_FILE), "repetition")
    assert result.generalization.count == 0 and result.dfa.n_states == 11
    grown = learn(Sample((tuple("abbc"),)), "repetition", report_length=5)
    assert grown.generalization.admitted == (tuple("abc"), tuple("abbbc"))


def test_rpni_needs_negatives_to_stay_specific_and_rejects_contradictions():
    positive = [tuple("ab"), tuple("abab")]
    assert accepts(rpni(positive), tuple("ba"))  # no negatives: everything over the alphabet
    specific = rpni(positive, [tuple("a"), tuple("b"), tuple("ba"), tuple("aa"), tuple("bb")])
    assert accepts(specific, tuple("ababab")) and not accepts(specific, tuple("ba"))
    from dsl.core.diagnostics import MgError
    with pytest.raises(MgError):
        learn(Sample((tuple("ab"),), (tuple("ab"),)), "rpni")


def test_written_regex_block_parses_back_to_the_same_language(tmp_path):
    dfa = k_tails([tuple("ab"), tuple("aab")], k=1)
    text = mg_document("loose", dfa, "demo.txt", "ktails")
    domain = dsl.loads(text, "loose.mg")
    (decl,) = domain.automata
    assert decl.source == "regex"
    assert minimize(thompson(parse_regex(decl.regex))) == dfa
    assert automaton_block("none", minimize(determinize(thompson(parse_regex("a"))), "hopcroft"),
                           form="strings") == 'automaton none strings\n  ["a"]\n'


def test_cli_generalization_json_and_regex_output(tmp_path):
    demos = tmp_path / "d.txt"
    demos.write_text("a b\na a b\na a a b\n", encoding="utf-8")
    code, text = _cli("learn", str(demos), "--method", "ktails", "-k", "1", "--report-length", "5",
                      "-o", str(tmp_path / "loose.mg"), "--format", "json")
    result = json.loads(text)
    assert code == 0 and result["method"] == "ktails"
    gen = result["generalization"]
    assert gen["bound"] == 5 and gen["complete"] and gen["admitted"] == [["a", "a", "a", "a", "b"]]  # a+ b
    (decl,) = dsl.load(str(tmp_path / "loose.mg")).automata
    assert decl.source == "regex" and minimize(thompson(parse_regex(decl.regex))).n_states == 3
