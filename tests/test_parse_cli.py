"""`mgc parse` through the public CLI (`mgc.cli.main`), every error path with `--format json` (seed 000, V.C)."""
from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dsl
import grammars
from dsl.ccg import parse_command
from mgc.cli import main

TABLETOP = str(grammars.path("tabletop.mg"))
PICK_UP = str(grammars.path("pick_up.mg"))


def run(capsys, *argv):
    code = main(["parse", *argv, "--format", "json"])
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"tokens", "readings", "errors"}
    return code, out


def codes(out):
    return [e["code"] for e in out["errors"]]


def tasks(reading):
    return [f"{t['task']}({', '.join(t['args'])})" for t in reading["task_network"]["tasks"]]


def test_one_match_gives_the_task_network(capsys):
    code, out = run(capsys, TABLETOP, "Pick up the blue block")
    assert code == 0 and out["errors"] == []
    [reading] = out["readings"]
    assert set(reading) == {"logical_form", "derivation", "task_network"}
    assert reading["logical_form"] == "pick_up(the(and(blue, block)))"
    assert tasks(reading) == ["pick_up(blue_small)"] and reading["task_network"]["order"] == []
    assert [t["text"] for t in out["tokens"]] == ["Pick up", "the", "blue", "block"]
    assert out["tokens"][0] == {"text": "Pick up", "phrase": "pick up", "column": 1, "end_column": 8}
    d = reading["derivation"]
    assert (d["rule"], d["category"], d["span"]) == (">", "S", [0, 4])


def test_prepositional_phrase_selects_by_support(capsys):
    code, out = run(capsys, TABLETOP, "pick up the red block from the table")
    assert code == 0
    assert tasks(out["readings"][0]) == ["pick_up(red_big)"]
    code, out = run(capsys, TABLETOP, "pick up the red block on the ground")
    assert code == 0 and tasks(out["readings"][0]) == ["pick_up(red_small)"]


def test_several_matches_is_an_error_naming_phrase_and_candidates(capsys):
    code, out = run(capsys, TABLETOP, "pick up the red block")
    assert code == 1 and codes(out) == ["E605"]
    [e] = out["errors"]
    assert "'the red block'" in e["message"] and "red_big" in e["message"] and "red_small" in e["message"]
    assert (e["column"], e["end_column"], e["file"]) == (9, 22, "<command>")
    assert out["readings"][0]["task_network"] is None


def test_no_match_is_an_error_naming_phrase_and_candidates(capsys):
    code, out = run(capsys, TABLETOP, "pick up the green block from the table")
    assert code == 1 and codes(out) == ["E604"]
    [e] = out["errors"]
    assert "'the green block from the table'" in e["message"]
    assert "green_big" in e["notes"][0] and "on(green_big, ground)" in e["notes"][0]


def test_affordance_violation_names_object_and_action(capsys):
    code, out = run(capsys, TABLETOP, "lift up the ball")
    assert code == 1 and codes(out) == ["E606"]
    assert out["errors"][0]["message"] == "'lift up the ball': ball1 (a ball) does not afford MOVE_HAND_UP"
    assert out["errors"][0]["notes"] == ["MOVE_HAND_UP is afforded by: block"]
    code, out = run(capsys, TABLETOP, "move to the ball")  # GO_TO is not restricted by any affordance
    assert code == 0 and tasks(out["readings"][0]) == ["GO_TO(ball1)"]


def test_unknown_word_with_suggestions(capsys):
    code, out = run(capsys, TABLETOP, "pick up the bleu blokc")
    assert code == 1 and codes(out) == ["E601", "E601"]
    first, second = out["errors"]
    assert (first["column"], first["end_column"]) == (13, 17) and "'blue'" in first["notes"][0]
    assert second["column"] == 18 and "'block'" in second["notes"][0]
    assert out["readings"] == [] and out["tokens"] == []


def test_no_complete_parse_reports_spans_and_the_failing_boundary(capsys):
    code, out = run(capsys, TABLETOP, "pick up the blue block the red block")
    assert code == 1 and codes(out) == ["E602"]
    [e] = out["errors"]
    assert "'pick up the blue block'" in e["message"] and "'the red block'" in e["message"]
    assert e["column"] == 24
    assert "'pick up the blue block' parses as S" in e["notes"]
    assert "'the red block' parses as NP" in e["notes"]
    assert [t["phrase"] for t in out["tokens"]][:2] == ["pick up", "the"]


def test_empty_command(capsys):
    code, out = run(capsys, TABLETOP, " ... ")
    assert code == 1 and codes(out) == ["E600"]


def test_several_readings_listed_with_paraphrases_and_reading_picks_one(capsys):
    text = "pick up the red block on the table and the blue block"
    code, out = run(capsys, TABLETOP, text)
    assert code == 1 and codes(out) == ["E603"]
    assert len(out["readings"]) == 2
    assert len({r["logical_form"] for r in out["readings"]}) == 2
    notes = out["errors"][0]["notes"]
    assert notes[0].startswith("reading 1: pick up [") and notes[-1] == "choose one with --reading N"
    good = [i for i, r in enumerate(out["readings"], start=1) if r["task_network"] is not None]
    assert len(good) == 1  # nothing stands on both the table and the blue block
    code, out = run(capsys, TABLETOP, text, "--reading", str(good[0]))
    assert code == 0 and len(out["readings"]) == 1
    assert tasks(out["readings"][0]) == ["pick_up(red_big)", "pick_up(blue_small)"]
    code, out = run(capsys, TABLETOP, text, "--reading", "3")
    assert code == 1 and codes(out) == ["E609"]


def test_chart_limit_is_a_clear_error(capsys):
    code, out = run(capsys, TABLETOP, "pick up the big red block and the small blue block", "--max-chart-items", "10")
    assert code == 1 and codes(out) == ["E607"]
    assert "--max-chart-items" in out["errors"][0]["message"]


