"""The benchmark's generated HDDL problems (benchmarks/hddl_gen.py) are well-formed and plannable: small
instances of each family and order, plans verified and IPC output read back."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))

import hddl_gen as gen  # noqa: E402

from dsl.hddl import format_ipc, import_hddl, parse_ipc, to_document  # noqa: E402
from dsl.htn import plan  # noqa: E402
from dsl.htn.checker import check_plan  # noqa: E402


@pytest.mark.parametrize("problem", [gen.blocks(6), gen.blocks(6, ordered=False), gen.blocks(6, with_goal=True),
                                     gen.transport(3), gen.transport(3, ordered=False)], ids=lambda p: p.name)
def test_generated_problem_plans_and_reads_back(problem):
    imported = import_hddl(problem.domain_text, problem.problem_text, "d.hddl", "p.hddl")
    found = plan(imported.domain, imported.domain.network)
    hidden = [imported.goal_action] if imported.goal_action else []
    document = to_document(parse_ipc(format_ipc(found, imported.hddl, hidden)), imported.domain,
                           rename=imported.mg, hidden=hidden)
    assert check_plan(imported.domain, document) == []
    if problem.family == "transport":
        goals = {(t.args[0], t.args[1]) for t in imported.domain.network.alpha.values()}
        drops = {(a.args[2], a.args[1]) for a in found.actions if a.name == "drop"}
        assert goals <= drops


from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=15, deadline=None)
@given(n=st.integers(2, 7), seed=st.integers(0, 10_000), ordered=st.booleans(), goal=st.booleans())
def test_ipc_round_trip_law_on_random_blocks_worlds(n, seed, ordered, goal):
    """For any generated blocks world: plan → IPC text → parse → plan document is a valid plan of the domain,
    with the same actions and the same decomposition tree."""
    problem = gen.blocks(n, seed=seed, ordered=ordered, with_goal=goal and ordered)
    imported = import_hddl(problem.domain_text, problem.problem_text, "d.hddl", "p.hddl")
    found = plan(imported.domain, imported.domain.network)
    hidden = [imported.goal_action] if imported.goal_action else []
    ipc = parse_ipc(format_ipc(found, imported.hddl, hidden))
    document = to_document(ipc, imported.domain, rename=imported.mg, hidden=hidden)
    assert check_plan(imported.domain, document) == []
    assert [(s["action"], tuple(s["args"])) for s in document["plan"]] == [(a.name, a.args) for a in found.actions]

    def strip(node):
        return {k: (v if k != "children" else [strip(c) for c in v]) for k, v in node.items() if k != "at"}

    assert [strip(t) for t in document["tree"]] == [strip(t) for t in found.to_json()["tree"]]
