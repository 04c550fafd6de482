"""`mgc simulate` (seed 001, Section VI): the 7-DOF arm reenacts Fig. 8's demonstrations through the
pick-and-place grammar of Fig. 13 over Fig. 12's profiles, parsed online, with collision-checked placements."""
from __future__ import annotations

import json

import pytest

import grammars
import dsl
from mgc import shipped
import verify
from dsl.assembly import ObjectId, Pose, graph_from_symbols, load_kit
from mgc.cli import main
from kinematics import CONTACT_TOLERANCE
from mgc.simulate import simulate

FIG8 = dsl.load("grammars/assembly.mg").automaton_map["fig8"].strings


@pytest.fixture
def one(tmp_path):
    """A task of one connection: screw 0 into hole 0 of bar 0 (the shipped pick_place grammar runs it)."""
    path = tmp_path / "one.mg"
    path.write_text('automaton one strings\n  ["1.0-0→0.0-0"]\n', encoding="utf-8")
    return str(path)


@pytest.mark.parametrize("index", [0, 1, 2])
def test_section_VI_B_fig8_strings_reenacted(index):
    string = FIG8[index]
    result = simulate("grammars/assembly.mg", list(string), trace=False)
    assert result.status == "completed", result.fault
    assert result.graph_matches and result.collisions == ()
    assert [c["symbol"] for c in result.connections] == sorted(c["symbol"] for c in result.connections)
    assert len(result.connections) == 6
    for c in result.connections:                      # every connection within 2 mm and 2° of the plan
        assert c["ok"] and c["position_error_mm"] <= 2.0 and c["angle_error_deg"] <= 2.0, c
    # nothing is dragged: each of the six parts is grasped once and released once, in the grammar's order
    handled = [h["part"] for h in result.handled]
    assert sorted(handled) == sorted(["bar0", "bar1", "bar2", "screw0", "screw1", "screw2"])
    assert all(h["released"] is not None and h["released"] > h["grasped"] for h in result.handled)
    assert handled[:2] == ["screw0", "bar0"]          # Fig. 13: o_i first, then o_k
    assert result.completed
    # every part rests on what is below it within the contact tolerance (issue 19: the first bar lay 0.3 mm
    # inside the table, hidden because bar/table was an allowed pair whatever the depth)
    released = [c for c in result.contacts if c["time"] > 0.0]
    assert any({c["a"], c["b"]} == {"bar0", "table"} for c in released)
    assert all(c["allowed"] and c["depth"] <= CONTACT_TOLERANCE for c in result.contacts)
    assert all(result.parts[b]["z"] >= -CONTACT_TOLERANCE for b in ("bar0", "bar1", "bar2"))


def test_section_VI_B_single_pick_and_place_trace(one):
    result = simulate(one)
    assert result.completed
    expanded = [e.production.split(" →")[0] for e in result.trace if e.event == "expand"]
    assert expanded[:9] == ["<task_0>", "<connect(o_i, c_j, o_k, c_l)>", "<P(o)>", "<pick(o, x_o)>",
                            "<move(x_g)>", "<T1>", "<T2>", "<T3>", "<T4>"]
    tokens = [e.token for e in result.trace if e.event == "token"]
    assert tokens[0] == "1.0-0→0.0-0" and "[not placed(o_i)]" in tokens
    assert tokens.count("[holding(o)]") == 2 and tokens.count("[released(o)]") == 2   # screw, then bar
    assert tokens.count("[|x - x_r| < eps]") == 12                                   # 6 moves per part
    assert "[placed(o_i) and not placed(o_k)]" in tokens
    rules = {e.rule for e in result.trace if e.event == "action"}
    assert "trapezoid(x_g)" in rules and "close(o)" in rules and "open(o)" in rules
    assert result.trace[-1].event == "accept"
    assert [h["part"] for h in result.handled] == ["screw0", "bar0"]


def test_a_prefix_of_a_plan_ends_in_an_incomplete_fault():
    result = simulate("grammars/assembly.mg", "1.0-0→0.0-0", trace=False)
    assert result.status == "fault" and result.fault["kind"] == "incomplete"
    assert result.connections[0]["ok"] and not result.completed


def test_unexpected_symbol_is_a_fault_that_stops_the_arm():
    result = simulate("grammars/assembly.mg", ["1.0-0→0.0-0", "1.2-0→0.2-1"], trace=False)
    assert result.status == "fault" and not result.completed
    f = result.fault
    assert f["kind"] == "unexpected_token" and f["token"] == "1.2-0→0.2-1"
    assert f["stack"] == ["<task_1>"] and set(f["expected"]) == {"1.0-0→0.1-0", "1.1-0→0.0-1"}
    assert result.final_qdot == (0.0,) * 7                     # the arm stopped: zero joint velocity
    assert result.connections and result.connections[0]["ok"]  # the first connection had been made


def test_supervisor_blocks_a_forbidden_symbol():
    # the regex specification admits the string, the learned Fig. 8 automaton supervising it does not
    result = simulate("grammars/assembly.mg", ["1.0-0→0.0-0", "1.2-0→0.1-0"], automaton="first_and_last",
                      supervisor="fig8", trace=False)
    f = result.fault
    assert result.status == "fault" and f["kind"] == "supervisor" and f["token"] == "1.2-0→0.1-0"
    assert "forbids 1.2-0→0.1-0" in f["message"]
    assert result.final_qdot == (0.0,) * 7
    assert [h["part"] for h in result.handled] == ["screw0", "bar0"]   # nothing of the refused symbol moved


