"""The assembly model of seed 001, Section III.D (symbols, graphs, renumbering) and the layout of VI.B."""
from __future__ import annotations

import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import grammars
from dsl.assembly import (BAR, SCREW, Connection, ConnectionGraph, ObjectId, PointRef, canonical_symbols,
                          diff_symbols, format_symbol, graph_diff, graph_edges, graph_from_symbols, graph_nodes,
                          load_kit, parse_symbol, parse_symbols, plan_layout, point_position, renumber,
                          same_assembly)
from dsl.assembly import layout_conflicts
from dsl.core.diagnostics import MgError
from seed_fig8 import FIG8



@pytest.fixture(scope="module")
def kit():
    return load_kit(grammars.path("kit.json"))


def test_section_III_D_symbol_names_screw_hole_and_bar():
    c = parse_symbol("1.0-0→0.2-1")
    assert c.source == PointRef(ObjectId(SCREW, 0), 0)
    assert c.target == PointRef(ObjectId(BAR, 2), 1)
    assert format_symbol(c) == "1.0-0→0.2-1"
    assert parse_symbol(" 1.3-0 -> 0.1-2 ") == parse_symbol("1.3-0→0.1-2")


@given(st.tuples(*[st.integers(0, 40)] * 4))
def test_symbol_format_parse_round_trip(nums):
    q, r, y, z = nums
    c = Connection(PointRef(ObjectId(1, q), r), PointRef(ObjectId(0, y), z))
    assert parse_symbol(format_symbol(c)) == c


@pytest.mark.parametrize("bad", ["1.0-0", "1.0-0→0.0", "a.0-0→0.0-0", "2.0-0→0.0-0", ""])
def test_bad_symbol_is_a_located_error(bad):
    with pytest.raises(MgError) as exc:
        parse_symbols(f'# demo\n"1.0-0→0.0-0"  "{bad}"\n', "seq.txt")
    d = exc.value.diagnostics[0]
    assert (d.span.file, d.span.line, d.span.column, d.code) == ("seq.txt", 2, 16, "E801")


def test_parse_symbols_reads_quoted_and_bare_tokens():
    assert [format_symbol(c) for c in parse_symbols('"1.0-0→0.0-0" 1.0-0->0.1-0  # note\n')] == \
        ["1.0-0→0.0-0", "1.0-0→0.1-0"]


def test_section_III_D_graph_has_object_and_point_nodes(kit):
    g = graph_from_symbols(FIG8[0], kit)
    nodes = graph_nodes(g, kit)
    assert sum(n[0] == "object" for n in nodes) == 6
    assert sum(n[0] == "point" for n in nodes) == 3 * 3 + 3 * 1
    edges = graph_edges(g, kit)
    assert sum(e[2] == "connection" for e in edges) == 6
    assert sum(e[2] == "has" for e in edges) == 12


def test_invalid_connections_are_refused(kit):
    with pytest.raises(MgError, match="joins a screw"):
        graph_from_symbols(["0.0-0→0.1-0"], kit)
    with pytest.raises(MgError, match="holes 0..2"):
        graph_from_symbols(["1.0-0→0.0-3"], kit)
    with pytest.raises(MgError, match="already holds"):
        graph_from_symbols(["1.0-0→0.0-0", "1.1-0→0.0-0"], kit)
    with pytest.raises(MgError, match="one connection point"):
        graph_from_symbols(["1.0-1→0.0-0"], kit)


def test_section_IV_D_graph_diff_gives_the_new_symbol(kit):
    before = graph_from_symbols(FIG8[0][:3], kit)
    after = graph_from_symbols(FIG8[0][:4], kit, before.kinds)
    assert diff_symbols(before, after) == (FIG8[0][3],)
    assert graph_diff(after, before).removed == (parse_symbol(FIG8[0][3]),)
    assert diff_symbols(after, after) == ()


def test_fig8_strings_are_canonical_and_the_same_triangle(kit):
    graphs = [graph_from_symbols(s, kit) for s in FIG8]
    for s in FIG8:
        assert canonical_symbols(s, kit) == tuple(s)
    assert same_assembly(graphs[0], graphs[1], kit) and same_assembly(graphs[0], graphs[2], kit)
    assert graphs[0] != graphs[1]  # equal only up to renumbering
    chain = graph_from_symbols(["1.0-0→0.0-0", "1.0-0→0.1-0", "1.1-0→0.0-1", "1.1-0→0.2-0",
                                "1.2-0→0.1-1", "1.2-0→0.2-2"], kit)
    assert not same_assembly(graphs[0], chain, kit)


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_section_IV_D_renumbering_undoes_any_numbering_and_bar_reversal(data):
    kit = load_kit(grammars.path("kit.json"))
    original = [parse_symbol(s) for s in data.draw(st.sampled_from(FIG8))]
    screws = data.draw(st.permutations(range(3)))
    bars = data.draw(st.permutations([5, 7, 9]))
    flips = data.draw(st.lists(st.booleans(), min_size=3, max_size=3))
    bar_kind = kit.bar(kit.default_bar)

    def hole(b, r):
        return bar_kind.mirror(r) if flips[b] else r

    scrambled = [Connection(PointRef(ObjectId(1, screws[c.screw.number]), 0),
                            PointRef(ObjectId(0, bars[c.bar.number]), hole(c.bar.number, c.target.point)))
                 for c in original]
    result = renumber(scrambled, kit)
    assert [format_symbol(c) for c in result.symbols] == [format_symbol(c) for c in original]
    assert len(result.reversed_bars) == sum(flips)
    assert same_assembly(graph_from_symbols(scrambled, kit), graph_from_symbols(original, kit), kit)


