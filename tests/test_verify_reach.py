"""`mgc verify` makes `mgc simulate`'s up-front reach checks statically (issue 7; seed 001, Section VI): the
layout fits the arm's site, every screw reaches into the bars it joins, every planned and loose grasp has an
IK solution within the joint limits — by the same functions (`kinematics.assembly.up_front_reach`)."""
from __future__ import annotations

import json

import pytest

import grammars
from dsl.assembly import ObjectId, Pose, graph_from_symbols, load_kit
from kinematics import load_urdf
from kinematics.assembly import loose_layout, part_transform, site_layout, up_front_reach
from mgc.cli import main

FIXTURES = "tests/fixtures/verify"


def _verify(capsys, path: str) -> tuple[int, dict]:
    code = main(["verify", path, "--format", "json"])
    return code, json.loads(capsys.readouterr().out)


def _one(report: dict, rule: str, origin: str) -> dict:
    found = [r for r in report["results"] if r["rule"] == rule and r["origin"] == origin]
    assert len(found) == 1, found
    return found[0]


@pytest.mark.parametrize("name", ["assembly", "l_shape", "square", "chain"])
def test_shipped_assembly_grammars_are_reachable_and_collision_free(capsys, name):
    code, report = _verify(capsys, f"grammars/{name}.mg")
    assert code == 0 and report["ok"]
    reach = _one(report, "assembly.reachable", "builtin")
    assert reach["status"] == "pass" and "within the arm's reach" in reach["message"]
    assert _one(report, "assembly.collision_free", "builtin")["status"] == "pass"


def test_a_loop_too_high_for_its_closing_screw_fails_verify_naming_the_screw_and_joint(capsys):
    path = f"{FIXTURES}/reach_pentagon_fail.mg"
    code, report = _verify(capsys, path)
    assert code == 1 and not report["ok"]
    claim = _one(report, "assembly.collision_free", "claim")
    assert claim["status"] == "fail" and claim["span"]["file"] == path and claim["span"]["line"] == 5
    assert "screw4 cannot reach down into bar0" in claim["message"]
    assert claim["details"]["code"] == "E805" and claim["details"]["parts"] == ["screw4"]
    assert claim["details"]["joints"] == ["screw4→bar0"]
    builtin = _one(report, "assembly.reachable", "builtin")
    assert builtin["status"] == "fail" and builtin["span"]["line"] == 2       # the automaton's span
    assert builtin["message"] == claim["message"]
    # the claim asks for collision_free itself: the built-in of the same rule is superseded, not repeated
    assert not [r for r in report["results"] if r["rule"] == "assembly.collision_free" and r["origin"] == "builtin"]


def test_verify_and_simulate_refuse_the_pentagon_with_the_same_message(capsys):
    path = f"{FIXTURES}/reach_pentagon_fail.mg"
    _, report = _verify(capsys, path)
    assert main(["simulate", path, "--format", "json"]) == 1
    diags = json.loads(capsys.readouterr().out)["diagnostics"]
    assert [d["code"] for d in diags] == ["E805"]
    assert _one(report, "assembly.reachable", "builtin")["details"]["problems"][0]["message"] == diags[0]["message"]


def test_a_chain_out_of_the_site_fails_verify_naming_the_parts(capsys):
    path = f"{FIXTURES}/reach_chain_fail.mg"
    code, report = _verify(capsys, path)
    assert code == 1
    claim = _one(report, "assembly.collision_free", "claim")
    assert claim["status"] == "fail" and claim["details"]["code"] == "E805"
    assert "out of reach" in claim["message"] and "bar1 at (" in claim["message"]
    assert _one(report, "assembly.reachable", "builtin")["status"] == "fail"


def test_sarif_reports_the_reach_failure_at_the_claim(capsys):
    assert main(["verify", f"{FIXTURES}/reach_pentagon_fail.mg", "--format", "sarif"]) == 1
    run = json.loads(capsys.readouterr().out)["runs"][0]
    hits = [r for r in run["results"] if "screw4 cannot reach down into bar0" in r["message"]["text"]]
    assert {r["ruleId"] for r in hits} == {"assembly.collision_free", "assembly.reachable"}
    lines = sorted(r["locations"][0]["physicalLocation"]["region"]["startLine"] for r in hits)
    assert lines == [2, 5]


def test_up_front_reach_names_a_loose_part_no_arm_configuration_reaches_and_the_joints_at_their_limits():
    kit = load_kit(grammars.path("kit.json"))
    model = load_urdf(grammars.path("robots", "lwa3.urdf"))
    graph = graph_from_symbols(["1.0-0→0.0-0", "1.0-0→0.1-0"], kit)
    layout = site_layout(graph, kit)
    start = loose_layout(graph, kit)
    assert up_front_reach(model, kit, graph, layout, start) == []
    start[ObjectId(1, 0)] = part_transform(Pose(0.0, 0.9, 0.0))              # 0.9 m out: past the arm
    problems = up_front_reach(model, kit, graph, layout, start)
    assert [p.part for p in problems] == ["screw0"]
    assert "screw0 start at (0.000, 0.900) m" in problems[0].message
    assert "out of the arm's reach" in problems[0].message
    assert "missed by" in problems[0].message          # the best residual of the closest configuration
    assert all(j in model.dof_names for j in problems[0].joints)   # a stretched arm need not sit at a limit
    assert all(j in problems[0].message for j in problems[0].joints)
