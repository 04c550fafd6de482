"""The progression search's goal-aware estimate and its budget (issue 16, last round): FF's relaxed plan to a
problem's ``:goal`` (`dsl.htn.relaxed`), checked against an exhaustive reference on small models; the search it
guides on an open-ended recursion ("move, open or carry something, then recurse"); the first action of a
sequence folded into its method; the CPU clock looked at every few nodes; grounding that does not depend on the
string hash seed; and the portfolio's turns."""
from __future__ import annotations

import json
import subprocess
import sys
import time
from itertools import combinations

import pytest
from hypothesis import given, settings, strategies as st

from dsl.hddl import import_hddl
from dsl.htn import NoPlan, plan
from dsl.htn import planner
from dsl.htn.budget import CHECK_EVERY, BudgetExhausted, BudgetMeter, SearchBudget
from dsl.htn.checker import check_plan
from dsl.htn.grounding import ground
from dsl.htn import progression
from dsl.htn.progression import Progression, search
from dsl.htn.relaxed import DEAD_END, GoalEstimate, goal_estimate, goal_facts

ROOMS = """(define (domain rooms)
  (:requirements :negative-preconditions :hierarchy :typing :method-preconditions)
  (:types package room door)
  (:predicates (armempty) (at ?r - room) (in ?p - package ?r - room) (holding ?p - package)
               (closed ?d - door) (link ?a - room ?b - room ?d - door) (wanted ?p - package ?r - room))
  (:task achieve :parameters ()) (:task release :parameters ()) (:task carry :parameters (?p - package))
  (:task drop :parameters ()) (:task walk :parameters ()) (:task unlock :parameters ())
  (:method release_drop :parameters (?r - room ?p - package) :task (release)
    :precondition (and (at ?r) (holding ?p) (wanted ?p ?r)) :ordered-subtasks (and (drop) (achieve)))
  (:method release_walk :parameters () :task (release) :ordered-subtasks (and (walk) (release)))
  (:method release_unlock :parameters () :task (release) :ordered-subtasks (and (unlock) (release)))
  (:method achieve_carry :parameters (?r - room ?p - package) :task (achieve)
    :precondition (and (at ?r) (in ?p ?r) (not (wanted ?p ?r))) :ordered-subtasks (and (carry ?p) (release)))
  (:method achieve_walk :parameters () :task (achieve) :ordered-subtasks (and (walk) (achieve)))
  (:method achieve_unlock :parameters () :task (achieve) :ordered-subtasks (and (unlock) (achieve)))
  (:method finished :parameters () :task (achieve) :ordered-subtasks (and))
  (:method carry_it :parameters (?p - package ?r - room) :task (carry ?p) :ordered-subtasks (pickup ?p ?r))
  (:method drop_it :parameters (?p - package ?r - room) :task (drop) :ordered-subtasks (putdown ?p ?r))
  (:method walk_it :parameters (?a ?b - room ?d - door) :task (walk) :ordered-subtasks (move ?a ?b ?d))
  (:method unlock_it :parameters (?a ?b - room ?d - door) :task (unlock) :ordered-subtasks (open ?a ?b ?d))
  (:action pickup :parameters (?p - package ?r - room) :precondition (and (armempty) (at ?r) (in ?p ?r))
    :effect (and (not (in ?p ?r)) (not (armempty)) (holding ?p)))
  (:action putdown :parameters (?p - package ?r - room) :precondition (and (at ?r) (holding ?p) (wanted ?p ?r))
    :effect (and (not (holding ?p)) (armempty) (in ?p ?r)))
  (:action move :parameters (?a ?b - room ?d - door) :precondition (and (at ?a) (link ?a ?b ?d) (not (closed ?d)))
    :effect (and (at ?b) (not (at ?a))))
  (:action open :parameters (?a ?b - room ?d - door) :precondition (and (at ?a) (link ?a ?b ?d) (closed ?d))
    :effect (not (closed ?d))))"""


def rooms_problem(n_rooms: int, packages: list[tuple[int, int]], goal: bool = True) -> str:
    """Rooms r0 … r(n-1) in a binary tree (room i's door d(i-1) leads to room (i-1)//2), every door closed, the
    robot in r0, package k in room a wanted in room b."""
    rooms = " ".join(f"r{i}" for i in range(n_rooms))
    doors = " ".join(f"d{i}" for i in range(n_rooms - 1))
    names = " ".join(f"p{k}" for k in range(len(packages)))
    init = ["(armempty)", "(at r0)"]
    for i in range(1, n_rooms):
        up = (i - 1) // 2
        init += [f"(closed d{i - 1})", f"(link r{up} r{i} d{i - 1})", f"(link r{i} r{up} d{i - 1})"]
    for k, (a, b) in enumerate(packages):
        init += [f"(in p{k} r{a})", f"(wanted p{k} r{b})"]
    goals = " ".join(f"(in p{k} r{b})" for k, (_, b) in enumerate(packages))
    return (f"(define (problem p) (:domain rooms) (:objects {rooms} - room {doors} - door {names} - package)"
            f" (:htn :ordered-subtasks (and (t0 (achieve)))) (:init {' '.join(init)})"
            + (f" (:goal (and {goals}))" if goal else "") + ")")