def test_kit_geometry_and_load_errors(kit, tmp_path):
    bar = kit.bar(kit.default_bar)
    assert len(bar.holes) == 3 and math.isclose(abs(bar.holes[0] - bar.holes[2]), 0.045)
    assert bar.mirror(0) == 1 and bar.mirror(2) == 2
    with pytest.raises(MgError, match="cannot read"):
        load_kit(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text('{\n  "bars": ,\n}', encoding="utf-8")
    with pytest.raises(MgError) as exc:
        load_kit(bad)
    assert exc.value.diagnostics[0].span.line == 2
    partial = tmp_path / "partial.json"
    partial.write_text(json.dumps({"bars": {}, "default_bar": "bar3", "clearance": 0.02}), encoding="utf-8")
    with pytest.raises(MgError, match="screw"):
        load_kit(partial)


def _assert_connections_coincide(graph: ConnectionGraph, poses, kit):
    kinds = graph.kinds
    for c in graph.connections:
        sx, sy = point_position(poses[c.screw], c.screw, 0, kit)
        hx, hy = point_position(poses[c.bar], c.bar, c.target.point, kit, kinds[c.bar])
        assert math.hypot(sx - hx, sy - hy) < 1e-6, str(c)


def test_section_VI_B_layout_closes_the_fig8_triangle(kit):
    for s in FIG8:
        g = graph_from_symbols(s, kit)
        poses = plan_layout(g, kit)
        _assert_connections_coincide(g, poses, kit)
        assert layout_conflicts(g, poses, kit) == []
        screws = [poses[ObjectId(1, i)] for i in range(3)]
        sides = sorted(math.hypot(a.x - b.x, a.y - b.y) for a, b in
                       [(screws[0], screws[1]), (screws[1], screws[2]), (screws[0], screws[2])])
        assert sides == pytest.approx([0.09] * 3, abs=1e-6)  # equilateral: end holes 0.09 apart
        bars = sorted({round(poses[ObjectId(0, i)].z, 6) for i in range(3)})
        assert len(bars) == 3  # stacked in three layers
        for c in g.connections:  # each head sits on the top bar it joins
            tops = [poses[d.bar].z + 0.006 for d in g.connections if d.screw == c.screw]
            assert poses[c.screw].z == pytest.approx(max(tops))


def test_layout_of_a_tree_and_an_origin(kit):
    from dsl.assembly import Pose
    g = graph_from_symbols(["1.0-0→0.0-0", "1.0-0→0.1-2", "1.1-0→0.1-1", "1.1-0→0.2-0"], kit)
    origin = Pose(0.2, -0.1, 0.5)
    poses = plan_layout(g, kit, origin)
    _assert_connections_coincide(g, poses, kit)
    assert layout_conflicts(g, poses, kit) == []
    first = poses[ObjectId(0, 0)]
    assert (first.x, first.y, first.theta) == pytest.approx((0.2, -0.1, 0.5))
    assert poses[ObjectId(1, 0)].z == pytest.approx(2 * 0.006)  # head on the second bar


def test_loop_that_cannot_close_is_an_error(kit):
    # one screw pair 0.045 apart on bar 0 (holes 0 and 2), 0.09 apart on bar 1 (holes 0 and 1)
    g = graph_from_symbols(["1.0-0→0.0-0", "1.0-0→0.1-0", "1.1-0→0.0-2", "1.1-0→0.1-1"], kit)
    with pytest.raises(MgError, match="cannot be laid out flat"):
        plan_layout(g, kit)


@settings(max_examples=40, deadline=None)
@given(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-math.pi, math.pi),
       st.sets(st.integers(0, 2), min_size=2, max_size=3))
def test_bar_pose_from_its_screws_positions(x, y, theta, holes):
    from dsl.assembly import Pose, bar_pose
    kit = load_kit(grammars.path("kit.json"))
    bar = kit.bar("bar3")
    truth = Pose(x, y, theta)
    pose = bar_pose(bar, {r: truth.apply(bar.holes[r]) for r in holes})
    assert (pose.x, pose.y) == pytest.approx((x, y), abs=1e-9)
    assert math.remainder(pose.theta - theta, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    one = bar_pose(bar, {0: truth.apply(bar.holes[0])}, theta=theta)
    assert (one.x, one.y) == pytest.approx((x, y), abs=1e-9)
    with pytest.raises(ValueError):
        bar_pose(bar, {0: (0.0, 0.0)})


def test_layout_places_each_bar_where_its_screws_are(kit):
    from dsl.assembly import bar_pose
    g = graph_from_symbols(FIG8[0], kit)
    poses = plan_layout(g, kit)
    for b in (o for o in poses if o.type == BAR):
        holes = {c.target.point: (poses[c.screw].x, poses[c.screw].y) for c in g.connections if c.bar == b}
        fit = bar_pose(kit.bar("bar3"), holes)
        assert (fit.x, fit.y) == pytest.approx((poses[b].x, poses[b].y), abs=1e-6)


def test_section_VI_B_a_square_of_four_bars_is_laid_out_square(kit):
    """Four bars joined at their end holes can flex; the layout keeps the right angles, not a thin rhombus."""
    square = ["1.0-0→0.0-0", "1.0-0→0.1-0", "1.1-0→0.1-1", "1.1-0→0.2-0",
              "1.2-0→0.2-1", "1.2-0→0.3-0", "1.3-0→0.3-1", "1.3-0→0.0-1"]
    g = graph_from_symbols(square, kit)
    poses = plan_layout(g, kit)
    _assert_connections_coincide(g, poses, kit)
    headings = [poses[ObjectId(0, k)].theta for k in range(4)]
    for a, b in zip(headings, headings[1:] + headings[:1]):
        assert abs(math.cos(a - b)) == pytest.approx(0.0, abs=1e-6)
