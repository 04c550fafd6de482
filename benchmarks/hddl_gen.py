"""Generated HDDL problems for `bench_hddl.py`: blocks world (the IPC 2020 GTOHP method structure) and typed
transport, of growing size, with total-order and partial-order initial networks.

`blocks(n, seed, ordered)` and `transport(packages, locations, trucks, seed, ordered)` return a `Problem`
(domain text, problem text, and what GTPyhop needs for the blocks world). Everything is deterministic in the
seed.
"""
from __future__ import annotations

import random
from dataclasses import dataclass, field


BLOCKS_DOMAIN = """; Blocks world with the method structure of the IPC 2020 total-order track's GTOHP encoding
(define (domain blocks)
  (:requirements :negative-preconditions :hierarchy :typing :method-preconditions)
  (:types block)
  (:predicates (hand-empty) (clear ?x - block) (holding ?x - block) (on ?x ?y - block) (on-table ?x - block))
  (:task do_put_on :parameters (?x ?y - block))
  (:task do_on_table :parameters (?x - block))
  (:task do_move :parameters (?x ?y - block))
  (:task do_clear :parameters (?x - block))
  (:method m0_do_put_on :parameters (?x ?y - block) :task (do_put_on ?x ?y)
    :precondition (on ?x ?y) :ordered-subtasks (and (t1 (nop))))
  (:method m1_do_put_on :parameters (?x ?y - block) :task (do_put_on ?x ?y)
    :precondition (hand-empty)
    :ordered-subtasks (and (t1 (do_clear ?x)) (t2 (do_clear ?y)) (t3 (do_on_table ?y)) (t4 (do_move ?x ?y))))
  (:method m2_do_on_table :parameters (?x ?y - block) :task (do_on_table ?x)
    :precondition (and (clear ?x) (hand-empty) (not (on-table ?x)) (on ?x ?y))
    :ordered-subtasks (and (t1 (unstack ?x ?y)) (t2 (put-down ?x))))
  (:method m3_do_on_table :parameters (?x - block) :task (do_on_table ?x)
    :precondition (clear ?x) :ordered-subtasks (and (t1 (nop))))
  (:method m4_do_move :parameters (?x ?y - block) :task (do_move ?x ?y)
    :precondition (and (clear ?x) (clear ?y) (hand-empty) (on-table ?x))
    :ordered-subtasks (and (t1 (pick-up ?x)) (t2 (stack ?x ?y))))
  (:method m5_do_move :parameters (?x ?y ?z - block) :task (do_move ?x ?y)
    :precondition (and (clear ?x) (clear ?y) (hand-empty) (not (on-table ?x)) (on ?x ?z))
    :ordered-subtasks (and (t1 (unstack ?x ?z)) (t2 (stack ?x ?y))))
  (:method m6_do_clear :parameters (?x - block) :task (do_clear ?x)
    :precondition (clear ?x) :ordered-subtasks (and (t1 (nop))))
  (:method m7_do_clear :parameters (?x ?y - block) :task (do_clear ?x)
    :precondition (and (not (clear ?x)) (on ?y ?x) (hand-empty))
    :ordered-subtasks (and (t1 (do_clear ?y)) (t2 (unstack ?y ?x)) (t3 (put-down ?y))))
  (:action pick-up :parameters (?x - block)
    :precondition (and (clear ?x) (on-table ?x) (hand-empty))
    :effect (and (not (on-table ?x)) (not (clear ?x)) (not (hand-empty)) (holding ?x)))
  (:action put-down :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (hand-empty) (on-table ?x)))
  (:action stack :parameters (?x ?y - block)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (hand-empty) (on ?x ?y)))
  (:action unstack :parameters (?x ?y - block)
    :precondition (and (on ?x ?y) (clear ?x) (hand-empty))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (hand-empty)) (not (on ?x ?y))))
  (:action nop :parameters ()))
"""


TRANSPORT_DOMAIN = """; Typed transport with a routing table: next-hop(from, to, via) is the first step of a shortest route
(define (domain transport)
  (:requirements :negative-preconditions :hierarchy :typing :method-preconditions :equality)
  (:types location locatable - object vehicle package - locatable truck - vehicle)
  (:predicates (road ?a ?b - location) (next-hop ?a ?b ?via - location)
               (at ?x - locatable ?l - location) (in ?p - package ?v - vehicle) (busy ?v - vehicle))
  (:task deliver :parameters (?p - package ?l - location))
  (:task get-to :parameters (?v - vehicle ?l - location))
  (:method m-deliver :parameters (?p - package ?l1 ?l2 - location ?v - truck)
    :task (deliver ?p ?l2)
    :precondition (and (at ?p ?l1) (not (busy ?v)))
    :ordered-subtasks (and (t1 (get-to ?v ?l1)) (t2 (pick-up ?v ?l1 ?p)) (t3 (get-to ?v ?l2))
                           (t4 (drop ?v ?l2 ?p))))
  (:method m-there :parameters (?v - vehicle ?l - location) :task (get-to ?v ?l)
    :precondition (at ?v ?l) :subtasks ())
  (:method m-drive-via :parameters (?v - vehicle ?l1 ?l2 ?via - location) :task (get-to ?v ?l2)
    :precondition (and (at ?v ?l1) (next-hop ?l1 ?l2 ?via) (not (= ?l1 ?l2)))
    :ordered-subtasks (and (t1 (drive ?v ?l1 ?via)) (t2 (get-to ?v ?l2))))
  (:action drive :parameters (?v - vehicle ?a ?b - location)
    :precondition (and (at ?v ?a) (road ?a ?b))
    :effect (and (not (at ?v ?a)) (at ?v ?b)))
  (:action pick-up :parameters (?v - vehicle ?l - location ?p - package)
    :precondition (and (at ?v ?l) (at ?p ?l) (not (busy ?v)))
    :effect (and (not (at ?p ?l)) (in ?p ?v) (busy ?v)))
  (:action drop :parameters (?v - vehicle ?l - location ?p - package)
    :precondition (and (at ?v ?l) (in ?p ?v))
    :effect (and (not (in ?p ?v)) (at ?p ?l) (not (busy ?v)))))
"""