def rooms(n_rooms: int, packages: list[tuple[int, int]], goal: bool = True):
    return import_hddl(ROOMS, rooms_problem(n_rooms, packages, goal), "rooms-domain.hddl", "rooms-problem.hddl").domain


# ---------------------------------------------------------------- the estimate against a reference


def _relaxed_reference(model, state: int):
    """Exhaustive: the relaxed actions (negative preconditions as complement facts) as (pre, add) sets, the
    facts of `state` with complements, and the length of a shortest relaxed plan to the goal (None: none),
    found by trying every set of actions of growing size."""
    n = len(model.facts)
    negated = sorted({f for a in model.actions for f in range(n) if (a.neg >> f) & 1})
    comp = {f: n + j for j, f in enumerate(negated)}
    acts = []
    for a in model.actions:
        pre = {f for f in range(n) if (a.pre >> f) & 1} | {comp[f] for f in range(n) if (a.neg >> f) & 1}
        add = {f for f in range(n) if (a.add >> f) & 1} | {comp[f] for f in range(n) if (a.delete >> f) & 1 and f in comp}
        acts.append((frozenset(pre), frozenset(add)))
    facts = {f for f in range(n) if (state >> f) & 1} | {comp[f] for f in negated if not (state >> f) & 1}
    goal = {f for f in range(n) if (goal_facts(model) >> f) & 1}

    def closure(chosen) -> set:
        reached = set(facts)
        grew = True
        while grew:
            grew = False
            for pre, add in chosen:
                if pre <= reached and not add <= reached:
                    reached |= add
                    grew = True
        return reached

    if not goal <= closure(acts):
        return None
    useful = [a for a in acts if a[1]]
    for size in range(len(useful) + 1):
        for chosen in combinations(useful, size):
            if goal <= closure(chosen):
                return size
    raise AssertionError("unreachable")


def _reachable_states(model, limit: int = 60) -> list[int]:
    states, todo = [model.init], [model.init]
    while todo and len(states) < limit:
        s = todo.pop()
        for a in model.actions:
            if a.applicable(s):
                t = (s & ~a.delete) | a.add
                if t not in states:
                    states.append(t)
                    todo.append(t)
    return states


def test_the_goal_is_read_from_the_last_primitive_task_of_the_network():
    d = rooms(2, [(1, 0)])
    model = ground(d, d.network)
    goal = goal_facts(model)
    assert [model.facts[f] for f in range(len(model.facts)) if goal >> f & 1] == [("in", ("p0", "r0"))]
    estimate = goal_estimate(model)
    assert estimate is not None and estimate(model.init) > 0
    assert goal_estimate(ground(rooms(2, [(1, 0)], goal=False), rooms(2, [(1, 0)], goal=False).network)) is None


@pytest.mark.parametrize("n_rooms, packages", [(2, [(1, 0)]), (3, [(2, 0)]), (3, [(1, 2), (2, 0)])])
def test_the_relaxed_plan_is_a_relaxed_plan_no_shorter_than_the_shortest(n_rooms, packages):
    """FF's estimate is not optimal, but never below the optimal relaxed plan (it is a relaxed plan), 0 exactly
    when the goal holds, and a dead end exactly when the relaxation cannot reach the goal."""
    d = rooms(n_rooms, packages)
    model = ground(d, d.network)
    estimate = GoalEstimate(model, goal_facts(model))
    for state in _reachable_states(model):
        best = _relaxed_reference(model, state)
        h = estimate(state)
        if best is None:
            assert h == DEAD_END
        else:
            assert best <= h < DEAD_END and (h == 0) == (best == 0)


@settings(max_examples=15, deadline=None)
@given(st.integers(2, 4), st.lists(st.tuples(st.integers(0, 3), st.integers(0, 3)), min_size=1, max_size=2))
def test_the_estimate_is_zero_exactly_at_the_goal_and_bounded_by_the_reference(n_rooms, packages):
    packages = [(a % n_rooms, b % n_rooms) for a, b in packages]
    d = rooms(n_rooms, packages)
    model = ground(d, d.network)
    if model.root[-1] < 0 or not goal_facts(model):
        return                  # (the goal holds already, or nothing reaches it: no estimate needed)
    estimate = GoalEstimate(model, goal_facts(model))
    for state in _reachable_states(model, 20):
        best = _relaxed_reference(model, state)
        assert (estimate(state) == DEAD_END) == (best is None)
        if best is not None:
            assert estimate(state) >= best


