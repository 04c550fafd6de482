"""HDDL interop: `dsl.hddl` + `dsl.htn` on generated HDDL suites, next to unified-planning's HDDL reader and
GTPyhop's port of the IPC 2020 total-order blocks world.

Suites (benchmarks/hddl_gen.py): blocks world with the GTOHP method structure (5–40 blocks, total order, and a
partial order that orders only the tasks of one goal tower), typed transport (2–16 packages on 8 locations,
two trucks, total and partial order). Per problem: solved (a verified plan within `MAX_NODES`), our HDDL
read time, planning time (including plancheck's verification), nodes, plan length (actions other than
``nop`` and the goal action); unified-planning's ``PDDLReader.parse_problem`` time on the same two files;
GTPyhop's time and plan length on the blocks world (its own Python port of the same methods). CPU times, best
of `REPEAT`. Run: ``.venv/bin/python benchmarks/bench_hddl.py [--quick]``.
"""
from __future__ import annotations

import contextlib
import importlib.util
import io
import platform
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import hddl_gen as gen  # noqa: E402

from dsl.core.diagnostics import LimitExceeded, MgError  # noqa: E402
from dsl.hddl import import_hddl  # noqa: E402
from dsl.htn import plan  # noqa: E402

REPEAT = 3
MAX_NODES = 50_000
"""Node budget per problem here (the planner's default is 200,000): partial-order blocks worlds with a goal
explode combinatorially, and the suite should finish in a few minutes on a shared 2-core machine."""

GTOHP = Path(importlib.util.find_spec("gtpyhop").submodule_search_locations[0]) / "examples" / \
    "ipc-2020-total-order" / "Blocksworld-GTOHP" / "domain.py" if importlib.util.find_spec("gtpyhop") else None


def best(fn, repeat: int = REPEAT):
    out, t = None, float("inf")
    for _ in range(repeat):
        t0 = time.process_time()
        out = fn()
        t = min(t, time.process_time() - t0)
    return t, out


def ours(p: gen.Problem):
    t_read, imported = best(lambda: import_hddl(p.domain_text, p.problem_text, "domain.hddl", "problem.hddl"))
    domain = imported.domain

    def solve():
        try:
            return plan(domain, domain.network, max_nodes=MAX_NODES)
        except (LimitExceeded, MgError):
            return None

    t_plan, found = best(solve, 1 if p.size >= 20 else REPEAT)
    if found is None:
        return t_read, t_plan, None, MAX_NODES
    length = sum(1 for a in found.actions if a.name not in ("nop", imported.goal_action))
    return t_read, t_plan, length, found.nodes


def up_read(p: gen.Problem, folder: Path):
    try:
        from unified_planning.io import PDDLReader
    except ImportError:
        return None
    d, q = folder / f"{p.name}-domain.hddl", folder / f"{p.name}-problem.hddl"
    d.write_text(p.domain_text, encoding="utf-8")
    q.write_text(p.problem_text, encoding="utf-8")
    try:
        PDDLReader().parse_problem(str(d), str(q))           # warm-up: the reader builds its grammar once
    except Exception as exc:                                 # noqa: BLE001  (an outside reader's refusal)
        return f"refused ({type(exc).__name__})"
    return best(lambda: PDDLReader().parse_problem(str(d), str(q)))[0]


def gtpyhop_module():
    if GTOHP is None or not GTOHP.exists():
        return None, None
    import gtpyhop
    with contextlib.redirect_stdout(io.StringIO()):
        spec = importlib.util.spec_from_file_location("bw_gtohp_domain", GTOHP)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        gtpyhop.set_verbose_level(0)
    return gtpyhop, module


def gtpyhop_plan(gtpyhop, module, p: gen.Problem):
    def run():
        gtpyhop.set_current_domain(module.the_domain)
        state = gtpyhop.State("s")
        state.blocks = set(p.gtpyhop["on"])
        state.on = {b: u for b, u in p.gtpyhop["on"].items() if u != "table"}
        state.ontable = {b for b, u in p.gtpyhop["on"].items() if u == "table"}
        state.clear = set(state.blocks) - set(state.on.values())
        state.handempty, state.holding, state.holding_size = True, None, None
        with contextlib.redirect_stdout(io.StringIO()):
            return gtpyhop.find_plan(state, list(p.gtpyhop["tasks"]))
    t, result = best(run, 1 if p.size >= 20 else REPEAT)
    if not result:
        return t, None
    return t, sum(1 for a in result if a[0] != "nop")


def suite(quick: bool) -> list[gen.Problem]:
    sizes_b = (5, 10, 20) if quick else (5, 10, 20, 40)
    sizes_t = (2, 4) if quick else (2, 4, 8, 16)
    out = [gen.blocks(n, ordered=True) for n in sizes_b] + [gen.blocks(n, ordered=False) for n in sizes_b[:3]]
    out += [gen.blocks(n, ordered=True, with_goal=True) for n in sizes_b[:3]]
    out += [gen.transport(k, ordered=True) for k in sizes_t] + [gen.transport(k, ordered=False) for k in sizes_t]
    return out


def main(argv: list[str]) -> int:
    quick = "--quick" in argv
    gtpyhop, module = gtpyhop_module()
    print(f"# bench_hddl: Python {platform.python_version()}, {platform.machine()}, CPU seconds, best of {REPEAT}")
    print("| problem | order | solved | read (ours) | read (unified-planning) | plan (ours) | nodes | length "
          "| GTPyhop plan | GTPyhop length |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as tmp:
        for p in suite(quick):
            t_read, t_plan, length, nodes = ours(p)
            t_up = up_read(p, Path(tmp))
            gt = ("–", "–")
            if p.family == "blocks" and p.ordered and module is not None:
                t_gt, len_gt = gtpyhop_plan(gtpyhop, module, p)
                gt = (f"{t_gt * 1000:.1f} ms", str(len_gt) if len_gt is not None else "failed")
            print(f"| {p.name} | {'total' if p.ordered else 'partial'} | {'yes' if length is not None else 'no'} "
                  f"| {t_read * 1000:.1f} ms | {'–' if t_up is None else t_up if isinstance(t_up, str) else f'{t_up * 1000:.1f} ms'} "
                  f"| {t_plan * 1000:.1f} ms | {nodes} | {length if length is not None else '–'} | {gt[0]} | {gt[1]} |",
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