def test_colliding_placement_is_refused_before_the_first_move():
    in_the_way = [(ObjectId(1, 2), Pose(0.45, -0.17, 0.0, 0.02))]      # screw 2 standing where bar 0 goes
    result = simulate("grammars/assembly.mg", obstacles=in_the_way, trace=False)
    assert result.status == "refused" and result.ticks == 0 and result.handled == ()
    assert result.collisions == ({"kind": "placement", "objects": ["bar0", "screw2"]},)
    assert "bar0 with screw2" in result.fault["message"]


def test_colliding_placement_is_refused_by_the_running_grammar():
    in_the_way = [(ObjectId(1, 2), Pose(0.45, -0.17, 0.0, 0.02))]
    result = simulate("grammars/assembly.mg", obstacles=in_the_way, trace=False, precheck=False)
    f = result.fault
    assert result.status == "fault" and f["kind"] == "refused" and set(f["objects"]) == {"bar0", "screw2"}
    assert "<place(o, release(o))>" in f["stack"] or any("release" in s for s in f["stack"])
    assert result.final_qdot == (0.0,) * 7
    assert [h["part"] for h in result.handled] == ["screw0", "bar0"] and result.handled[-1]["released"] is None


def test_cli_json_summary_and_files(one, tmp_path, capsys):
    code = main(["simulate", one, "--string", "1.0-0→0.0-0", "--format", "json", "--out", str(tmp_path / "o")])
    tmp_path = tmp_path / "o"
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["graph_matches"] is True and out["collisions"] == []
    assert out["string"] == ["1.0-0→0.0-0"] and out["status"] == "completed"
    assert {"connections", "parts", "planned", "fault", "ticks", "files"} <= set(out)
    assert (tmp_path / "assembly.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    log = json.loads((tmp_path / "trajectory.json").read_text())
    assert len(log["joints"]) == 8 and log["samples"][0]["time"] == 0.0
    assert json.loads((tmp_path / "summary.json").read_text())["graph_matches"] is True
    assert json.loads((tmp_path / "trace.json").read_text())[0]["event"] == "expand"


def test_cli_trace_and_bad_string(one, capsys):
    assert main(["simulate", one, "--trace"]) == 0
    text = capsys.readouterr().out
    assert "expand" in text and "<T1> → [t >= t0]" in text and "graph matches the demonstration: yes" in text
    assert main(["simulate", "grammars/assembly.mg", "--string", "nonsense", "--format", "json"]) == 1
    diags = json.loads(capsys.readouterr().out)["diagnostics"]
    assert diags[0]["code"] == "E801"


def test_learned_mg_file_is_reenacted(tmp_path, capsys):
    learned = tmp_path / "fig8_task.mg"
    assert main(["learn", "grammars/demos/fig8.txt", "-o", str(learned)]) == 0
    capsys.readouterr()
    result = simulate(str(learned), trace=False)   # only an automaton: the shipped pick_place grammar runs
    assert result.completed and result.graph_matches and len(result.connections) == 6


def test_verify_reports_collision_free_placements_and_paths():
    report = verify.run(dsl.load("grammars/assembly.mg"), shipped.verify_options())
    found = [r for r in report.results if r.rule == "assembly.collision_free"]
    assert len(found) == 1 and found[0].status.value == "pass" and found[0].subject == "fig8"
    assert found[0].details["placements"] == 6 and found[0].details["paths"] == 36


def test_static_check_names_the_objects_of_a_collision():
    from kinematics import Gains, load_urdf
    from kinematics.assembly import loose_layout, part_transform, static_check

    kit = load_kit(grammars.path("kit.json"))
    string = list(FIG8[0])
    graph = graph_from_symbols(string, kit)
    start = dict(loose_layout(graph, kit))
    start[ObjectId(1, 2)] = part_transform(Pose(0.45, -0.17, 0.0, 0.02))
    model = load_urdf(grammars.path("robots", "lwa3.urdf"))
    report = static_check(model, kit, string, Gains(k_x=12.0, k_q=0.5), 0.3, 0.8, start=start)
    assert not report.free
    first = report.findings[0]
    assert first.kind == "placement" and first.part == "bar0" and first.objects == ("screw2",)
    assert "placing bar0 collides: screw2" == str(first)


def test_verify_claim_collision_free_through_the_cli(tmp_path, capsys):
    source = tmp_path / "task.mg"
    source.write_text('automaton one strings\n  ["1.0-0→0.0-0"]\n'
                      'automaton words strings\n  ["a", "b"]\n'
                      "check one collision_free 1\ncheck words collision_free\n", encoding="utf-8")
    code = main(["verify", str(source), "--format", "json"])
    report = json.loads(capsys.readouterr().out)
    by = {(r["claim"], r["origin"]): r for r in report["results"]}
    claim = by[("one collision_free 1", "claim")]
    assert claim["status"] == "pass" and claim["details"]["placements"] == 2 and claim["details"]["paths"] == 12
    assert by[("words collision_free", "claim")]["status"] == "error"      # not an assembly automaton
    assert ("one collision_free", "builtin") not in by  # the claim asks for it: the built-in is superseded
    assert by[("one reachable", "builtin")]["status"] == "pass"
    assert code == 1                                                         # the undecidable claim fails the run
