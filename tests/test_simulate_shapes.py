"""`mgc simulate` beyond Fig. 8 (seed 001, Sections V–VI): a closed square of four bars and an open three-bar
chain, learned from demonstrations and reenacted by the arm; an assembly the arm cannot reach is refused up
front with a located error naming the part; the TCP heading sensor reads on through a half turn and the joints
stay within their limits."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dsl
import grammars
from dsl.assembly import ObjectId, graph_from_symbols, load_kit, plan_layout
from dsl.core.diagnostics import MgError
from kinematics import load_urdf
from kinematics.assembly import ASSEMBLY_ORIGIN, REACH, SITE_Y_MAX, AssemblyPlant, loose_layout, site_layout
from mgc.cli import main
from mgc.simulate import SimulateSettings, simulate

SQUARE = dsl.load("grammars/square.mg").automaton_map["square"].strings[0]
CHAIN = dsl.load("grammars/chain.mg").automaton_map["chain"].strings[0]
MODEL = load_urdf(grammars.path("robots", "lwa3.urdf"))


def _assert_reenacted(out: dict, symbols) -> None:
    assert out["status"] == "completed" and out["completed"], out["fault"]
    assert out["graph_matches"] is True and out["collisions"] == []
    assert sorted(c["symbol"] for c in out["connections"]) == sorted(symbols)
    for c in out["connections"]:                        # every connection within 2 mm and 2° of the plan
        assert c["ok"] and c["position_error_mm"] <= 2.0 and c["angle_error_deg"] <= 2.0, c
    parts = sorted({p for s in symbols for p in (f"screw{s[2]}", f"bar{s.split('→')[1][2]}")})
    assert sorted(h["part"] for h in out["handled"]) == parts   # each part grasped once, nothing dragged
    assert all(h["released"] is not None for h in out["handled"])


@pytest.mark.parametrize("name, symbols", [("square", SQUARE), ("chain", CHAIN)])
def test_section_VI_B_learned_shape_is_reenacted(name, symbols, tmp_path, capsys):
    demos = tmp_path / f"{name}.txt"
    demos.write_text(" ".join(f'"{s}"' for s in symbols) + "\n", encoding="utf-8")
    learned = tmp_path / f"{name}.mg"
    assert main(["learn", str(demos), "-o", str(learned)]) == 0
    capsys.readouterr()
    assert main(["simulate", str(learned), "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["string"] == list(symbols)
    _assert_reenacted(out, symbols)
    # the plan lies inside the arm's assembly site: every grasp within reach, every part before the loose rows
    for p in out["planned"].values():
        assert REACH[0] - 1e-9 <= math.hypot(p["x"], p["y"]) <= REACH[1] + 1e-9 and p["y"] <= SITE_Y_MAX


def test_shipped_square_grammar_keeps_the_joints_within_their_limits():
    result = simulate("grammars/square.mg", trace=False)
    _assert_reenacted(result.summary(), SQUARE)
    q = np.array([s["q"] for s in result.log["samples"]])[:, :7]
    assert np.all(q >= MODEL.lower[:7] - 1e-9) and np.all(q <= MODEL.upper[:7] + 1e-9)


def test_tcp_heading_reads_on_through_a_half_turn():
    # the root cause of the reported timeouts: the heading wrapped from +π to −π, so after a half turn of the
    # wrist the guard |x − x_r| < ε compared −π·YAW_SCALE with the reference's +π·YAW_SCALE for ever
    kit = load_kit(grammars.path("kit.json"))
    graph = graph_from_symbols(CHAIN, kit)
    plant = AssemblyPlant(MODEL, kit, graph, {}, {o: np.eye(4) for o, _ in graph.objects})
    start = plant.yaw()
    qdot = np.zeros(7)
    qdot[0], qdot[6] = 0.5, -0.5                       # heading = q1 − q7 for the top-down arm
    for _ in range(400):                               # 4 s: the heading turns by 4 rad, through +π
        plant.step(qdot, 0.01)
    assert plant.yaw() - start == pytest.approx(4.0, abs=1e-6)
    assert plant.x()[3] == pytest.approx(plant.yaw() * 0.1)
    qdot[:] = 0.0
    qdot[6] = -1.0
    for _ in range(300):                               # the wrist stops at its limit, as a real arm's does
        plant.step(qdot, 0.01)
    assert plant.q[6] == pytest.approx(MODEL.lower[6])


def test_site_layout_keeps_an_assembly_that_fits_where_it_was_planned():
    kit = load_kit(grammars.path("kit.json"))
    fig8 = dsl.load("grammars/assembly.mg").automaton_map["fig8"].strings[0]
    layout = site_layout(graph_from_symbols(fig8, kit), kit)
    bar0 = [p for o, p in layout.items() if (o.type, o.number) == (0, 0)][0]
    assert (bar0.x, bar0.y, bar0.theta) == pytest.approx((ASSEMBLY_ORIGIN.x, ASSEMBLY_ORIGIN.y, 0.0))


def test_an_assembly_out_of_reach_is_refused_up_front_naming_the_part(tmp_path, capsys):
    # a chain of twelve bars: no rigid placement keeps it within the LWA3's reach
    symbols = ["1.0-0→0.0-0", "1.0-0→0.1-0"]
    for i in range(1, 11):
        symbols += [f"1.{i}-0→0.{i}-1", f"1.{i}-0→0.{i + 1}-0"]
    source = _write_task(tmp_path / "long.mg", symbols)
    assert main(["simulate", source, "--format", "json"]) == 1
    diags = json.loads(capsys.readouterr().out)["diagnostics"]
    assert diags[0]["code"] == "E805" and diags[0]["file"] == source and diags[0]["line"] == 1
    assert "out of reach" in diags[0]["message"] and "bar1 at (" in diags[0]["message"]


def _write_task(path, symbols) -> str:
    path.write_text("automaton shape strings\n  [" + ", ".join(f'"{s}"' for s in symbols) + "]\n",
                    encoding="utf-8")
    return str(path)


def test_a_loop_too_high_for_its_closing_screw_is_refused_up_front(tmp_path, capsys):
    # a pentagon built around in order: each bar lies on the one before, so the fifth screw would stand 30 mm
    # above bar 0 with a 20 mm shaft
    symbols = ["1.0-0→0.0-0", "1.0-0→0.1-0"]
    for i in range(1, 5):
        symbols += [f"1.{i}-0→0.{i}-1", f"1.{i}-0→0.{(i + 1) % 5}-{0 if i < 4 else 1}"]
    source = _write_task(tmp_path / "pentagon.mg", symbols)
    assert main(["simulate", source, "--format", "json"]) == 1
    diags = json.loads(capsys.readouterr().out)["diagnostics"]
    assert [d["code"] for d in diags] == ["E805"] and diags[0]["file"] == source
    assert "screw4 cannot reach down into bar0" in diags[0]["message"]


def test_a_chain_of_six_bars_takes_its_fifth_screw_from_the_second_row(tmp_path):
    symbols = ["1.0-0→0.0-0", "1.0-0→0.1-0"]
    for i in range(1, 5):
        symbols += [f"1.{i}-0→0.{i}-1", f"1.{i}-0→0.{i + 1}-0"]
    kit = load_kit(grammars.path("kit.json"))
    start = loose_layout(graph_from_symbols(symbols, kit), kit)
    assert start[ObjectId(1, 4)][1, 3] == pytest.approx(0.40)          # the first row holds four screws
    result = simulate(_write_task(tmp_path / "six.mg", symbols), trace=False)
    _assert_reenacted(result.summary(), symbols)


def test_a_move_that_never_settles_is_a_timeout_fault_saying_where(tmp_path):
    # ε = 0: no arm meets it: the guard |x − x_r| < ε never holds, and the fault says which part and how far
    source = _write_task(tmp_path / "one.mg", ["1.0-0→0.0-0"])
    result = simulate(source, settings=SimulateSettings(eps=0.0), trace=False)
    f = result.fault
    assert result.status == "fault" and f["kind"] == "timeout" and f["expected"] == ["[|x - x_r| < eps]"]
    assert "handling screw0: the TCP stopped" in f["message"] and "mm (task coordinates) from x_r" in f["message"]
    assert result.final_qdot == (0.0,) * 7


@settings(max_examples=12, deadline=None)
@given(st.lists(st.tuples(st.sampled_from([0, 1, 2]), st.sampled_from([0, 1, 2])), min_size=1, max_size=5))
def test_site_layout_is_a_rigid_motion_into_the_site(joints):
    # an open chain of bars, bar i's hole a joined to bar i+1's hole b by screw i (holes distinct per bar)
    symbols, used = [], {0: set()}
    for i, (a, b) in enumerate(joints):
        if a in used[i]:
            a = next(h for h in (0, 1, 2) if h not in used[i])
        used[i].add(a)
        used[i + 1] = {b}
        symbols += [f"1.{i}-0→0.{i}-{a}", f"1.{i}-0→0.{i + 1}-{b}"]
    kit = load_kit(grammars.path("kit.json"))
    graph = graph_from_symbols(symbols, kit)
    plan = plan_layout(graph, kit, ASSEMBLY_ORIGIN)
    try:
        site = site_layout(graph, kit)
    except MgError as exc:
        assert exc.diagnostics[0].code == "E805" and "out of reach" in exc.diagnostics[0].message
        return
    for o, p in site.items():
        if o.type == 0 or any(c.screw == o for c in graph.connections):
            assert REACH[0] - 1e-9 <= math.hypot(p.x, p.y) <= REACH[1] + 1e-9
        assert p.y <= SITE_Y_MAX + 1e-9 and p.z == plan[o].z
    names = sorted(plan)
    for a, b in zip(names, names[1:]):                 # distances and relative headings kept: a rigid motion
        assert math.dist((site[a].x, site[a].y), (site[b].x, site[b].y)) == pytest.approx(
            math.dist((plan[a].x, plan[a].y), (plan[b].x, plan[b].y)), abs=1e-9)
        assert math.remainder(site[a].theta - site[b].theta - plan[a].theta + plan[b].theta, 2 * math.pi) \
            == pytest.approx(0.0, abs=1e-9)
