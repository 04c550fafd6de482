"""`dsl.htn.compiled`: the domain compiled once, cached on the Domain value, never stale.

The cache lives in the (frozen) domain value's ``__dict__``; a domain built from another one
(``dataclasses.replace``, ``copy.copy``) must get its own compilation, and planning twice on one domain (join
caches reused across searches) must give the same verified plan as planning on a fresh copy.
"""
from __future__ import annotations

import copy
import dataclasses

import pytest

from dsl.htn import NoPlan, parse_task, plan, task_network
from dsl.htn.compiled import compile_domain

from htn_domains import A, pick_up_domain


def actions(found) -> list[str]:
    return [str(a) for a in found.actions]


def test_compiled_once_per_domain_value():
    domain = pick_up_domain()
    assert compile_domain(domain) is compile_domain(domain)
    assert domain == pick_up_domain()          # the cache is invisible to equality


def test_replaced_domain_is_compiled_again_and_plans_by_its_own_init():
    domain = pick_up_domain()
    network = task_network(domain, [parse_task("pick_up(block1)")])
    first = plan(domain, network)
    # block1 already near: GO_TO (pre not near(o)) can no longer run, so pick_up has no plan — a stale
    # compilation (the old initial state) would still find one
    changed = dataclasses.replace(domain, init=domain.init + (A("near", "block1"),))
    assert compile_domain(changed) is not compile_domain(domain)
    with pytest.raises(NoPlan):
        plan(changed, network)
    assert actions(plan(domain, network)) == actions(first)


def test_copied_domain_does_not_reuse_the_original_compilation():
    domain = pick_up_domain()
    compile_domain(domain)
    twin = copy.copy(domain)                   # copies __dict__, cache entry included
    assert compile_domain(twin).domain is twin


def test_planning_twice_reuses_caches_and_gives_the_same_verified_plan():
    domain = pick_up_domain()
    network = task_network(domain, [parse_task("pick_up(block1)")])
    runs = [plan(domain, network) for _ in range(3)]
    assert all(r.verified for r in runs)
    assert len({tuple(actions(r)) for r in runs}) == 1
    assert actions(runs[0]) == actions(plan(dataclasses.replace(domain), network))
