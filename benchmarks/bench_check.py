"""Time `mgc check` (parse + check, no output) on a generated 10,000-line `.mg` file. Target: < 1 s.

The file mixes every kind of declaration in realistic proportions: operators with pre/add/del, compound
tasks with methods and partial orders, a lexicon with λ-terms and a Motion Grammar. Run:
``python benchmarks/bench_check.py [--lines N] [--repeat R]``; the median of the runs is reported.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dsl import check_source  # noqa: E402
from dsl.frontend.parser import grammar  # noqa: E402


def generate(lines: int) -> str:
    """A valid `.mg` source of about `lines` lines."""
    out = ["domain generated", "types object, block < object, location", "categories S, NP, N, PP"]
    n = max(1, lines // 40)
    out.append("objects " + "; ".join(f"b{i}: block" for i in range(n)) + "; ground: location")
    out.append("predicates on(o: object, l: location), near(o: object), held(o: object), free")
    out.append("init on(b0, ground), free")
    k = 0
    while len(out) < lines:
        out += [f"# unit {k} → operators, a task, two methods, lexicon entries",
                f"operator GO_{k}(o: object)", "  pre not near(o)", "  add near(o)",
                f"operator TAKE_{k}(o: block, l: location)", "  pre near(o), on(o, l), free",
                "  add held(o)", "  del on(o, l), free",
                f"task fetch_{k}(o: block)",
                f"method fetch_{k}(o) vars l: location pre on(o, l):",
                f"  go: GO_{k}(o), take: TAKE_{k}(o, l)", "  order go < take",
                f"method near_{k} = fetch_{k}(o) vars l: location pre near(o), on(o, l):",
                f"  take: TAKE_{k}(o, l)",
                "lexicon",
                f'  "fetch {k}"  : S/NP     := \\x. fetch_{k}(x)',
                f'  "go {k}"     : S/NP     := \\x. GO_{k}(x)',
                f'  "then {k}"   : (S\\S)/S := \\b a. seq(a, b)',
                f'  "the {k}"    : NP/N     := \\p. the(p)',
                f'  "block {k}"  : N        := block',
                f"grammar g{k}",
                f"  <A{k}> -> [t >= t0] {{x_r = x_0 + 0.5*a_m*t^2; v_r = a_m*t}} <B{k}> ;",
                f"  <B{k}> -> [|x - x_r| < eps] {{close}} | done ;",
                ""]
        k += 1
    return "\n".join(out[:lines]) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lines", type=int, default=10_000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    text = generate(args.lines)
    t = time.perf_counter()
    grammar()
    build = time.perf_counter() - t
    times, cpu = [], []
    for _ in range(args.repeat):
        t, c = time.perf_counter(), time.process_time()
        domain, diagnostics = check_source(text, "generated.mg")
        times.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    errors = [d for d in diagnostics if d.severity.value == "error"]
    if errors or domain is None:
        print("generated file does not check clean:", *errors[:5], sep="\n  ")
        return 1
    print(f"check of a {text.count(chr(10))}-line .mg ({len(text):,} bytes, {len(domain.operators)} operators, "
          f"{len(domain.methods)} methods, {len(domain.lexicon)} lexicon entries): "
          f"median {statistics.median(times):.3f} s wall, {statistics.median(cpu):.3f} s CPU over {args.repeat} "
          f"runs (min {min(times):.3f} s wall; grammar built once before, {build:.3f} s) — target < 1 s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