def test_a_long_ambiguous_coordination_stops_at_the_step_limit_at_the_command(capsys):
    """Few entries but a number of ways to build them growing with the fourth power of the length: it took
    half a minute under the entry limit; the step limit (STEPS_PER_ITEM × MAX_CHART_ITEMS) stops it."""
    text = " and ".join(["pick up the block"] * 60)
    code, out = run(capsys, TABLETOP, text, "--max-chart-items", "5000")  # 3,958 entries, 38,178 steps
    assert code == 1 and codes(out) == ["E607"], out["errors"]
    error = out["errors"][0]
    assert "derivation steps" in error["message"] and error["file"] == "<command>" and error["line"] == 1


def test_all_derivations_and_their_limit(capsys):
    text = "move to the block then search the block then lift up the block"
    code, out = run(capsys, PICK_UP, text, "--all-derivations")
    assert code == 0
    [reading] = out["readings"]
    assert len(reading["derivations"]) == 2  # (a then b) then c, a then (b then c): one logical form
    assert {d["logical_form"] for d in reading["derivations"]} == {reading["logical_form"]}
    code, out = run(capsys, PICK_UP, text, "--all-derivations", "--max-derivations", "1")
    assert code == 1 and codes(out) == ["E612"] and "--max-derivations" in out["errors"][0]["message"]


def test_missing_object_of_an_elliptic_task(capsys):
    code, out = run(capsys, PICK_UP, "close fingers")
    assert code == 1 and codes(out) == ["E610"]


ODD = """
domain odd
types object, block < object, ball < object
objects box: block; ball1: ball
operator GO_TO(o: object)
operator LIFT(o: block)
categories S, NP
lexicon
  "box"    : NP        := box
  "ball"   : NP        := ball1
  "going"  : NP        := GO_TO
  "hello"  : S         := box
  "lift"   : S/NP      := \\x. LIFT(x)
  "do"     : (S/NP)/NP := \\f. \\y. f(y, y)
  "go to"  : S/NP      := \\x. GO_TO(x)
  "twice"  : S/S       := \\s. seq(s, s)
"""


@pytest.fixture()
def odd(tmp_path):
    source = tmp_path / "odd.mg"
    source.write_text(ODD, encoding="utf-8")
    return str(source)


def test_logical_form_that_is_no_task(odd, capsys):
    code, out = run(capsys, odd, "hello")
    assert code == 1 and codes(out) == ["E608"] and "GO_TO" in out["errors"][0]["notes"][0]


def test_wrong_number_of_task_arguments(odd, capsys):
    code, out = run(capsys, odd, "do going box")
    assert code == 1 and codes(out) == ["E611"]
    assert out["readings"][0]["logical_form"] == "GO_TO(box, box)"


def test_logical_form_size_limit(odd, capsys):
    code, out = run(capsys, odd, "twice " * 3 + "go to box")
    assert code == 0 and len(out["readings"][0]["task_network"]["tasks"]) == 8
    code, out = run(capsys, odd, "twice " * 14 + "go to box")
    assert code == 1 and codes(out) == ["E614"] and "--max-lf-size" in out["errors"][0]["message"]
    code, out = run(capsys, odd, "twice " * 3 + "go to box", "--max-lf-size", "20")
    assert code == 1 and codes(out) == ["E614"]


def test_argument_type_mismatch(odd, capsys):
    code, out = run(capsys, odd, "lift ball")
    assert code == 1 and codes(out) == ["E613"] and "ball1" in out["errors"][0]["message"]
    assert run(capsys, odd, "lift box")[0] == 0


def test_bad_grammar_file(tmp_path, capsys):
    code, out = run(capsys, str(tmp_path / "missing.mg"), "pick up the block")
    assert code == 1 and out["errors"] and out["readings"] == []
    broken = tmp_path / "broken.mg"
    broken.write_text("domain x\nlexicon\n  \"a\" : Q := zz\n", encoding="utf-8")
    code, out = run(capsys, str(broken), "a")
    assert code == 1 and all(e["file"] == str(broken) for e in out["errors"])


def test_usage_errors_exit_2(capsys):
    with pytest.raises(SystemExit) as info:
        main(["parse", TABLETOP, "pick up the blue block", "--reading", "0"])
    assert info.value.code == 2


def test_text_output_shows_derivation_network_and_located_errors(capsys):
    assert main(["parse", PICK_UP, "move to the block then search the block"]) == 0
    out = capsys.readouterr().out
    assert "reading: seq(GO_TO(the(block)), SEARCH(the(block)))" in out
    assert "S\\(S/NP)" in out and "t1: GO_TO(block1)" in out and "order: t1 < t2" in out
    assert main(["parse", PICK_UP, "pick up the blok"]) == 1
    err = capsys.readouterr().err
    assert "<command>:1:13: error[E601]: unknown word 'blok'" in err
    assert "  pick up the blok\n" in err and "^~~~" in err


_TABLETOP_DOMAIN = dsl.load(TABLETOP)
_WORDS = sorted({w for e in _TABLETOP_DOMAIN.lexicon for w in e.phrase} | {"blok", "→", ".", "(", "Ünïcode"})


@settings(max_examples=60, deadline=None)
@given(st.one_of(st.text(max_size=40), st.lists(st.sampled_from(_WORDS), max_size=12).map(" ".join)))
def test_any_command_gives_a_result_or_located_errors_never_an_exception(text):
    result = parse_command(_TABLETOP_DOMAIN, text)
    assert result.ok or result.errors
    for d in result.errors:
        assert d.code.startswith("E6") and d.span.line == 1 and 1 <= d.span.column <= max(1, len(text) + 1)
