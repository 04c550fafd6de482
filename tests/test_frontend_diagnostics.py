"""Every diagnostic code of the front end, at its exact line and column (docs/language.md, Diagnostics)."""
from __future__ import annotations

import pytest

import dsl
from dsl.core.codes import CODES, MAX_DIAGNOSTICS
from dsl.frontend.parser import MAX_NESTING_DEPTH

BASE = """domain d
types object, block < object, location
objects b1: block; g: location
predicates on(o: object, l: location), near(o: object), held(o: block)
operator GO(o: object) pre not near(o) add near(o)
task fetch(o: block)
categories S, NP, N
"""
BASE_LINES = BASE.count("\n")


def diagnostics(text: str | bytes, path: str = "t.mg"):
    return dsl.check_source(text, path)[1]


def where(extra: str, needle: str, line_in_extra: int = 1, occurrence: int = 0) -> tuple[int, int]:
    """(line, column) of the `occurrence`-th `needle` on line `line_in_extra` of `extra` (after BASE)."""
    text = extra.splitlines()[line_in_extra - 1]
    column = -1
    for _ in range(occurrence + 1):
        column = text.index(needle, column + 1)
    return BASE_LINES + line_in_extra, column + 1


CASES = [
    # code, extra source after BASE, the offending text, its line within `extra`, occurrence on that line
    ("E001", "operator X(o: object) pre , near(o)", ",", 1, 0),
    ("E002", "objects b2: block $", "$", 1, 0),
    ("E004", 'lexicon "abc : S := b1', '"', 1, 0),
    ("E101", "objects b2: thing", "thing", 1, 0),
    ("E102", "init far(b1)", "far", 1, 0),
    ("E103", "method fetch(o): x: NOPE(o)", "NOPE", 1, 0),
    ("E104", "init on(b1, nowhere)", "nowhere", 1, 0),
    ("E105", "objects b1: block", "b1", 1, 0),
    ("E106", "init on(b1)", "on", 1, 0),
    ("E107", "init held(g)", "g", 1, 0),
    ("E108", "method steal(o): go: GO(o)", "steal", 1, 0),
    ("E109", "method fetch(o): go: GO(o)\n  order go < stay", "stay", 2, 0),
    ("E110", "method fetch(o): a: GO(o), b: GO(o)\n  order a < b, b < a", "a < b", 2, 0),
    ("E111", 'lexicon "go" : S/NP := \\x. run(x)', "run", 1, 0),
    ("E112", 'lexicon "go" : S/VP := \\x. GO(x)', "VP", 1, 0),
    ("E113", "check nothing deterministic", "nothing", 1, 0),
    ("E114", "grammar g1 <A> -> <B> ;", "<B>", 1, 0),
    ("E115", "init not near(b1)", "not", 1, 0),
    ("E116", "types a < b, b < a", "a", 1, 0),
    ("E117", "method fetch(o): a: GO(o), a: GO(o)", "a:", 1, 1),
    ("E118", "recognize GO(o) : Moved(o) \\ Seen(o)", "Seen", 1, 0),
    ("E119", 'automaton a1 learned from "missing.txt"', '"missing.txt"', 1, 0),
    ("E120", 'lexicon "  " : S := b1', '"  "', 1, 0),
    ("E121", 'lexicon "w" : S := (\\x. x @ x) @ (\\x. x @ x)', "(", 1, 0),
]


@pytest.mark.parametrize("code, extra, needle, line, occurrence", CASES, ids=[c[0] for c in CASES])
def test_code_is_reported_at_exact_position(code, extra, needle, line, occurrence):
    found = [(d.code, d.span.line, d.span.column) for d in diagnostics(BASE + extra + "\n")]
    assert (code, *where(extra, needle, line, occurrence)) in found, found


def test_E003_end_of_input_right_after_the_last_token():
    found = diagnostics(BASE + "operator X(o: object) pre\n\n")
    assert [(d.code, d.span.line, d.span.column) for d in found] == [("E003", BASE_LINES + 1, 26)]


def test_E005_nesting_limit_has_its_own_code_and_place():
    extra = 'lexicon "a" : S := ' + "f(" * 150 + "b1" + ")" * 150
    found = diagnostics(BASE + extra + "\n")
    # lexicon_decl, lex_entry, then one level per f(…): the node at level MAX+1 is the 99th call
    column = len('lexicon "a" : S := ') + 1 + 2 * (MAX_NESTING_DEPTH - 2)
    assert [(d.code, d.span.line, d.span.column) for d in found] == [("E005", BASE_LINES + 1, column)]


def test_E005_many_binders_in_one_term():
    found = diagnostics(BASE + 'lexicon "a" : S := \\' + " ".join(f"x{i}" for i in range(150)) + ". x0\n")
    assert [(d.code, d.span.line, d.span.column) for d in found] == [("E005", BASE_LINES + 1, 20)]


def test_E006_not_utf8_located_in_code_points():
    found = diagnostics(b"domain d\ntypes \xe2\x86\x92caf\xe9\n")  # a valid → before the bad byte
    assert [(d.code, d.span.line, d.span.column) for d in found] == [("E006", 2, 11)]


