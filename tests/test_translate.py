"""Logical forms → task networks (seed 000, Definition 3), and the three levels of Fig. 1 (Section III.A)."""
from __future__ import annotations

import itertools

import networkx as nx
import pytest

import dsl
import grammars
from dsl.ccg import parse_command
from dsl.core.diagnostics import MgError
from dsl.core.network import TaskInstance, TaskNetwork
from dsl.frontend.parser import parse_term
from dsl.ccg.translate import to_task_network


@pytest.fixture(scope="module")
def pick_up():
    return dsl.load(grammars.path("pick_up.mg"))


@pytest.fixture(scope="module")
def tabletop():
    return dsl.load(grammars.path("tabletop.mg"))


def test_seq_orders_and_and_leaves_unordered(tabletop):
    lf = parse_term("seq(GO_TO(the(and(blue, block))), and(SEARCH(ball1), SEARCH(green_big)), grasp(ball1))")
    net = to_task_network(tabletop, lf)
    assert [str(net.alpha[l]) for l in net.labels] == ["GO_TO(blue_small)", "SEARCH(ball1)", "SEARCH(green_big)",
                                                       "grasp(ball1)"]
    t1, t2, t3, t4 = net.labels
    assert net.precedes(t1, t2) and net.precedes(t1, t3) and net.precedes(t2, t4) and net.precedes(t3, t4)
    assert not net.precedes(t2, t3) and not net.precedes(t3, t2)


def test_conjoined_noun_phrases_distribute_into_unordered_tasks(tabletop):
    net = to_task_network(tabletop, parse_term("pick_up(and(the(and(blue, block)), ball1, a(and(red, block))))"))
    assert [str(net.alpha[l]) for l in net.labels] == ["pick_up(blue_small)", "pick_up(ball1)", "pick_up(red_big)"]
    assert net.order == frozenset()


def test_every_and_pronoun(tabletop):
    net = to_task_network(tabletop, parse_term("seq(GO_TO(every(and(small, block))), SEARCH(it))"))
    assert [str(net.alpha[l]) for l in net.labels] == ["GO_TO(red_small)", "GO_TO(blue_small)",
                                                       "SEARCH(blue_small)"]
    with pytest.raises(MgError) as info:
        to_task_network(tabletop, parse_term("SEARCH(it)"))
    assert info.value.diagnostics[0].code == "E610"


def test_relations_and_negation_in_descriptions(tabletop):
    on_table = "the(and(block, small, on(the(table))))"
    assert to_task_network(tabletop, parse_term(f"SEARCH({on_table})")).alpha["t1"].args == ("blue_small",)
    not_red = "the(and(block, big, not(red)))"
    assert to_task_network(tabletop, parse_term(f"SEARCH({not_red})")).alpha["t1"].args == ("green_big",)
    with pytest.raises(MgError) as info:
        to_task_network(tabletop, parse_term("SEARCH(the(seq(block)))"))
    assert info.value.diagnostics[0].code == "E608"


# ----------------------------------------------------------------------------------------------- Fig. 1


def _decompositions(domain, network: TaskNetwork):
    """Every primitive network reachable by Definition 5 (method preconditions ignored: "admitted by")."""
    compound = [l for l in network.labels if network.alpha[l].name in domain.task_map]
    if not compound:
        yield network
        return
    label = compound[0]
    task = network.alpha[label]
    for method in domain.methods_by_task[task.name]:
        binding = dict(zip(method.task_args, task.args))
        fresh = {s.label: f"{label}.{s.label}" for s in method.subtasks}
        alpha = {l: network.alpha[l] for l in network.labels if l != label}
        alpha.update({fresh[s.label]: TaskInstance(s.task, tuple(binding.get(a, a) for a in s.args))
                      for s in method.subtasks})
        order = {(a, b) for a, b in network.order if label not in (a, b)}
        order |= {(fresh[a], fresh[b]) for a, b in method.order}
        order |= {(a, fresh[s.label]) for a, b in network.order if b == label for s in method.subtasks}
        order |= {(fresh[s.label], b) for a, b in network.order if a == label for s in method.subtasks}
        labels = tuple(l for l in network.labels if l != label) + tuple(fresh[s.label] for s in method.subtasks)
        yield from _decompositions(domain, TaskNetwork(labels, alpha, frozenset(order)))


