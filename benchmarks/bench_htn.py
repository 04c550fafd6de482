"""HTN planning: `dsl.htn.plan` on a `.mg` blocks-world encoding vs GTPyhop's own `blocks_htn` example.

Both systems implement Gupta & Nau's algorithm, each in its own encoding (benchmarks/blocks_world.py), on the
same initial and goal configurations of 5–40 blocks. Reported per problem: solved, planning time (CPU time,
best of `REPEAT` interleaved rounds: the machine is shared, wall-clock times are noise) — ours as returned by `dsl.htn.plan`,
which includes the independent verification of the plan, and the search alone — and plan length in physical
actions. The .mg file is parsed once, outside the timing. Both plans are replayed here on the problem's configuration and must reach the
goal. Goal: faster than GTPyhop on every problem it solves.
"""
from __future__ import annotations

import contextlib
import io
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import blocks_world as bw  # noqa: E402

import dsl  # noqa: E402
from dsl.htn import parse_task, plan, task_network  # noqa: E402
from dsl.htn.search import Limits, _Search  # noqa: E402

REPEAT = 25
"""Rounds of interleaved runs per problem; the best time of each system is reported."""


def replay(p: bw.Problem, actions) -> bool:
    """Execute (name, args…) actions on the problem's configuration; True when the goal is reached."""
    below, holding = dict(p.below), None
    clear = {b: b not in p.below.values() for b in p.blocks}
    for name, *args in actions:
        x = args[0]
        if name in ("pickup", "unstack"):
            if holding or not clear[x] or (name == "pickup") != (below[x] == "table"):
                return False
            if name == "unstack":
                clear[below[x]] = True
            holding, below[x], clear[x] = x, "hand", False
        elif name in ("putdown", "stack"):
            if holding != x:
                return False
            target = "table" if name == "putdown" else args[1]
            if target != "table":
                if not clear[target]:
                    return False
                clear[target] = False
            below[x], clear[x], holding = target, True, None
    return holding is None and all(below[b] == p.goal[b] for b in p.blocks)


def _timed(f):
    """CPU time of one call of `f` and its result (the garbage collector runs as it does for a user)."""
    t0 = time.process_time()
    result = f()
    return time.process_time() - t0, result


def compare(p: bw.Problem, path: Path | None = None):
    """Both systems on one problem, runs interleaved (ours, our search alone, GTPyhop; `REPEAT` rounds) so that
    a change of load on the shared machine hits all three alike; best time of each."""
    domain = dsl.load(str(path or bw.path_of(p)))
    network = task_network(domain, [parse_task("solve")])
    with contextlib.redirect_stdout(io.StringIO()):
        import gtpyhop
        import gtpyhop.examples.blocks_htn  # noqa: F401  (declares its domain and makes it current)
        gtpyhop.set_verbose_level(0)

    def gtpyhop_run():
        state = gtpyhop.State("s")
        state.pos = dict(p.below)
        state.clear = {b: b not in p.below.values() for b in p.blocks}
        state.holding = {"hand": False}
        goal = gtpyhop.Multigoal("g")
        goal.pos = dict(p.goal)
        return lambda: gtpyhop.find_plan(state, [("achieve", goal)])

    first, _ = _timed(lambda: plan(domain, network))      # includes compiling the domain (cached on it)
    best = {"plan": float("inf"), "search": float("inf"), "gtpyhop": float("inf"), "first": first}
    found = result = None
    for _ in range(REPEAT):
        t, found = _timed(lambda: plan(domain, network))
        best["plan"] = min(best["plan"], t)
        t, _ = _timed(lambda: next(_Search(domain, network, Limits(), None).run(enumerate_all=False,
                                                                                 max_length=None)))
        best["search"] = min(best["search"], t)
        run = gtpyhop_run()           # GTPyhop's state and goal are built outside the timing, as ours are
        t, result = _timed(run)
        best["gtpyhop"] = min(best["gtpyhop"], t)
    actions = [(a.name, *a.args) for a in found.actions if a.name in bw.PHYSICAL]
    return best, actions, found.verified, result


def main() -> int:
    """``--large`` adds 60, 80 and 120 blocks (problem files generated in a temporary folder)."""
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"load average {load:.1f}")
    print(f"{'problem':<10} {'blocks':>6} | {'mgc solved':>10} {'first ms':>8} {'plan ms':>8} {'search ms':>9} {'len':>4} | "
          f"{'GTPyhop solved':>14} {'time ms':>8} {'len':>4} | {'speed-up':>8} {'search':>7}")
    slower = []
    problems = [(p, None) for p in bw.problems()]
    with tempfile.TemporaryDirectory() as tmp:
        if "--large" in sys.argv[1:]:
            for n in (60, 80, 120):
                p = bw.problem(n, 1)
                path = Path(tmp) / f"{p.name}.mg"
                path.write_text(bw.mg_text(p), encoding="utf-8")
                problems.append((p, path))
        for p, path in problems:
            best, plan_ours, verified, plan_gt = compare(p, path)
            t_ours, t_search, t_gt = best["plan"], best["search"], best["gtpyhop"]
            ok_ours = verified and replay(p, plan_ours)
            ok_gt = plan_gt is not None and plan_gt is not False and replay(p, plan_gt)
            ratio = t_gt / t_ours if ok_ours and ok_gt else float("nan")
            ratio_search = t_gt / t_search if ok_ours and ok_gt else float("nan")
            if ok_gt and not (ok_ours and t_ours < t_gt):
                slower.append(p.name)
            print(f"{p.name:<10} {len(p.blocks):>6} | {str(ok_ours):>10} {1000 * best['first']:>8.2f} "
                  f"{1000 * t_ours:>8.2f} {1000 * t_search:>9.2f} "
                  f"{len(plan_ours):>4} | {str(ok_gt):>14} {1000 * t_gt:>8.2f} {len(plan_gt or []):>4} | "
                  f"{ratio:>7.2f}x {ratio_search:>6.2f}x")
    if slower:
        print("goal missed (not faster than GTPyhop) on: " + ", ".join(slower))
    else:
        print("goal met: faster than GTPyhop on every problem it solves (verification included)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
