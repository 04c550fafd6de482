"""`mgc verify` through the CLI: exit codes, the JSON shape, SARIF 2.1.0 (checked structurally), HTML."""
from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import pytest

import dsl
import verify
from mgc.cli import main
from verify import VerifyOptions
from verify.sarif import to_sarif

FIXTURES = Path(__file__).parent / "fixtures" / "verify"
PASS = str(FIXTURES / "automata_pass.mg")
FAIL = str(FIXTURES / "grammars_fail.mg")


def _json(capsys, *argv) -> tuple[int, dict]:
    code = main(["verify", *argv, "--format", "json"])
    return code, json.loads(capsys.readouterr().out)


def test_exit_codes_follow_the_claims(capsys):
    assert main(["verify", PASS]) == 0
    out = capsys.readouterr().out
    assert "PASS" in out and "OK" in out
    assert main(["verify", FAIL]) == 1
    out = capsys.readouterr().out
    assert "FAIL" in out and "counterexample: id plus id plus id" in out


def test_json_shape(capsys):
    code, data = _json(capsys, FAIL)
    assert code == 1 and data["ok"] is False
    assert set(data) == {"domain", "source", "ok", "verdict", "summary", "failures", "warnings", "results",
                         "artefacts"}
    assert data["verdict"].startswith("FAILED (") and data["failures"] == sum(
        r["verdict"] == "failure" for r in data["results"])
    assert set(data["summary"]) == {"pass", "fail", "error", "skipped"}
    first = data["results"][0]
    assert set(first) == {"rule", "origin", "claim", "subject", "status", "message", "counterexample", "span",
                          "details", "verdict"}
    assert set(first["span"]) == {"file", "line", "column", "end_line", "end_column"}
    amb = next(r for r in data["results"] if r["rule"] == "grammar.unambiguous")
    assert amb["counterexample"] == ["id", "plus", "id", "plus", "id"] and amb["origin"] == "claim"
    assert amb["span"]["line"] == 26 and amb["span"]["column"] == 1
    kinds = {a["kind"] for a in data["artefacts"]}
    assert kinds == {"grammar", "automaton"}
    dangling = next(a for a in data["artefacts"] if a["name"] == "dangling")
    assert dangling["conflicts"][0]["terminal"] == "else"


def test_no_builtins_and_strict(capsys):
    code, data = _json(capsys, FAIL, "--no-builtins")
    assert all(r["origin"] == "claim" for r in data["results"])
    # the pass fixture's automaton `nothing` is empty on purpose, and claimed so: the built-in `nonempty` is
    # superseded by the claim rather than failing
    assert main(["verify", PASS]) == 0
    assert "nothing nonempty" not in capsys.readouterr().out
    assert main(["verify", PASS, "--strict"]) == 0
    assert main(["verify", str(FIXTURES / "grammars_pass.mg"), "--strict"]) == 0
    capsys.readouterr()


def test_output_file_is_written(tmp_path, capsys):
    out = tmp_path / "report.json"
    assert main(["verify", PASS, "--format", "json", "-o", str(out)]) == 0
    assert json.loads(out.read_text(encoding="utf-8"))["ok"] is True
    assert capsys.readouterr().out == ""


def test_bad_file_gives_located_diagnostics_not_a_traceback(tmp_path, capsys):
    bad = tmp_path / "bad.mg"
    bad.write_text("domain d\ncheck nothing deterministic\n", encoding="utf-8")
    assert main(["verify", str(bad)]) == 1
    err = capsys.readouterr().err
    assert f"{bad}:2:" in err and "Traceback" not in err


# ----------------------------------------------------------------------------------------------- SARIF


def _check_sarif(log: dict) -> None:
    """The required structure of SARIF 2.1.0 (§3.13 sarifLog, §3.14 run, §3.19 tool, §3.27 result)."""
    assert log["version"] == "2.1.0" and log["$schema"].endswith("sarif-2.1.0.json")
    assert isinstance(log["runs"], list) and len(log["runs"]) == 1
    run = log["runs"][0]
    driver = run["tool"]["driver"]
    assert isinstance(driver["name"], str) and driver["name"]
    assert run["columnKind"] == "unicodeCodePoints"
    rule_ids = [r["id"] for r in driver["rules"]]
    assert len(rule_ids) == len(set(rule_ids))
    for r in driver["rules"]:
        assert r["shortDescription"]["text"]
    for res in run["results"]:
        assert isinstance(res["message"]["text"], str) and res["message"]["text"]
        assert res["ruleId"] in rule_ids and rule_ids[res["ruleIndex"]] == res["ruleId"]
        assert res["kind"] in {"notApplicable", "pass", "fail", "review", "open", "informational"}
        assert res["level"] in {"none", "note", "warning", "error"}
        if res["kind"] != "fail":
            assert res["level"] == "none"
        (loc,) = res["locations"]
        region = loc["physicalLocation"]["region"]
        assert loc["physicalLocation"]["artifactLocation"]["uri"]
        assert region["startLine"] >= 1 and region["startColumn"] >= 1
        assert (region["endLine"], region["endColumn"]) >= (region["startLine"], region["startColumn"])


