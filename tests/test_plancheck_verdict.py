"""The checker's verdict (`dsl.htn.verdict`) is sound: it accepts a plan only when the diagnosing pass
finds nothing wrong with it, and it accepts what the planner produces (so that the lean pass is the one
that runs on every `plan` call).

Documents are the planner's plans on several domains, tampered with by hypothesis: a value anywhere in the
document replaced (another string of the same document, a neighbouring integer, a value of another JSON
type), a key deleted, two list items swapped, an item dropped or duplicated — and edits that keep the
document consistent but break what it claims: two plan steps swapped together with their leaves, a method's
`at` moved. One to three edits each.
"""
from __future__ import annotations

import copy
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import dsl
from dsl.htn import parse_task, plan, task_network
from dsl.core.ir import Atom, Domain, Method, ObjectDecl, Operator, Param, PredicateDecl, Subtask, TaskDecl, TypeDecl
from dsl.htn.checker import check_plan, diagnose_plan
from dsl.htn import Plan
from dsl.htn.verdict import plan_is_valid, result_is_valid
from tests.htn_domains import interleave_domain, stack_domain

ROOT = Path(__file__).resolve().parents[1]


def _order_only_domain() -> Domain:
    """Two actions without preconditions, ordered only by the method: only the order makes a swap invalid."""
    return Domain("order_only", operators=(Operator("o1"), Operator("o2")), tasks=(TaskDecl("pair"),),
                  methods=(Method("m", "pair", (), (), (), (Subtask("x", "o1"), Subtask("y", "o2")),
                                  (("x", "y"),)),))


def _window_domain() -> Domain:
    """`job`'s method needs p, which the unordered `kill` deletes: the plan kill, use is valid only with the
    method applied before kill — moving its `at` one step breaks nothing but that precondition."""
    return Domain("window", predicates=(PredicateDecl("p"),), init=(Atom("p"),),
                  operators=(Operator("kill", delete=(Atom("p"),)), Operator("use")),
                  tasks=(TaskDecl("top"), TaskDecl("job")),
                  methods=(Method("mt", "top", (), (), (), (Subtask("k", "kill"), Subtask("j", "job"))),
                           Method("mj", "job", (), (), (Atom("p"),), (Subtask("s", "use"),))))


_PLANS: list = []


def _planned(domain, tasks, ordered=True):
    found = plan(domain, task_network(domain, [parse_task(t) for t in tasks], ordered))
    _PLANS.append(found)
    return domain, found.to_json()


def _touch_domain() -> Domain:
    """`touch(o)` has no precondition and no effect: a leaf retargeted to another object (with its plan step)
    is wrong only because the method's binding gives another argument."""
    return Domain("touch", types=(TypeDecl("thing"),), objects=(ObjectDecl("a", "thing"), ObjectDecl("b", "thing")),
                  operators=(Operator("touch", (Param("o", "thing"),)),),
                  tasks=(TaskDecl("job", (Param("o", "thing"),)),),
                  methods=(Method("m", "job", ("o",), (Param("o", "thing"),), (), (Subtask("s", "touch", ("o",)),)),))


def _documents():
    out = []
    touch = _touch_domain()
    out.append(_planned(touch, ["job(a)", "job(b)"]))
    window = _window_domain()
    out.append(_planned(window, ["top"]))
    order_only = _order_only_domain()
    out.append(_planned(order_only, ["pair", "pair"]))
    seed = dsl.load(str(ROOT / "tests" / "fixtures" / "htn" / "seed.mg"))
    out.append(_planned(seed, ["pick_up(block1)"]))
    blocks = dsl.load(str(ROOT / "benchmarks" / "blocks" / "bw_05_2.mg"))
    out.append(_planned(blocks, ["solve"]))
    stack = stack_domain(3)
    out.append(_planned(stack, ["clear_all", "clear_all"]))
    both = interleave_domain()
    out.append(_planned(both, ["both(x)"]))
    for name in ("tabletop.mg", "put_on_table.mg"):
        domain = dsl.load(str(ROOT / "grammars" / name))
        task = next(iter(domain.task_map.values()))
        if not task.params:
            out.append(_planned(domain, [task.name]))
    return out


DOCUMENTS = _documents()
PLANS = {id(doc): found for (_, doc), found in zip(DOCUMENTS, _PLANS)}


def _paths(value, prefix=()):
    """Every path (tuple of keys and indices) to a value inside the document."""
    yield prefix
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _paths(v, prefix + (i,))


def _strings(value):
    if isinstance(value, str):
        yield value
    elif isinstance(value, dict):
        for k, v in value.items():
            yield k
            yield from _strings(v)
    elif isinstance(value, list):
        for v in value:
            yield from _strings(v)


def _nodes(tree):
    """Every node of the tree, parents first."""
    todo = list(tree) if isinstance(tree, list) else []
    while todo:
        node = todo.pop()
        if isinstance(node, dict):
            yield node
            if isinstance(node.get("children"), list):
                todo.extend(node["children"])


def _at(doc, path):
    for p in path:
        doc = doc[p]
    return doc