def test_a_dead_end_is_pruned_but_a_plan_through_the_rest_is_found():
    """Burning the key can never be undone: every state after it is a dead end to the goal, which needs the key;
    the search prunes them and still finds the plan that keeps the key."""
    domain = """(define (domain keys) (:requirements :hierarchy :negative-preconditions)
      (:predicates (key) (burnt) (door))
      (:task go :parameters ())
      (:method m_burn :parameters () :task (go) :ordered-subtasks (and (burn) (go)))
      (:method m_open :parameters () :task (go) :ordered-subtasks (and (open)))
      (:action burn :parameters () :precondition (and (key) (not (burnt))) :effect (and (not (key)) (burnt)))
      (:action open :parameters () :precondition () :effect (door)))"""
    problem = """(define (problem p) (:domain keys) (:htn :ordered-subtasks (and (t (go)))) (:init (key))
      (:goal (and (key) (door))))"""
    d = import_hddl(domain, problem, "keys-domain.hddl", "keys-problem.hddl").domain
    model = ground(d, d.network)
    estimate = goal_estimate(model)
    burnt = next(a for a in model.actions if a.name == "burn")
    assert estimate((model.init & ~burnt.delete) | burnt.add) == DEAD_END
    found = plan(d, d.network, strategy="progression")
    assert [str(a) for a in found.actions][:1] == ["open()"] and found.verified


def test_a_goal_no_state_can_reach_is_no_plan():
    """The only package is in a room with no door: nothing brings it to r0, and that is proved, not searched."""
    text = rooms_problem(2, [(1, 0)]).replace("(link r0 r1 d0) (link r1 r0 d0)", "")
    d = import_hddl(ROOMS, text, "rooms-domain.hddl", "rooms-problem.hddl").domain
    with pytest.raises(NoPlan):
        plan(d, d.network, strategy="progression")


# ---------------------------------------------------------------- the search it guides


def test_the_goal_estimate_guides_an_open_ended_recursion(monkeypatch):
    """The methods only say "walk, unlock or carry something, then recurse", and `finished` ends it at any time:
    the decomposition estimate is the same for every network, so without the goal the search walks the whole
    space of open doors; with it, it walks to the packages."""
    d = rooms(15, [(14, 0), (7, 12), (10, 3)])
    guided = plan(d, d.network, strategy="progression", max_nodes=200_000)
    assert guided.verified and check_plan(d, json.loads(json.dumps(guided.to_json()))) == []
    monkeypatch.setattr(progression, "goal_estimate", lambda model: None)
    try:
        blind = plan(d, d.network, strategy="progression", max_nodes=200_000).nodes
    except Exception:
        blind = 200_000
    assert guided.nodes * 5 < blind


def test_a_method_whose_first_action_cannot_run_is_not_a_node():
    """The robot can move through one door of the many: the other `walk_it` methods are not made into nodes."""
    d = rooms(6, [(5, 0)])
    model = ground(d, d.network)
    walk = next(t for t, (name, _) in enumerate(model.tasks) if name == "walk")
    options = progression._options(model, model.methods_of[walk])
    move = {model.actions[model.action_of[model.methods[k].subtasks[0]]].pre for k in model.methods_of[walk]}
    assert {pre for _, pre, _, _ in options} == move          # each method carries its move's precondition
    state = model.init
    # in the initial state no door is open: no walk at all
    assert not [k for k, pre, neg, _ in options if state & pre == pre and not state & neg]


# ---------------------------------------------------------------- the budget


def test_the_meter_reads_the_clock_at_every_check():
    past = time.process_time() - 1
    with pytest.raises(BudgetExhausted) as info:
        BudgetMeter(SearchBudget(10, past)).check(1)
    assert info.value.which == "time"
    with pytest.raises(BudgetExhausted) as info:
        BudgetMeter(SearchBudget(10, None, 1)).check(1)
    assert info.value.which == "memory"
    with pytest.raises(BudgetExhausted) as info:
        BudgetMeter(SearchBudget(10)).check(11)
    assert info.value.which == "nodes"
    assert BudgetMeter(SearchBudget(10)).check(1, past) is True
    assert BudgetMeter(SearchBudget(10)).check(1, None) is False


