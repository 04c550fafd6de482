"""The example grammars beyond the seeds: the two-bar L of grammars/l_shape.mg is reenacted by the arm (seed
001, Section VI) and verified; put_on_table.mg (docs/tutorial.md) plans and verifies its claims."""
from __future__ import annotations

import dsl
import grammars
import verify
from mgc.simulate import simulate


def test_section_VI_l_shape_is_reenacted_with_matching_graph():
    result = simulate(grammars.path("l_shape.mg"))
    assert result.string == ("1.0-0→0.0-0", "1.0-0→0.1-0")
    assert result.status == "completed" and result.completed and result.graph_matches
    assert result.collisions == () and result.placements_checked == 3


def test_example_grammars_verify():
    for name in ("l_shape.mg", "put_on_table.mg"):
        report = verify.run(dsl.load(grammars.path(name)), verify.VerifyOptions())
        assert report.ok and report.summary()["fail"] == 0 and report.summary()["pass"] >= 2, name
