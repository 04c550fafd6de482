"""The IPC recognition benchmark's own measure (benchmarks/bench_recognize_ipc.py): what it counts as "ranked
first", on a tiny HDDL domain written here (the IPC files are never needed by the tests)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))

import bench_recognize_ipc  # noqa: E402

DOMAIN = """(define (domain arms)
  (:requirements :typing :hierarchy :negative-preconditions)
  (:types arm)
  (:predicates (done ?a - arm))
  (:task work :parameters (?a - arm))
  (:method do_it :parameters (?a - arm) :task (work ?a)
    :precondition (not (done ?a)) :ordered-subtasks (and (t1 (act ?a))))
  (:method skip :parameters (?a - arm) :task (work ?a)
    :precondition (done ?a) :ordered-subtasks (and))
  (:action act :parameters (?a - arm) :precondition (not (done ?a)) :effect (done ?a)))
"""

PROBLEM = """(define (problem two) (:domain arms)
  (:objects a1 a2 - arm)
  (:htn :ordered-subtasks (and (t1 (work a1)) (t2 (work a2))))
  (:init (done a2)))
"""


def test_a_task_without_an_action_in_the_plan_is_silent_not_a_miss(tmp_path):
    """work(a2) is decomposed by the empty method: nothing observed belongs to it, so no explanation can start it;
    the benchmark shows it as silent ('s'), keeps it in the saved plan, and ranks only work(a1)."""
    (tmp_path / "domain.hddl").write_text(DOMAIN)
    (tmp_path / "p01.hddl").write_text(PROBLEM)
    plans = tmp_path / "plans"
    args = (str(tmp_path / "domain.hddl"), str(tmp_path / "p01.hddl"), 10_000, 256, 10.0, 5.0, str(plans))
    first = bench_recognize_ipc.one(*args)
    assert first["tasks"] == ["work(a1)", "work(a2)"] and first["plan_length"] == 1
    assert first["ranks"]["1.0"] == [1, "s"], first["ranks"]
    [saved] = plans.glob("*.json")
    assert json.loads(saved.read_text())["silent"] == ["work(a2)"]
    assert bench_recognize_ipc.one(*args)["ranks"] == first["ranks"]       # read back from the saved plan
