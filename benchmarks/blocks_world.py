"""Blocks-world problems for `bench_htn.py`: one `.mg` encoding of Gupta & Nau's near-optimal algorithm.

The same algorithm GTPyhop's `blocks_htn` example implements (N. Gupta, D. S. Nau, "On the complexity of
blocks-world planning", AIJ 1992): repeatedly move a clear block to its final place when that place is ready
(a done block or the table), else move a clear block that is in the way to the table. GTPyhop computes
"done" by a recursive Python function; STRIPS has no derived predicates, so this encoding keeps a `done(x)`
fact, set by the bookkeeping operator `mark_done` — first for the blocks already in place (task `mark`,
bottom-up), then each time a block reaches its final place. Plan lengths count the four physical actions.

``python benchmarks/blocks_world.py`` regenerates `benchmarks/blocks/bw_NN_S.mg` (N blocks, seed S).
"""
from __future__ import annotations

import random
import sys
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent / "blocks"
SIZES = (5, 10, 20, 30, 40)
SEEDS = (1, 2)
PHYSICAL = ("pickup", "unstack", "putdown", "stack")

DOMAIN = """\
domain {name}
types block
objects {objects}: block
predicates on(x: block, y: block), ontable(x: block), clear(x: block), holding(x: block), handempty,
           goal_on(x: block, y: block), goal_table(x: block), free(x: block), done(x: block)
init handempty,
  {init}

operator pickup(x: block)
  pre ontable(x), clear(x), handempty
  add holding(x)
  del ontable(x), clear(x), handempty
operator unstack(x: block, y: block)
  pre on(x, y), clear(x), handempty
  add holding(x), clear(y)
  del on(x, y), clear(x), handempty
operator putdown(x: block)
  pre holding(x)
  add ontable(x), clear(x), handempty
  del holding(x)
operator stack(x: block, y: block)
  pre holding(x), clear(y)
  add on(x, y), clear(x), handempty
  del holding(x), clear(y)
operator mark_done(x: block)            # bookkeeping: x and everything below it are in their final places
  pre not done(x)
  add done(x)

task solve
task mark
task achieve

method solve_1 = solve: m: mark, a: achieve
  order m < a

# Literals are joined most-bound first, ties in the order written, so the rarest facts come first: `free(x)`
# (a block without a goal position; none in these problems), and a clear done block `y` before the block `x`
# whose final place it is (few blocks are both clear and done; most clear blocks are not done).
# Blocks already in their final places, bottom-up (a block without a goal position is done when what is
# below it is).
method mark_table = mark vars x: block pre ontable(x), goal_table(x), not done(x):
  m: mark_done(x), r: mark
  order m < r
method mark_table_free = mark vars x: block pre free(x), ontable(x), not done(x):
  m: mark_done(x), r: mark
  order m < r
method mark_on = mark vars x: block, y: block pre on(x, y), done(y), goal_on(x, y), not done(x):
  m: mark_done(x), r: mark
  order m < r
method mark_on_free = mark vars x: block, y: block pre free(x), on(x, y), done(y), not done(x):
  m: mark_done(x), r: mark
  order m < r
method mark_end = mark:

# Gupta & Nau: move a clear block to its final place when that place is ready, ...
# (one method per way of taking the block — from the table or from a block z — so that no `take` task is needed)
method to_block = achieve vars x: block, y: block
    pre clear(y), done(y), goal_on(x, y), clear(x), not done(x), ontable(x), handempty:
  t: pickup(x), s: stack(x, y), m: mark_done(x), r: achieve
  order t < s < m < r
method to_block_from_block = achieve vars x: block, y: block, z: block
    pre clear(y), done(y), goal_on(x, y), clear(x), not done(x), on(x, z), handempty:
  t: unstack(x, z), s: stack(x, y), m: mark_done(x), r: achieve
  order t < s < m < r
method to_table = achieve vars x: block, z: block pre clear(x), not done(x), goal_table(x), on(x, z), handempty:
  t: unstack(x, z), p: putdown(x), m: mark_done(x), r: achieve
  order t < p < m < r
method free_to_table = achieve vars x: block, z: block pre free(x), clear(x), not done(x), on(x, z), handempty:
  t: unstack(x, z), p: putdown(x), m: mark_done(x), r: achieve
  order t < p < m < r
# ... else move a clear block that waits for its place out of the way; when nothing moves, stop.
method out_of_the_way = achieve vars x: block, z: block pre clear(x), not done(x), on(x, z), handempty:
  t: unstack(x, z), p: putdown(x), r: achieve
  order t < p < r
method achieved = achieve:
"""


@dataclass(frozen=True)
class Problem:
    """A blocks-world problem: `below[b]` is the block under b or "table"; `goal[b]` likewise (every block)."""

    name: str
    blocks: tuple[str, ...]
    below: dict
    goal: dict


def random_towers(blocks: list[str], rng: random.Random) -> dict:
    """A uniformly shuffled configuration cut into random towers: block → what it stands on."""
    order = blocks[:]
    rng.shuffle(order)
    below, previous = {}, "table"
    for b in order:
        below[b] = "table" if previous == "table" or rng.random() < 0.3 else previous
        previous = b
    return below


def problem(n: int, seed: int) -> Problem:
    rng = random.Random(1000 * n + seed)
    # zero-padded names: sorted by name (the order in which our joins meet them) is the order GTPyhop's
    # dictionaries keep (block order), so both systems consider the blocks in the same order
    width = len(str(n))
    blocks = [f"b{i:0{width}d}" for i in range(1, n + 1)]
    return Problem(f"bw_{n:02d}_{seed}", tuple(blocks), random_towers(blocks, rng), random_towers(blocks, rng))


def mg_text(p: Problem) -> str:
    facts = []
    for b in p.blocks:
        facts.append(f"ontable({b})" if p.below[b] == "table" else f"on({b}, {p.below[b]})")
        if b not in p.below.values():
            facts.append(f"clear({b})")
        facts.append(f"goal_table({b})" if p.goal[b] == "table" else f"goal_on({b}, {p.goal[b]})")
    lines = [", ".join(facts[i:i + 6]) for i in range(0, len(facts), 6)]
    return DOMAIN.format(name=p.name, objects=", ".join(p.blocks), init=",\n  ".join(lines))


def problems() -> list[Problem]:
    return [problem(n, s) for n in SIZES for s in SEEDS]


def path_of(p: Problem) -> Path:
    return HERE / f"{p.name}.mg"


def main() -> int:
    HERE.mkdir(exist_ok=True)
    for p in problems():
        path_of(p).write_text(f"# Generated by benchmarks/blocks_world.py; do not edit.\n{mg_text(p)}", encoding="utf-8")
    print(f"wrote {len(problems())} problems to {HERE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