def _linearizations(domain, network: TaskNetwork) -> set[tuple[str, ...]]:
    plans = set()
    for primitive in _decompositions(domain, network):
        graph = nx.DiGraph()
        graph.add_nodes_from(primitive.labels)
        graph.add_edges_from(primitive.order)
        for order in nx.all_topological_sorts(graph):
            plans.add(tuple(str(primitive.alpha[l]) for l in order))
    return plans


LEVEL_0 = "robot pick up the wooden block from the ground"
LEVEL_1 = "move to the block then search the block then grasp the block then lift up the block"
LEVEL_2 = ("move to the block then search the block then reach out to the block then close fingers "
           "then lift up the block")
SEED_PLAN = ("GO_TO(block1)", "SEARCH(block1)", "MOVE_HAND_TO(block1)", "CLOSE_FINGERS(block1)",
             "MOVE_HAND_UP(block1)")


def test_figure_1_three_levels_of_one_command(pick_up):
    networks = []
    for text in (LEVEL_0, LEVEL_1, LEVEL_2):
        result = parse_command(pick_up, text)
        assert result.ok, (text, result.errors)
        networks.append(result.network)
    level0, level1, level2 = (_linearizations(pick_up, n) for n in networks)
    # level 0 admits GO_TO and SEARCH in either order, and (with the "near" method) skipping GO_TO
    assert SEED_PLAN in level0
    assert ("SEARCH(block1)", "GO_TO(block1)") + SEED_PLAN[2:] in level0
    assert SEED_PLAN[1:] in level0
    # the step-by-step commands fix one of those linearizations
    assert level1 == level2 == {SEED_PLAN}
    assert level1 <= level0 and level2 <= level0
    assert [str(networks[2].alpha[l]) for l in networks[2].labels] == list(SEED_PLAN)


def test_figure_1_level_plans_from_the_planner_are_admitted_by_level_0(pick_up):
    htn = pytest.importorskip("dsl.htn")
    level0 = _linearizations(pick_up, parse_command(pick_up, LEVEL_0).network)
    for text in (LEVEL_0, LEVEL_1, LEVEL_2):
        found = htn.plan(pick_up, parse_command(pick_up, text).network)
        actions = tuple(f"{a.name}({', '.join(a.args)})" for a in found.actions)
        assert actions in level0


def test_level_1_with_reordered_search_is_still_admitted(pick_up):
    text = "search the block then move to the block then grasp the block then lift up the block"
    [plan] = _linearizations(pick_up, parse_command(pick_up, text).network)
    assert plan in _linearizations(pick_up, parse_command(pick_up, LEVEL_0).network)
    wrong = "grasp the block then move to the block then search the block then lift up the block"
    [bad] = _linearizations(pick_up, parse_command(pick_up, wrong).network)
    assert bad not in _linearizations(pick_up, parse_command(pick_up, LEVEL_0).network)


def test_decomposition_helper_matches_definition_5(pick_up):
    net = TaskNetwork.build([("g", TaskInstance("grasp", ("block1",))),
                             ("u", TaskInstance("MOVE_HAND_UP", ("block1",)))], [("g", "u")])
    [primitive] = list(_decompositions(pick_up, net))
    assert sorted(primitive.closure()) == [("g.close_fingers", "u"), ("g.reach_out", "g.close_fingers"),
                                           ("g.reach_out", "u")]
    assert list(itertools.islice(_linearizations(pick_up, net), 2)) == [
        ("MOVE_HAND_TO(block1)", "CLOSE_FINGERS(block1)", "MOVE_HAND_UP(block1)")]


SUB_SENTENCES = ("Robot move to near the block. Then, robot search the grasp point. Then, robot grasp the block. "
                 "Then, robot lift up the block.")
SUB_SENTENCES_3 = "Robot move (right) hand to the block. Then, robot close fingers."


def test_section_III_A_sub_sentences(pick_up):
    whole = parse_command(pick_up, SUB_SENTENCES)
    assert whole.ok, whole.errors
    [plan] = _linearizations(pick_up, whole.network)
    assert plan in _linearizations(pick_up, parse_command(pick_up, LEVEL_0).network)
    grasp = parse_command(pick_up, SUB_SENTENCES_3)
    assert grasp.ok
    assert _linearizations(pick_up, grasp.network) == {("MOVE_HAND_TO(block1)", "CLOSE_FINGERS(block1)")}