def test_sarif_is_structurally_valid_and_points_at_claims(capsys):
    assert main(["verify", FAIL, "--format", "sarif"]) == 1
    log = json.loads(capsys.readouterr().out)
    _check_sarif(log)
    results = log["runs"][0]["results"]
    ll1 = next(r for r in results if r["ruleId"] == "grammar.ll1" and r["properties"]["origin"] == "claim")
    assert ll1["kind"] == "fail" and ll1["level"] == "error"
    region = ll1["locations"][0]["physicalLocation"]["region"]
    assert region["startLine"] == 24 and region["startColumn"] == 1
    assert ll1["locations"][0]["physicalLocation"]["artifactLocation"]["uri"].endswith("grammars_fail.mg")
    builtin_fail = [r for r in results if r["properties"]["origin"] == "builtin" and r["kind"] == "fail"]
    # a failed property is a failure whoever asked for it: the same level as in the text and HTML reports
    assert builtin_fail and all(r["level"] == "error" and r["properties"]["verdict"] == "failure"
                                for r in builtin_fail)
    assert log["runs"][0]["originalUriBaseIds"]["SRCROOT"]["uri"].startswith("file:///")
    amb = next(r for r in results if r["ruleId"] == "grammar.unambiguous")
    [flow] = amb["codeFlows"]
    steps = flow["threadFlows"][0]["locations"]
    assert [s["location"]["message"]["text"] for s in steps] == ["1. id", "2. plus", "3. id", "4. plus", "5. id"]


def test_sarif_columns_count_code_points(capsys):
    report = verify.run(dsl.load(PASS), VerifyOptions(builtins=False))
    log = to_sarif(report)
    _check_sarif(log)
    # a claim after a line of "→" symbols still starts at column 1 of its own line, and pass results are kind pass
    assert {r["kind"] for r in log["runs"][0]["results"]} == {"pass"}


def test_skipped_results_in_sarif_are_not_applicable():
    # without the arm and the kit the placement properties are not evaluated (verify/placements.py)
    report = verify.run(dsl.load(str(FIXTURES / "reach_pentagon_fail.mg")), VerifyOptions())
    log = to_sarif(report)
    _check_sarif(log)
    skipped = [r for r in log["runs"][0]["results"] if r["properties"]["status"] == "skipped"]
    assert skipped and all(r["kind"] == "notApplicable" for r in skipped)


# ----------------------------------------------------------------------------------------------- HTML

SECTIONS = ("summary", "claims", "builtins", "automata", "grammars", "htn")


def test_html_has_every_section_tables_and_a_drawing_without_dot(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("PATH", str(tmp_path))  # no `dot` here
    out = tmp_path / "report.html"
    assert main(["verify", FAIL, "--format", "html", "-o", str(out)]) == 1
    page = out.read_text(encoding="utf-8")
    for section in SECTIONS:
        assert f'<section id="{section}">' in page
    assert '<svg xmlns="http://www.w3.org/2000/svg" class="dfa"' in page and "<th>symbol</th>" in page
    assert "FIRST" in page and "LL(1) table" in page and "S2 → else S | S2 → ε" in page
    assert "http://" not in page.replace('xmlns="http://www.w3.org/2000/svg"', "") and "https://" not in page
    capsys.readouterr()


def test_html_draws_automata_with_dot_when_available(tmp_path, monkeypatch):
    fake = tmp_path / "dot"
    fake.write_text("#!/bin/sh\ncat > /dev/null\necho '<?xml version=\"1.0\"?><svg id=\"drawn\"></svg>'\n")
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setenv("PATH", str(tmp_path) + os.pathsep + os.environ.get("PATH", ""))
    report = verify.run(dsl.load(PASS))
    page = verify.render(report, "html")
    assert '<svg id="drawn">' in page and "<?xml" not in page


def test_unknown_format_is_rejected():
    report = verify.run(dsl.load(PASS), VerifyOptions(builtins=False))
    with pytest.raises(ValueError):
        verify.render(report, "pdf")
