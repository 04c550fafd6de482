"""The Motion Grammar runtime (`dsl.mg`) as a controller, next to the hand-written tracking loop.

Measures:
- control ticks per second of the online parser driving the 7-DOF LWA3 with Fig. 12's trapezoid grammar:
  each tick reads the sensors (FK of the TCP → task coordinates), turns them into tokens (the time guards),
  advances the parse, applies the rule in force (x_r, v_r) and Eq. (2) (Jacobian, damped inverse, null-space
  projector) and integrates — the goal is ≥ 1 kHz, the rate of a real arm's control loop;
- the same with the parse alone (fixed sensor values) and Eq. (2) alone, to show where the time goes;
- the same move through `kinematics.tracking.track` (Fig. 12 and Eq. (2) hand-written, no grammar);
- wall time to reenact the Fig. 4 assembly (Fig. 8's first string, six connections) with `mgc simulate`.

Run: ``.venv/bin/python benchmarks/bench_mg.py``.
"""
from __future__ import annotations

import time

import numpy as np

import dsl
import grammars
from dsl.mg import OnlineParser, compile_grammar
from kinematics import Gains, fk, load_urdf
from kinematics.assembly import HOME, MoveProfile, eq2_velocity, pose_of, x4_of
from kinematics.profiles import CartesianProfile
from kinematics.task_control import ArmChain
from kinematics.tracking import track
from mgc.simulate import simulate

RATE = 1000.0
MOVES = 6


def main() -> None:
    model = load_urdf(grammars.path("robots", "lwa3.urdf"))
    tcp = model.link_index("tcp")
    arm = model.chain_dofs(tcp)
    chain = ArmChain.build(model, tcp, arm)
    gains = Gains(k_x=12.0, k_q=0.5, damping=1e-4)
    compiled = compile_grammar(dsl.load(grammars.path("assembly.mg")).grammar_map["trapezoid"], {})
    q0 = np.array(HOME, dtype=float)
    x0 = x4_of(fk(model, q0)[tcp])
    goal = x0 + np.array([0.15, -0.2, -0.2, 0.05])
    move = MoveProfile.plan(x0, goal, 0.3, 0.8)
    n_ticks = int(np.ceil(move.tn * RATE)) + 50
    dt = 1.0 / RATE

    # full controller: sensors → tokens → parse → rule → Eq. (2) → integrate
    ticks, start, cpu = 0, time.perf_counter(), time.process_time()
    for _ in range(MOVES):
        q = q0.copy()
        parser = OnlineParser(compiled, constants=move.variables(0.0), trace=False)
        for k in range(n_ticks):
            poses = fk(model, q)
            out = parser.tick({"time": k * dt, "x": x4_of(poses[tcp])})
            q[arm] += eq2_velocity(model, q, tcp, arm, out["x_r"], out["v_r"], gains, poses, chain) * dt
            ticks += 1
    full = ticks / (time.perf_counter() - start)
    full_cpu = ticks / (time.process_time() - cpu)
    err = float(np.linalg.norm(x4_of(fk(model, q)[tcp]) - goal))

    # the parse alone
    ticks, start, cpu = 0, time.perf_counter(), time.process_time()
    for _ in range(MOVES):
        parser = OnlineParser(compiled, constants=move.variables(0.0), trace=False)
        for k in range(n_ticks):
            parser.tick({"time": k * dt, "x": x0})
            ticks += 1
    parse_only = ticks / (time.perf_counter() - start)
    parse_cpu = ticks / (time.process_time() - cpu)

    # Eq. (2) alone (with FK), references from the closed form
    ticks, start, cpu = 0, time.perf_counter(), time.process_time()
    for _ in range(MOVES):
        q = q0.copy()
        for k in range(n_ticks):
            poses = fk(model, q)
            x_r, v_r = move.sample(k * dt)
            q[arm] += eq2_velocity(model, q, tcp, arm, x_r, v_r, gains, poses, chain) * dt
            ticks += 1
    eq2_only = ticks / (time.perf_counter() - start)
    eq2_cpu = ticks / (time.process_time() - cpu)

    # the hand-written loop of kinematics.tracking (same move as a Cartesian profile)
    profile = CartesianProfile.plan(pose_of(x0), pose_of(goal), 0.3, 0.8, 3.0, 8.0)
    ticks, start, cpu = 0, time.perf_counter(), time.process_time()
    for _ in range(MOVES):
        tr = track(model, q0, profile, tcp, gains=gains, rate=RATE, dofs=arm, eps=1e-4)
        ticks += len(tr.times)
    tracking = ticks / (time.perf_counter() - start)
    tracking_cpu = ticks / (time.process_time() - cpu)

    # Fig. 4's assembly, reenacted end to end
    string = dsl.load(grammars.path("assembly.mg")).automaton_map["fig8"].strings[0]
    start, cpu = time.perf_counter(), time.process_time()
    result = simulate(grammars.path("assembly.mg"), list(string), trace=False)
    wall = time.perf_counter() - start
    wall_cpu = time.process_time() - cpu

    print(f"{'measure':56s} {'wall':>10s} {'CPU':>10s}")
    print(f"{'online parser + Eq. (2), ticks/s (trapezoid, 7 DOF)':56s} {full:10,.0f} {full_cpu:10,.0f}")
    print(f"{'online parser alone (tokens, parse, rule), ticks/s':56s} {parse_only:10,.0f} {parse_cpu:10,.0f}")
    print(f"{'Eq. (2) alone with FK, ticks/s':56s} {eq2_only:10,.0f} {eq2_cpu:10,.0f}")
    print(f"{'kinematics.tracking.track (hand-written), ticks/s':56s} {tracking:10,.0f} {tracking_cpu:10,.0f}")
    print(f"{'Fig. 4 reenactment, s':56s} {wall:10.2f} {wall_cpu:10.2f}")
    print(f"final task-space error after the move: {err:.2e} m; reenactment: {result.sim_time:.1f} s simulated, "
          f"{result.ticks} ticks at 100 Hz, completed {result.completed}, graph matches {result.graph_matches}, "
          f"{result.paths_checked} paths checked")


if __name__ == "__main__":
    main()