def test_the_progression_search_stops_within_a_check_of_its_deadline():
    """A deadline already passed stops the search after at most `CHECK_EVERY` nodes past the first look, not
    thousands (the clock is read at every look)."""
    d = rooms(15, [(14, 0), (7, 12), (10, 3)])          # (a search of about a thousand nodes)
    model = ground(d, d.network)
    run = Progression(model, SearchBudget(10 ** 9, time.process_time() - 1))
    with pytest.raises(BudgetExhausted) as info:
        for _ in run.run():
            pass
    assert info.value.which == "time" and info.value.nodes <= 2 * CHECK_EVERY + 64


# ---------------------------------------------------------------- determinism and the portfolio


GROUND_LISTING = """
import sys
from dsl.hddl import import_hddl
sys.path.insert(0, {tests!r})
from test_htn_goal_estimate import ROOMS, rooms_problem
from dsl.htn.grounding import ground
d = import_hddl(ROOMS, rooms_problem(4, [(3, 0), (2, 1)]), "d", "p").domain
m = ground(d, d.network)
print([(a.name, a.args) for a in m.actions], [(x.name, x.binding) for x in m.methods], m.tasks, m.methods_of)
"""


def test_grounding_does_not_depend_on_the_string_hash_seed(tmp_path):
    from pathlib import Path
    code = GROUND_LISTING.format(tests=str(Path(__file__).parent))
    outs = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                           env={"PYTHONHASHSEED": seed, "PATH": "/usr/bin:/bin"}).stdout for seed in ("1", "2")}
    assert len(outs) == 1


def test_the_progression_search_gets_the_larger_turns(monkeypatch):
    """Turns of the portfolio: the depth-first search's double every round, the progression search's grow
    `PROGRESSION_GROWTH` times faster."""
    seconds: dict[str, list[float]] = {"depth-first": [], "progression": []}
    first, second = planner._Portfolio.turn_depth_first, planner._Portfolio.turn_progression

    def depth_first(self, nodes, s):
        seconds["depth-first"].append(s)
        return first(self, nodes, s)

    def heuristic(self, nodes, s):
        seconds["progression"].append(s)
        return second(self, nodes, s)

    monkeypatch.setattr(planner._Portfolio, "turn_depth_first", depth_first)
    monkeypatch.setattr(planner._Portfolio, "turn_progression", heuristic)
    monkeypatch.setattr(planner, "FIRST_SLICE", 40)
    d = rooms(15, [(14, 0), (7, 12), (10, 3)])
    found = plan(d, d.network)
    assert found.verified and found.search == "progression"
    df, pr = seconds["depth-first"], seconds["progression"]
    assert len(pr) >= 3
    assert [b / a for a, b in zip(df, df[1:])][:2] == [2, 2]
    assert [b / a for a, b in zip(pr, pr[1:])][:2] == [2 * planner.PROGRESSION_GROWTH] * 2


def test_search_on_the_rooms_finds_plans_the_checker_accepts():
    for packages in ([(1, 0)], [(2, 0), (0, 2)]):
        d = rooms(3, packages)
        model = ground(d, d.network)
        found = search(model, SearchBudget(100_000))
        assert found is not None
        result = plan(d, d.network, strategy="progression")
        assert result.verified and check_plan(d, json.loads(json.dumps(result.to_json()))) == []


def test_a_goal_fact_that_holds_and_is_no_precondition_stays_reached():
    """Two images to take, neither a precondition of anything: once one is taken, the estimate is the one
    action of the other (the image taken must not count as an open goal reached again)."""
    domain = """(define (domain photos) (:requirements :hierarchy :typing)
      (:types target) (:predicates (ready) (image ?t - target))
      (:task shoot :parameters (?t - target))
      (:method m :parameters (?t - target) :task (shoot ?t) :ordered-subtasks (and (prepare) (snap ?t)))
      (:action prepare :parameters () :precondition () :effect (ready))
      (:action snap :parameters (?t - target) :precondition (ready) :effect (image ?t)))"""
    problem = """(define (problem p) (:domain photos) (:objects a b - target)
      (:htn :ordered-subtasks (and (t1 (shoot a)) (t2 (shoot b)))) (:init) (:goal (and (image a) (image b))))"""
    d = import_hddl(domain, problem, "photos-domain.hddl", "photos-problem.hddl").domain
    model = ground(d, d.network)
    estimate = goal_estimate(model)
    fact = {f: k for k, f in enumerate(model.facts)}
    assert estimate(model.init) == 3
    assert estimate(1 << fact[("ready", ())] | 1 << fact[("image", ("a",))]) == 1
    assert estimate(1 << fact[("image", ("a",))]) == 2
    assert estimate(1 << fact[("image", ("a",))] | 1 << fact[("image", ("b",))]) == 0