def _next_hops(locs: list[str], roads: set[tuple[str, str]]) -> list[tuple[str, str, str]]:
    """(from, to, via) for every pair: via is the first location of a shortest route (networkx BFS)."""
    import networkx as nx

    graph = nx.DiGraph(sorted(roads))
    out = []
    for a in locs:
        paths = nx.single_source_shortest_path(graph, a)
        out += [(a, b, path[1]) for b, path in sorted(paths.items()) if b != a]
    return out


@dataclass(frozen=True)
class Problem:
    name: str
    family: str
    size: int
    ordered: bool
    domain_text: str
    problem_text: str
    gtpyhop: dict = field(default_factory=dict, compare=False)
    """For the blocks world: ``on`` (block → below or "table") and ``tasks`` [(do_put_on, x, y)…]."""


def _towers(blocks: list[str], rng: random.Random) -> list[list[str]]:
    order = blocks[:]
    rng.shuffle(order)
    towers: list[list[str]] = []
    for b in order:
        if towers and rng.random() < 0.7:
            rng.choice(towers).append(b)
        else:
            towers.append([b])
    return towers


def blocks(n: int, seed: int = 0, ordered: bool = True, with_goal: bool = False) -> Problem:
    """`n` blocks in random towers, to be rebuilt into other random towers (goal towers bottom-up); with
    `with_goal` the problem also has the towers as its ``:goal`` (checked after the network)."""
    rng = random.Random(seed * 1000 + n)
    names = [f"b{i}" for i in range(1, n + 1)]
    start, goal = _towers(names, rng), _towers(names, rng)
    facts = ["(hand-empty)"]
    below: dict[str, str] = {}
    for tower in start:
        facts.append(f"(on-table {tower[0]})")
        below[tower[0]] = "table"
        for lower, upper in zip(tower, tower[1:]):
            facts.append(f"(on {upper} {lower})")
            below[upper] = lower
        facts.append(f"(clear {tower[-1]})")
    tasks = [(upper, lower) for tower in goal for lower, upper in zip(tower, tower[1:])]
    subtasks = " ".join(f"(t{i} (do_put_on {x} {y}))" for i, (x, y) in enumerate(tasks))
    if ordered:
        htn = f":ordered-subtasks (and {subtasks})"
    else:                         # only the tasks of one goal tower are ordered (bottom-up)
        pairs, i = [], 0
        for tower in goal:
            k = len(tower) - 1
            pairs += [f"(< t{j} t{j + 1})" for j in range(i, i + k - 1)]
            i += k
        htn = f":subtasks (and {subtasks}) :ordering (and {' '.join(pairs)})"
    goal_facts = " ".join(f"(on {x} {y})" for x, y in tasks)
    goal = f"\n  (:goal (and {goal_facts}))" if with_goal else ""
    text = (f"(define (problem bw-{n}-{seed}) (:domain blocks)\n  (:objects {' '.join(names)} - block)\n"
            f"  (:htn :parameters () {htn})\n  (:init {' '.join(facts)}){goal})\n")
    return Problem(f"blocks-{n}{'' if ordered else '-po'}{'-goal' if with_goal else ''}", "blocks", n, ordered, BLOCKS_DOMAIN, text,
                   {"on": below, "tasks": [("do_put_on", x, y) for x, y in tasks]})


def transport(packages: int, locations: int = 8, trucks: int = 2, seed: int = 0, ordered: bool = True) -> Problem:
    """Packages to random places on a ring of roads with chords, two trucks, routes by `next-hop`."""
    rng = random.Random(seed * 1000 + packages)
    locs = [f"city-loc-{i}" for i in range(locations)]
    roads = set()
    for i in range(locations):
        roads.add((locs[i], locs[(i + 1) % locations]))
        roads.add((locs[i], locs[(i + 3) % locations]))
    roads |= {(b, a) for a, b in roads}
    facts = [f"(road {a} {b})" for a, b in sorted(roads)]
    facts += [f"(next-hop {a} {b} {c})" for a, b, c in _next_hops(locs, roads)]
    facts += [f"(at truck-{t} {rng.choice(locs)})" for t in range(trucks)]
    goals = []
    for p in range(packages):
        here, there = rng.sample(locs, 2)
        facts.append(f"(at package-{p} {here})")
        goals.append((f"package-{p}", there))
    subtasks = " ".join(f"(t{i} (deliver {p} {l}))" for i, (p, l) in enumerate(goals))
    htn = f":ordered-subtasks (and {subtasks})" if ordered else f":subtasks (and {subtasks})"
    objects = (f"{' '.join(locs)} - location {' '.join(f'truck-{t}' for t in range(trucks))} - truck "
               f"{' '.join(f'package-{p}' for p in range(packages))} - package")
    text = (f"(define (problem tr-{packages}) (:domain transport)\n  (:objects {objects})\n"
            f"  (:htn :parameters () {htn})\n  (:init {' '.join(facts)}))\n")
    return Problem(f"transport-{packages}{'' if ordered else '-po'}", "transport", packages, ordered,
                   TRANSPORT_DOMAIN, text)