def test_E007_unreadable_file(tmp_path):
    missing = tmp_path / "nope.mg"
    domain, found = dsl.check_file(missing)
    assert domain is None and [(d.code, d.span.file, d.span.line, d.span.column) for d in found] == [
        ("E007", str(missing), 1, 1)]


def test_E008_too_many_errors_stops_with_a_final_diagnostic():
    found = diagnostics("check " * (3 * MAX_DIAGNOSTICS))
    assert len(found) == MAX_DIAGNOSTICS + 1
    assert found[-1].code == "E008" and all(d.code == "E003" for d in found[:-1])
    assert found[-1].span.column == 6 * MAX_DIAGNOSTICS + 1


def test_W201_unknown_claim_property_is_a_warning_only():
    extra = 'automaton a1 strings ["x"]\ncheck a1 frobnicates'
    domain, found = dsl.check_source(BASE + extra + "\n", "t.mg")
    assert domain is not None
    assert [(d.code, d.severity.value, d.span.line, d.span.column) for d in found] == [
        ("W201", "warning", *where(extra, "frobnicates", 2))]


def test_every_documented_code_is_tested_here():
    tested = {c[0] for c in CASES} | {"E003", "E005", "E006", "E007", "E008", "W201"}
    assert tested == set(CODES)


# ----------------------------------------------------------------------------------------------- recovery


def test_three_independent_errors_give_three_diagnostics():
    extra = ("operator A(o: object) pre , near(o)\n"      # syntax error
             "init far(b1)\n"                              # undeclared predicate
             "objects b9: thing\n")                        # undefined type
    found = [(d.code, d.span.line) for d in diagnostics(BASE + extra)]
    assert found == [("E001", BASE_LINES + 1), ("E102", BASE_LINES + 2), ("E101", BASE_LINES + 3)]


def test_syntax_errors_in_separate_declarations_are_all_reported():
    extra = "operator A(o: object) pre ,\noperator B(o: object) add )\ntask t(o: : block)\n"
    found = [(d.code, d.span.line) for d in diagnostics(BASE + extra)]
    assert found == [("E001", BASE_LINES + 1), ("E001", BASE_LINES + 2), ("E001", BASE_LINES + 3)]


def test_bad_lexicon_entries_are_reported_one_by_one_and_good_ones_kept():
    extra = ('lexicon\n  "go" : S/NP := \\x. GO(x)\n  "bad" : S/ := x\n  "worse" : S := \\. x\n'
             '  "near" : S/NP := \\x. near(x)\n')
    module_diags = diagnostics(BASE + extra)
    assert [(d.code, d.span.line) for d in module_diags] == [("E001", BASE_LINES + 3), ("E001", BASE_LINES + 4)]


def test_bad_recognition_items_are_reported_one_by_one():
    extra = "recognize\n  GO(o) : Moved(o) \\\n  GO(o) : : Moved(o)\n  goals Moved\n"
    found = [(d.code, d.span.line) for d in diagnostics(BASE + extra)]
    # the first item ends inside its category, the second has a stray ':'; `goals Moved` then names a
    # category that no (surviving) entry produces
    assert found == [("E003", BASE_LINES + 2), ("E001", BASE_LINES + 3), ("E118", BASE_LINES + 4)]


def test_non_ascii_text_before_an_error_on_the_same_line_counts_code_points():
    found = diagnostics(BASE + 'lexicon "→ go" : S/NP := \\x. run(x)\n')
    assert [(d.code, d.span.line, d.span.column) for d in found] == [("E111", BASE_LINES + 1, 30)]
    found = diagnostics('automaton a strings ["→→→", $]\n')
    assert [(d.code, d.span.line, d.span.column) for d in found] == [("E002", 1, 29)]


def test_non_ascii_lines_before_an_error():
    text = 'automaton a strings ["1.0-0→0.0-0"]\n# → → →\n  init far(b1)\n'
    found = diagnostics(text)
    assert [(d.code, d.span.line, d.span.column) for d in found] == [("E102", 3, 8)]


@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"])
def test_line_ends_of_every_kind_count_lines(newline):
    """Unix, Windows and old Mac line ends: a comment ends with its line, and errors are on their line."""
    text = newline.join(["# a comment", "types block", "objects b1: block", "  init far(b1)", ""])
    found = diagnostics(text)
    assert [(d.code, d.span.line, d.span.column) for d in found] == [("E102", 4, 8)]
    assert diagnostics(text.encode("utf-8")) == found


def test_declaration_order_does_not_matter():
    text = "init on(b1, g)\npredicates on(o: object, l: location)\nobjects b1: block; g: location\ntypes block, location\n"
    assert diagnostics(text) == []


def test_keywords_stay_names_where_no_keyword_is_expected():
    text = BASE + 'lexicon "x" : S := \\p. and(p, not(from(eps, goals)))\n'
    found = diagnostics(text)
    assert [(d.code, d.span.column) for d in found] == [("E111", 40), ("E111", 45)]  # eps, goals undeclared


def test_docs_list_every_front_end_code():
    from pathlib import Path
    import re
    text = (Path(__file__).resolve().parents[1] / "docs" / "language.md").read_text(encoding="utf-8")
    table = text.split("### Diagnostic codes", 1)[1].split("\n## ", 1)[0].split("\n### ", 1)[0]
    assert set(re.findall(r"^\| ([EW]\d{3}) \|", table, re.M)) == set(CODES)
