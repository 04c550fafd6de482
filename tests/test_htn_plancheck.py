"""The independent plan checker `dsl.htn.checker`: valid plans pass, tampered plans and trees are rejected."""
from __future__ import annotations

import copy
from pathlib import Path

import dsl
from dsl.htn import parse_task, plan, task_network
from dsl.core.ir import Domain, Method, Operator, Subtask, TaskDecl
from dsl.htn.checker import check_plan

HERE = Path(__file__).parent / "fixtures" / "htn"


def seed_document():
    domain = dsl.load(str(HERE / "seed.mg"))
    found = plan(domain, task_network(domain, [parse_task("pick_up(block1)")]))
    return domain, found.to_json()


def messages(domain, doc) -> str:
    return "\n".join(str(p) for p in check_plan(domain, doc))


def test_valid_plan_has_no_problems():
    domain, doc = seed_document()
    assert check_plan(domain, doc) == []


def test_other_interleaving_is_valid_too():
    domain, doc = seed_document()
    doc["plan"][0], doc["plan"][1] = doc["plan"][1], doc["plan"][0]
    move, search = doc["tree"][0]["children"][:2]
    move["step"], search["step"] = search["step"], move["step"]
    assert check_plan(domain, doc) == []


def test_tampered_plan_is_rejected():
    domain, doc = seed_document()
    # MOVE_HAND_TO before SEARCH: a precondition fails; the tree still claims the old steps.
    bad = copy.deepcopy(doc)
    bad["plan"][1], bad["plan"][2] = bad["plan"][2], bad["plan"][1]
    text = messages(domain, bad)
    assert "plan[1]: MOVE_HAND_TO(block1): precondition located(block1) does not hold after 1 action(s)" in text
    assert "plan step 1 is MOVE_HAND_TO(block1)" in text
    # a different object, an unknown action, a missing step
    bad = copy.deepcopy(doc)
    bad["plan"][4]["args"] = ["block2"]
    assert "precondition grasped(block2) does not hold" in messages(domain, bad)
    bad = copy.deepcopy(doc)
    bad["plan"][0]["action"] = "TELEPORT"
    assert "TELEPORT is not an operator" in messages(domain, bad)
    bad = copy.deepcopy(doc)
    del bad["plan"][4]
    assert "'step' must index the plan" in messages(domain, bad)
    bad = copy.deepcopy(doc)
    bad["plan"].append({"action": "GO_TO", "args": ["ball1"]})
    assert "plan[5]: action belongs to no leaf of the tree" in messages(domain, bad)


def test_tampered_tree_is_rejected():
    domain, doc = seed_document()
    root = doc["tree"][0]
    cases = []
    bad = copy.deepcopy(doc); bad["tree"][0]["method"] = "m_grasp"
    cases.append((bad, "method m_grasp decomposes grasp, not pick_up"))
    bad = copy.deepcopy(doc); bad["tree"][0]["method"] = "m_fly"
    cases.append((bad, "no method named 'm_fly'"))
    bad = copy.deepcopy(doc); bad["tree"][0]["binding"] = {"o": "ground"}
    cases.append((bad, "does not match under the binding"))
    bad = copy.deepcopy(doc); bad["tree"][0]["binding"] = {"o": "block1", "z": "block2"}
    cases.append((bad, "z is not a variable of method m_pickup"))
    bad = copy.deepcopy(doc); del bad["tree"][0]["children"][3]
    cases.append((bad, "subtask lift_up of method m_pickup missing"))
    bad = copy.deepcopy(doc); bad["tree"][0]["children"][2]["args"] = ["block2"]
    cases.append((bad, "is grasp(block2) but method m_pickup gives grasp(block1)"))
    bad = copy.deepcopy(doc); bad["tree"][0]["children"][2]["children"][0]["step"] = 0
    cases.append((bad, "plan step 0 already belongs to"))
    bad = copy.deepcopy(doc); bad["tree"][0]["task"] = "grasp"
    cases.append((bad, "root does not match network task pick_up(block1)"))
    bad = copy.deepcopy(doc); bad["tree"] = []
    cases.append((bad, "network task missing from the tree"))
    bad = copy.deepcopy(doc); bad["tree"][0]["children"][2]["at"] = 3
    cases.append((bad, "method applied after 3 action(s), but its first action is step 2"))
    bad = copy.deepcopy(doc); bad["tree"][0]["children"][2]["at"] = 1
    cases.append((bad, "a task ordered before it ends at step 1"))
    for bad, expect in cases:
        assert expect in messages(domain, bad), expect
    assert root == doc["tree"][0]


# --------------------------------------------------------------------------- order, independent of preconditions

def order_domain() -> Domain:
    """T = a: A ≺ g: G; G = x: X ≺ y: Y — no preconditions at all, so only the order can be wrong."""
    ops = tuple(Operator(n) for n in ("A", "X", "Y"))
    return Domain("order", operators=ops, tasks=(TaskDecl("T"), TaskDecl("G")), methods=(
        Method("mt", "T", (), (), (), (Subtask("a", "A"), Subtask("g", "G")), (("a", "g"),)),
        Method("mg", "G", (), (), (), (Subtask("x", "X"), Subtask("y", "Y")), (("x", "y"),))))


def order_document(steps: dict[str, int], plan_names: list[str], at_g: int = 1) -> dict:
    return {
        "plan": [{"action": n, "args": []} for n in plan_names],
        "network": {"tasks": [{"id": "t", "task": "T", "args": []}], "order": []},
        "tree": [{"label": "t", "task": "T", "args": [], "method": "mt", "binding": {}, "at": 0, "children": [
            {"label": "a", "task": "A", "args": [], "step": steps["a"]},
            {"label": "g", "task": "G", "args": [], "method": "mg", "binding": {}, "at": at_g, "children": [
                {"label": "x", "task": "X", "args": [], "step": steps["x"]},
                {"label": "y", "task": "Y", "args": [], "step": steps["y"]}]}]}],
    }


def test_order_valid():
    assert check_plan(order_domain(), order_document({"a": 0, "x": 1, "y": 2}, ["A", "X", "Y"])) == []


def test_inherited_ordering_violation_is_found():
    """a ≺ g is inherited by g's subtasks (Definition 5): X before A violates it."""
    doc = order_document({"x": 0, "a": 1, "y": 2}, ["X", "A", "Y"], at_g=0)
    text = messages(order_domain(), doc)
    assert "ordering a < g violated: step 1 of a is not before step 0 of g" in text


def test_method_ordering_violation_is_found():
    doc = order_document({"a": 0, "y": 1, "x": 2}, ["A", "Y", "X"])
    assert "ordering x < y violated" in messages(order_domain(), doc)


def test_malformed_documents_are_problems_not_crashes():
    domain = order_domain()
    assert "plan: missing" in messages(domain, {})
    assert "expected {" in messages(domain, {"plan": [3], "network": {"tasks": []}, "tree": []})
    doc = order_document({"a": 0, "x": 1, "y": 2}, ["A", "X", "Y"])
    doc["tree"][0]["children"][1]["at"] = "soon"
    assert "'at' must be a step number" in messages(domain, doc)
