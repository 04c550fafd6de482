"""Issue 21, '"OK" means OK': a failed property is a failure in every format (text, JSON, SARIF, HTML agree on
each result's verdict and on the run's), and every shipped grammar passes its own verification."""
from __future__ import annotations

import json
import re

import pytest

import dsl
import grammars
import verify
from mgc import shipped
from mgc.cli import main

FAIL = "tests/fixtures/verify/htn_fail.mg"


@pytest.mark.parametrize("path", [str(p) for p in grammars.shipped_grammars()], ids=lambda p: p.rsplit("/", 1)[1])
def test_every_shipped_grammar_verifies_ok(capsys, path):
    code = main(["verify", path, "--format", "json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["ok"] and report["failures"] == 0, [
        (r["claim"], r["message"]) for r in report["results"] if r["verdict"] != "pass"]
    assert report["verdict"] == "OK"


def test_section_V_B_grasp_decomposes_inside_pick_up():
    """grasp needs GO_TO and SEARCH first: from init alone it has no plan, inside pick_up it decomposes."""
    report = verify.run(dsl.load(str(grammars.path("pick_up.mg"))), shipped.verify_options())
    grasp = next(r for r in report.results if r.rule == "htn.decomposable" and r.subject == "grasp")
    assert grasp.status is verify.Status.PASS and grasp.details["inside"] == "pick_up(block1)"


def test_a_dead_subtask_still_fails(tmp_path):
    source = tmp_path / "dead.mg"
    source.write_text("domain dead\ntypes thing\nobjects t1: thing\npredicates never(x: thing), done(x: thing)\n"
                      "operator A(x: thing) pre never(x) add done(x)\n"
                      "task inner(x: thing)\ntask outer(x: thing)\n"
                      "method m_inner = inner(x): a: A(x)\nmethod m_outer = outer(x): i: inner(x)\n", "utf-8")
    report = verify.run(dsl.load(str(source)), verify.VerifyOptions())
    inner = next(r for r in report.results if r.rule == "htn.decomposable" and r.subject == "inner")
    assert inner.status is verify.Status.FAIL and "nor inside a plan of outer" in inner.message
    assert not report.ok and report.exit_code == 1


def test_text_json_sarif_and_html_agree_on_every_verdict(tmp_path, capsys):
    runs = {}
    for fmt in ("text", "json", "sarif", "html"):
        out = tmp_path / f"report.{fmt}"
        code = main(["verify", FAIL, "--format", fmt, "-o", str(out)])
        printed = capsys.readouterr().out
        runs[fmt] = (code, out.read_text("utf-8"), printed)
    codes = {code for code, _, _ in runs.values()}
    assert codes == {1}
    data = json.loads(runs["json"][1])
    verdicts = [r["verdict"] for r in data["results"]]
    assert data["ok"] is False and "failure" in verdicts
    marks = re.findall(r"^  (PASS|FAIL|WARN) ", runs["text"][1], re.M)
    by_origin = [r["verdict"] for o in ("claim", "builtin") for r in data["results"] if r["origin"] == o]
    assert marks == [{"pass": "PASS", "failure": "FAIL", "warning": "WARN"}[v] for v in by_origin]
    assert runs["text"][1].rstrip().endswith(data["verdict"]) and data["verdict"].startswith("FAILED")
    sarif = json.loads(runs["sarif"][1])["runs"][0]["results"]
    assert [r["properties"]["verdict"] for r in sarif] == verdicts
    assert all((r["level"] == "error") == (r["properties"]["verdict"] == "failure") for r in sarif)
    page = runs["html"][1]
    assert data["verdict"] in page and "OK" not in re.sub(r"<[^>]+>", " ", page).split()
    # failures first in each table
    claims = page[page.index('<section id="claims">'):page.index('<section id="builtins">')]
    rows = re.findall(r'<span class="(pass|failure|warning)">', claims)
    assert rows == sorted(rows, key=["failure", "warning", "pass"].index)
    for fmt in ("text", "sarif", "html"):
        assert runs[fmt][2].strip() == f"{tmp_path / f'report.{fmt}'}: {data['verdict']}"


def test_an_undecided_builtin_is_a_warning_never_a_failure(monkeypatch, capsys):
    import verify.htn as htn

    monkeypatch.setattr(htn, "_recognized", lambda ctx, task, claim, span: htn.error_result(
        "htn.recognized", task, "cut short", span, claim))
    code = main(["verify", str(grammars.path("pick_up.mg"))])
    text = capsys.readouterr().out
    assert code == 0 and "WARN " in text and "FAIL " not in text and text.rstrip().endswith("OK (2 warnings)")
    assert main(["verify", str(grammars.path("pick_up.mg")), "--strict"]) == 1
    assert capsys.readouterr().out.rstrip().endswith("FAILED (2 failures)")


def test_html_counterexamples_show_the_states_they_go_through(tmp_path, capsys):
    out = tmp_path / "report.html"
    main(["verify", "tests/fixtures/verify/automata_fail.mg", "--format", "html", "-o", str(out)])
    capsys.readouterr()
    page = out.read_text("utf-8")
    assert "state 0 (start of the minimum DFA of fig8)" in page and "rejected here" in page
    out = tmp_path / "htn.html"
    main(["verify", FAIL, "--format", "html", "-o", str(out)])
    capsys.readouterr()
    page = out.read_text("utf-8")
    assert '<ol class="run">' in page and "+near(" in page  # a plan's actions with the facts they add