@st.composite
def tampered(draw):
    domain, original = draw(st.sampled_from(DOCUMENTS))
    doc = copy.deepcopy(original)
    words = sorted(set(_strings(original))) + ["", "nothing"]
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p in _paths(doc) if p]
        path = draw(st.sampled_from(paths))
        parent, key = _at(doc, path[:-1]), path[-1]
        old = parent[key]
        edit = draw(st.sampled_from(["replace", "delete", "swap", "duplicate", "swap steps", "retime", "retarget"]))
        nodes = list(_nodes(doc.get("tree")))
        leaves = [n for n in nodes if isinstance(n.get("step"), int) and "method" not in n]
        methods = [n for n in nodes if "method" in n]
        plan_steps = doc.get("plan") if isinstance(doc.get("plan"), list) else []
        if edit == "swap steps" and len(leaves) > 1:
            a, b = draw(st.sampled_from(leaves)), draw(st.sampled_from(leaves))
            i, j = a["step"], b["step"]
            if 0 <= i < len(plan_steps) and 0 <= j < len(plan_steps):
                plan_steps[i], plan_steps[j] = plan_steps[j], plan_steps[i]
                a["step"], b["step"] = j, i
        elif edit == "retarget" and leaves:
            # a leaf and its plan step both act on another object (of the same document)
            leaf = draw(st.sampled_from(leaves))
            objects = sorted({a for n in leaves if isinstance(n.get("args"), list) for a in n["args"]
                              if isinstance(a, str)})
            if objects and isinstance(leaf.get("args"), list) and leaf["args"] and 0 <= leaf["step"] < len(plan_steps):
                leaf["args"] = [draw(st.sampled_from(objects))] + leaf["args"][1:]
                if isinstance(plan_steps[leaf["step"]], dict):
                    plan_steps[leaf["step"]]["args"] = list(leaf["args"])
        elif edit == "retime" and methods:
            draw(st.sampled_from(methods))["at"] = draw(st.integers(0, len(plan_steps)))
        elif edit == "replace":
            if isinstance(old, bool):
                new = draw(st.sampled_from([not old, 1, None]))
            elif isinstance(old, int):
                new = draw(st.sampled_from([old - 1, old + 1, -1, True, str(old), None]))
            elif isinstance(old, str):
                new = draw(st.sampled_from(words + [1, None, [old]]))
            else:
                new = draw(st.sampled_from([None, "x", 0, [], {}]))
            parent[key] = new
        elif edit == "delete":
            del parent[key]
        elif isinstance(parent, list) and len(parent) > 1:
            other = draw(st.integers(0, len(parent) - 1))
            if edit == "swap":
                parent[key], parent[other] = parent[other], parent[key]
            else:
                parent.insert(other, copy.deepcopy(old))
        if not doc:
            break
    return domain, doc


@pytest.mark.parametrize("index", range(len(DOCUMENTS)))
def test_planner_output_takes_the_lean_pass(index):
    domain, doc = DOCUMENTS[index]
    found = PLANS[id(doc)]
    assert plan_is_valid(domain, doc)
    assert result_is_valid(domain, found.actions, found.tree, found.network)   # the values, as `plan` checks them
    assert diagnose_plan(domain, doc) == []


def _tampered_values(found):
    """The planner's plan with one thing changed in its values (not its JSON): each must be refused."""
    root = found.tree[0]
    first_leaf = next(iter(root.leaves()))
    yield found.actions[::-1], found.tree                                       # actions reversed
    yield found.actions + found.actions[:1], found.tree                         # an unclaimed action
    yield found.actions, (root._replace(at=len(found.actions)),) + found.tree[1:]    # applied too late
    if root.method is not None:
        pairs = tuple((var, "nothing") for var, _ in root.binding)
        if pairs:
            yield found.actions, (root._replace(binding=pairs),) + found.tree[1:]   # an unknown object
        yield found.actions, (root._replace(children=root.children[1:]),) + found.tree[1:]  # a subtask dropped
        moved = tuple(c._replace(step=(c.step + 1) % len(found.actions)) if c == first_leaf else c
                      for c in root.children)
        yield found.actions, (root._replace(children=moved),) + found.tree[1:]   # a leaf on another step


@pytest.mark.parametrize("index", range(len(DOCUMENTS)))
def test_verdict_on_values_refuses_tampered_plans(index):
    domain, doc = DOCUMENTS[index]
    found = PLANS[id(doc)]
    refused = 0
    for actions, tree in _tampered_values(found):
        verdict = result_is_valid(domain, actions, tree, found.network)
        assert verdict == (diagnose_plan(domain, Plan(actions, tree, found.network).to_json()) == []), (actions, tree)
        refused += not verdict
    assert refused >= 3


@settings(max_examples=800, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tampered())
def test_verdict_accepts_only_what_the_diagnosis_accepts(case):
    domain, doc = case
    problems = diagnose_plan(domain, doc)
    if plan_is_valid(domain, doc):
        assert problems == [], problems
    assert check_plan(domain, doc) == problems


def test_verdict_rejects_each_kind_of_tampering():
    """Spot checks that the lean pass itself says no (not only that the diagnosis does)."""
    domain, original = next((d, doc) for d, doc in DOCUMENTS if d.name == "seed")
    edits = [
        lambda d: d["plan"].reverse(),                                          # preconditions fail
        lambda d: d["tree"][0]["children"].pop(),                               # a subtask missing
        lambda d: d["tree"][0].__setitem__("at", len(d["plan"])),               # applied after its actions
        lambda d: d["tree"][0]["binding"].__setitem__("o", "ground"),           # ill-typed binding
        lambda d: d["network"]["tasks"][0].__setitem__("args", ["ball1"]),      # another task
        lambda d: d["plan"].append(dict(d["plan"][0])),                         # an unclaimed step
    ]
    for edit in edits:
        doc = copy.deepcopy(original)
        edit(doc)
        assert not plan_is_valid(domain, doc)
        assert diagnose_plan(domain, doc)
