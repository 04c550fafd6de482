"""`mgc import-hddl`, `mgc plan --hddl D P`, `--format ipc` and nodes in JSON, through `mgc.cli.main`."""
from __future__ import annotations

import json
from pathlib import Path

import dsl
from dsl.hddl import parse_ipc, read_hddl, to_document
from dsl.htn.checker import check_plan
from mgc.cli import main

FIXTURES = Path(__file__).parent / "fixtures" / "hddl"
DOMAIN = str(FIXTURES / "transport-domain.hddl")
PROBLEM = str(FIXTURES / "transport-problem.hddl")


def test_import_hddl_writes_a_checked_mg_that_plans(tmp_path, capsys):
    out = tmp_path / "transport.mg"
    assert main(["import-hddl", DOMAIN, PROBLEM, "-o", str(out), "--format", "json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["operators"] == 4 and report["methods"] == 5 and report["tasks"] == 4
    assert [w["code"] for w in report["warnings"]] == ["W961"]
    assert main(["check", str(out)]) == 0
    capsys.readouterr()
    assert main(["plan", str(out), "--format", "json"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert document["verified"] and document["nodes"] > 0
    assert check_plan(dsl.load(str(out)), document) == []
    assert document["plan"][-1]["action"] == "hddl_goal"        # the :goal, checked last


def test_plan_hddl_prints_the_ipc_format_that_parses_back(capsys):
    assert main(["plan", "--hddl", DOMAIN, PROBLEM, "--format", "ipc"]) == 0
    captured = capsys.readouterr()
    assert "W961" in captured.err
    text = captured.out
    assert text.startswith("==>\n") and text.endswith("<==\n")
    assert "hddl_goal" not in text and "0 drive truck-0 depot city-a" in text
    imported = read_hddl(DOMAIN, PROBLEM)
    ipc = parse_ipc(text)
    document = to_document(ipc, imported.domain, rename=imported.mg, hidden=[imported.goal_action])
    assert check_plan(imported.domain, document) == []


def test_plan_needs_a_file_or_hddl(capsys):
    assert main(["plan", "--task", "x"]) == 1
    assert "give FILE.mg or --hddl" in capsys.readouterr().err


def test_plan_check_reads_ipc_plans(tmp_path, capsys):
    assert main(["plan", "--hddl", DOMAIN, PROBLEM, "--format", "ipc"]) == 0
    good = tmp_path / "plan.ipc"
    good.write_text(capsys.readouterr().out, encoding="utf-8")
    assert main(["plan", "--hddl", DOMAIN, PROBLEM, "--check", str(good), "--format", "json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report == {"valid": True, "actions": 8, "problems": []}
    # the pick-up before the drive that gets the truck there: the decomposition fits, the STRIPS replay fails
    bad = tmp_path / "bad.ipc"
    text = good.read_text(encoding="utf-8")
    first, second = "0 drive truck-0 depot city-a\n", "1 pick-up truck-0 city-a package-0\n"
    assert first + second in text
    bad.write_text(text.replace(first + second, second + first), encoding="utf-8")
    assert main(["plan", "--hddl", DOMAIN, PROBLEM, "--check", str(bad)]) == 1
    assert "E305" in capsys.readouterr().err
    # a decomposition whose child is not the method's subtask is located in the IPC file
    wrong = tmp_path / "wrong.ipc"
    wrong.write_text(text.replace("-> m-drive-to 0", "-> m-drive-to 1"), encoding="utf-8")
    assert main(["plan", "--hddl", DOMAIN, PROBLEM, "--check", str(wrong)]) == 1
    err = capsys.readouterr().err
    line = next(i for i, l in enumerate(text.split("\n"), start=1) if "-> m-drive-to 0" in l)
    assert f"{wrong}:{line}:1: error[E958]" in err
