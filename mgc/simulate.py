"""`mgc simulate`: the arm reenacts an assembly — a string of the assembly DFA expanded by the
pick-and-place Motion Grammar (Fig. 13) over Fig. 12's trapezoids, parsed online (`dsl.mg`).

1. *load*: the `.mg` file's assembly automaton (its first, or ``automaton=``; a learned file works: it only
   needs an automaton) and the pick-and-place grammar (the file's ``pick_place``, else the shipped one in
   ``grammars/assembly.mg``); the string is the automaton's first word (shortest first) or ``string=``;
2. *plan*: the connection graph of the string and every part's pose, all at once (`dsl.assembly.plan_layout`,
   Section VI.B corrected), moved rigidly into the arm's reach (`kinematics.assembly.site_layout`); the
   loose parts lie in rows beside the assembly site; every grasp, planned and loose, is checked reachable by
   inverse kinematics within the joint limits (`up_front_reach`, which `mgc verify` runs too) — an assembly
   the arm cannot build is an `MgError` (E805) naming the part, before anything moves;
3. *check*: every placement, in the order the grammar makes them, collision-free (`check_placements`) before
   the first move; each arm path is checked again by ``{trapezoid}`` before it starts;
4. *run*: the DFA as a right-linear grammar over Fig. 13 (`dsl.mg.task_grammar`), compiled (LL(1)) against
   the registry of `mgc.bindings`, drives the 7-DOF arm tick by tick through Eq. (2); a part moves only while
   grasped and is released at the gripper's forward-kinematics pose;
5. *judge*: each connection's screw and hole against the plan (2 mm, 2°), the final connection graph read
   back from the part poses against the demonstrated one.
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

import dsl
import grammars
from mgc import shipped
from dsl.assembly import (BAR, SCREW, Connection, ConnectionGraph, ObjectId, Pose, format_symbol,
                          graph_from_symbols, parse_symbol)
from dsl.automata import words
from dsl.core import MgError, Span, error
from dsl.core import AutomatonDecl, Call, Domain, GrammarDecl, NonterminalRef, Num
from dsl.learn import automaton_dfa
from dsl.mg import OnlineParser, Supervisor, TraceEntry, compile_grammar, task_grammar
from kinematics import Gains
from kinematics.assembly import (E_REACH, FINGER_SPEED, AssemblyPlant, check_placements, loose_layout,
                                 part_geometry, part_name, part_transform, placement_order, planar_pose,
                                 site_layout, tilt, up_front_reach)

from mgc.bindings import PLACED_TOLERANCE, assembly_registry
from mgc.output import atomic_write, ensure_folder
from mgc.replay import Replay, ReplayObject, write_replay

E_NO_AUTOMATON = "E530"
"""The file declares no automaton (or not the one asked for) to take the assembly string from."""
E_NO_GRAMMAR = "E531"
"""No pick-and-place grammar: neither in the file nor in the shipped grammars/assembly.mg."""
E_STRING = "E532"
"""The assembly string is empty or a symbol is not a connection symbol."""

MAX_TIME_PER_SYMBOL = 120.0
"""Simulated seconds allowed per connection symbol before the run is stopped as stuck (a symbol takes
about 15 s: two pick-and-places of six moves each)."""

LOG_EVERY = 5
"""Trajectory log decimation: one sample every this many control ticks (the trace keeps every event)."""


@dataclass(frozen=True)
class SimulateSettings:
    """Control rate, speed limits of Fig. 12's profiles in task coordinates, ε of the guards, gains."""

    rate: float = 100.0
    v_lin: float = 0.3
    a_lin: float = 0.8
    eps: float = 5e-4
    finger_speed: float = FINGER_SPEED
    gains: Gains = Gains(k_x=12.0, k_q=0.5, damping=1e-4)


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Everything one reenactment produced; `summary()` is the JSON of ``mgc simulate --format json``."""

    source: str
    automaton: str
    string: tuple[str, ...]
    status: str
    graph_matches: bool
    connections: tuple[dict, ...]
    collisions: tuple[dict, ...]
    parts: dict
    planned: dict
    fault: dict | None
    ticks: int
    sim_time: float
    wall_time: float
    paths_checked: int
    placements_checked: int
    final_qdot: tuple[float, ...] = ()
    contacts: tuple[dict, ...] = ()
    handled: tuple[dict, ...] = ()
    trace: tuple[TraceEntry, ...] = ()
    log: dict = field(default_factory=dict)
    files: dict = field(default_factory=dict)

    @property
    def completed(self) -> bool:
        return (self.status == "completed" and self.graph_matches and all(c["ok"] for c in self.connections)
                and not self.collisions)

    def summary(self) -> dict:
        return {"source": self.source, "automaton": self.automaton, "string": list(self.string),
                "status": self.status, "completed": self.completed, "graph_matches": self.graph_matches,
                "collisions": list(self.collisions), "contacts": list(self.contacts), "connections": list(self.connections),
                "parts": self.parts, "planned": self.planned, "fault": self.fault, "ticks": self.ticks,
                "sim_time": round(self.sim_time, 4), "wall_time": round(self.wall_time, 3),
                "paths_checked": self.paths_checked, "placements_checked": self.placements_checked,
                "final_joint_velocity": list(self.final_qdot), "handled": list(self.handled),
                "files": dict(self.files)}


# ---------------------------------------------------------------------------------------------- loading


def _pick_place(domain: Domain, name: str | None) -> GrammarDecl:
    wanted = name or "pick_place"
    if wanted in domain.grammar_map:
        return domain.grammar_map[wanted]
    if name is None:
        shipped_domain = dsl.load(grammars.path("assembly.mg"))
        if wanted in shipped_domain.grammar_map:
            return shipped_domain.grammar_map[wanted]
    raise MgError(error(E_NO_GRAMMAR, f"no grammar {wanted!r} in {domain.source}", Span.unknown(domain.source)))


def _automaton(domain: Domain, name: str | None) -> AutomatonDecl:
    if name is not None:
        if name not in domain.automaton_map:
            raise MgError(error(E_NO_AUTOMATON, f"no automaton {name!r} in {domain.source} (it has "
                                f"{', '.join(a.name for a in domain.automata) or 'none'})", Span.unknown(domain.source)))
        return domain.automaton_map[name]
    if not domain.automata:
        raise MgError(error(E_NO_AUTOMATON, f"{domain.source} declares no automaton to take the assembly "
                                            "string from", Span.unknown(domain.source)))
    return domain.automata[0]


def parse_string(text: str | Sequence[str]) -> tuple[Connection, ...]:
    """``"1.0-0→0.0-0" "1.0-0→0.1-0"`` (quoted or bare, spaces or commas) or a list of symbols."""
    items = text if not isinstance(text, str) else [t for t in text.replace(",", " ").replace('"', " ").split()]
    if not items:
        raise MgError(error(E_STRING, "the assembly string is empty", Span.unknown("--string")))
    return tuple(parse_symbol(s, Span.unknown("--string")) for s in items)


def connect_ref(symbol: str) -> NonterminalRef:
    """``<connect(part(p, q), r, part(x, y), z)>`` for the symbol ``p.q-r→x.y-z``."""
    c = parse_symbol(symbol)
    s, b = c.source, c.target
    return NonterminalRef("connect", (Call("part", (Num(s.obj.type), Num(s.obj.number))), Num(s.point),
                                      Call("part", (Num(b.obj.type), Num(b.obj.number))), Num(b.point)))


# ---------------------------------------------------------------------------------------------- running


def simulate(file: str | Path, string: str | Sequence[str] | None = None, *, automaton: str | None = None,
             grammar: str | None = None, supervisor: str | None = None,
             settings: SimulateSettings = SimulateSettings(), out: str | Path | None = None,
             obstacles: Sequence[tuple[ObjectId, Pose]] = (), trace: bool = True,
             precheck: bool = True) -> SimulationResult:
    """Reenact an assembly (see the module docstring); `MgError` for bad input, never for a failed run.

    `obstacles` moves parts of the assembly to other start poses (a part left in the way); `precheck=False`
    skips the placement check before the first move, leaving the checks each move makes before it starts."""
    started = _time.perf_counter()
    domain = dsl.load(str(file))
    base = Path(str(file)).resolve().parent
    decl = _automaton(domain, automaton)
    dfa = automaton_dfa(decl, base)
    if string is None:
        first = next(iter(words(dfa, max_length=256, limit=1)), None)
        if first is None:
            raise MgError(error(E_STRING, f"automaton {decl.name} accepts no string", decl.span))
        symbols = tuple(parse_symbol(s, decl.span) for s in first)
    else:
        symbols = parse_string(string)
    texts = tuple(format_symbol(c) for c in symbols)
    kit = shipped.kit()
    graph = graph_from_symbols(symbols, kit)
    where = decl.span if string is None else Span.unknown("--string")
    layout = site_layout(graph, kit, where)
    planned = {o: part_transform(p) for o, p in layout.items()}
    start = loose_layout(graph, kit)
    for o, pose in obstacles:  # tests: a part left in the way
        start[o] = part_transform(pose)
    model = shipped.robot()
    unreachable = up_front_reach(model, kit, graph, layout, start)  # the same checks `mgc verify` makes
    if unreachable:
        raise MgError([error(E_REACH, p.message, where) for p in unreachable])
    plant = AssemblyPlant(model, kit, graph, planned, start, settings.finger_speed)
    registry = assembly_registry(plant, settings)
    pick_place = _pick_place(domain, grammar)
    top = task_grammar(dfa, pick_place, lambda s: connect_ref(s) if _is_symbol(s) else None,
                       name=f"{pick_place.name} under automaton {decl.name}")
    compiled = compile_grammar(top, registry)
    sup = None
    if supervisor is not None:
        sdecl = _automaton(domain, supervisor)
        sup = Supervisor(automaton_dfa(sdecl, base), sdecl.name)
    parser = OnlineParser(compiled, constants={"eps": settings.eps}, supervisor=sup, trace=trace)
    order = placement_order(symbols)
    static = check_placements(plant.world, order, planned) if precheck else []
    fault = None
    status = "completed"
    log_t, log_q = [plant.time], [plant.q.copy()]
    log_moved: list[dict] = [{}]       # per logged sample: the poses of parts held now or just let go
    dt = 1.0 / settings.rate
    ticks = 0
    if static:
        for o, hits in static:
            plant.collisions.append({"kind": "placement", "objects": [part_name(o), *hits]})
        status = "refused"
        fault = {"kind": "refused", "message": "planned placements collide before the first move: " +
                 "; ".join(f"{part_name(o)} with {', '.join(h)}" for o, h in static), "stack": [], "tick": 0,
                 "time": 0.0, "token": None, "expected": [], "objects": sorted({n for o, h in static
                                                                                for n in (part_name(o), *h)})}
    else:
        remaining = list(texts)
        reference = None
        limit = MAX_TIME_PER_SYMBOL * max(1, len(texts))
        while parser.running:
            events: tuple[str, ...] = ()
            if parser.wants_event():
                if remaining:
                    events = (remaining.pop(0),)
                else:
                    parser.finish()
            sensors = {"time": plant.time, "x": plant.x()}
            outputs = parser.tick(sensors, events)
            ticks += 1
            if outputs is not None and "x_r" in outputs:
                reference = np.asarray(outputs["x_r"], dtype=float)
            if outputs is None:
                plant.last_qdot = np.zeros(len(plant.arm))
                plant.step(None, dt)  # fault: zero joint velocity
            elif "x_r" in outputs and "v_r" in outputs and parser.running:
                qdot = plant.eq2_velocity(outputs["x_r"], outputs["v_r"], settings.gains)
                plant.last_qdot = qdot
                plant.step(qdot, dt)
            else:
                plant.last_qdot = np.zeros(len(plant.arm))
                plant.step(np.zeros(len(plant.arm)), dt)
            if ticks % LOG_EVERY == 0 or not parser.running:
                log_t.append(plant.time)
                log_q.append(plant.q.copy())
                log_moved.append(_moving_parts(plant, log_moved[-1]))
            if plant.time > limit and parser.running:
                status = "timeout"
                break
        if parser.fault is not None:
            status = "fault"
            fault = parser.fault.to_json()
            if fault["kind"] == "timeout" and reference is not None:  # say where the arm got stuck
                gap = float(np.linalg.norm(plant.x() - reference)) * 1000
                part = f" handling {part_name(plant.focus)}" if plant.focus is not None else ""
                fault["message"] += f"{part}: the TCP stopped {gap:.1f} mm (task coordinates) from x_r"
        elif status != "timeout" and parser.status != "accepted":
            status = parser.status
    if status == "completed" and any(c["kind"] == "contact" for c in plant.collisions):
        status = "collision"        # a part released pressed into another deeper than the contact tolerance
    connections = _judge(plant, graph, kit)
    final = _read_graph(plant, graph, kit)
    result = SimulationResult(
        str(file), decl.name, texts, status, final == graph.connections, tuple(connections),
        tuple(plant.collisions), {part_name(o): planar_pose(p).to_json() for o, p in sorted(plant.parts.items())},
        {part_name(o): p.to_json() for o, p in sorted(layout.items())}, fault, ticks, plant.time,
        _time.perf_counter() - started, plant.paths_checked, len(order),
        tuple(float(v) for v in plant.last_qdot), tuple(plant.contacts), tuple(plant.handled), tuple(parser.trace),
        {"joints": list(model.dof_names), "rate": settings.rate, "every": LOG_EVERY,
         "samples": [{"time": round(float(t), 4), "q": [round(float(v), 6) for v in q]}
                     for t, q in zip(log_t, log_q)]})
    if out is not None:
        result = _write(result, Path(out), plant, graph, kit, (start, log_moved, model))
    return result


def _moving_parts(plant: AssemblyPlant, before: dict) -> dict:
    """The poses of the part held now (moving with the hand) and of the parts held at the sample before
    (where they came to rest)."""
    out = {o: plant.parts[o].copy() for o in before}
    if plant.grasped is not None:
        out[plant.grasped] = plant.poses[plant.tcp] @ plant.grasp
    return out


def simulate_replay(result: SimulationResult, plant: AssemblyPlant, graph: ConnectionGraph, kit, start: dict,
                    moved: list[dict], model) -> Replay:
    """The 3D replay of a reenactment: the arm, every part (moving with the hand while held), and as the
    timeline each connection symbol from the token that starts it and each part's pick-and-place."""
    times = np.array([s["time"] for s in result.log["samples"]])
    q = np.array([s["q"] for s in result.log["samples"]])
    objects = {}
    for o, kind in graph.objects:
        poses = np.empty((len(times), 4, 4))
        pose = np.asarray(start[o], dtype=float)
        for k in range(len(times)):
            pose = moved[k].get(o, pose) if k < len(moved) else pose
            poses[k] = pose
        colour = tuple(int(c) for c in (kit.bar(kind).colour if o.type == BAR else kit.screw.colour))
        objects[part_name(o)] = ReplayObject(part_geometry(o, kind, kit), poses, colour)
    end = float(times[-1]) if len(times) else 0.0
    tokens = [(e.time, e.token) for e in result.trace if e.event == "token" and e.token and _is_symbol(e.token)]
    timeline = [(t, tokens[i + 1][0] if i + 1 < len(tokens) else end, f"connect {tok}")
                for i, (t, tok) in enumerate(tokens)]
    timeline += [(h["grasped"], h["released"] if h["released"] is not None else end, f"{h['part']}: pick and place")
                 for h in result.handled]
    return Replay(model, shipped.robot_path(), times, q, objects, sorted(timeline),
                  f"mgc simulate {Path(result.source).name}")


def _is_symbol(text: str) -> bool:
    try:
        parse_symbol(text)
        return True
    except MgError:
        return False


def _judge(plant: AssemblyPlant, graph: ConnectionGraph, kit) -> list[dict]:
    """Each connection's screw and bar hole against the plan: position error (mm) and angle error (°)."""
    out = []
    for c in sorted(graph.connections):
        bar, screw = c.bar, c.screw
        offset = np.array([kit.bar(graph.kind(bar)).holes[c.target.point], 0.0, 0.0, 1.0])
        hole_now, hole_plan = (plant.parts[bar] @ offset)[:3], (plant.planned[bar] @ offset)[:3]
        pos = max(float(np.linalg.norm(hole_now - hole_plan)),
                  float(np.linalg.norm(plant.parts[screw][:3, 3] - plant.planned[screw][:3, 3])))
        ang = max(plant.placement_error(bar)[1], tilt(plant.parts[screw]))
        ok = pos <= PLACED_TOLERANCE[0] and ang <= PLACED_TOLERANCE[1]
        out.append({"symbol": format_symbol(c), "position_error_mm": round(pos * 1000, 3),
                    "angle_error_deg": round(math.degrees(ang), 3), "ok": ok})
    return out


def _read_graph(plant: AssemblyPlant, graph: ConnectionGraph, kit) -> frozenset[Connection]:
    """The connections the final part poses make: a screw whose axis passes within 3 mm of a hole of a bar
    it reaches down through."""
    from dsl.assembly import PointRef

    found = set()
    screw = kit.screw
    for s, _ in graph.objects:
        if s.type != SCREW:
            continue
        ps = plant.parts[s]
        top, bottom = ps[2, 3] + screw.head_height, ps[2, 3] - screw.shaft_length
        for b, kind in graph.objects:
            if b.type != BAR:
                continue
            pb = plant.parts[b]
            bar = kit.bar(kind)
            if not (bottom < pb[2, 3] + bar.thickness + 1e-3 and top > pb[2, 3] - 1e-3):
                continue
            for h, off in enumerate(bar.holes):
                hole = (pb @ np.array([off, 0.0, 0.0, 1.0]))[:2]
                if np.linalg.norm(hole - ps[:2, 3]) < 0.003:
                    found.add(Connection(PointRef(s, 0), PointRef(b, h)))
    return frozenset(found)


def _write(result: SimulationResult, out: Path, plant: AssemblyPlant, graph: ConnectionGraph, kit,
           replay: tuple) -> SimulationResult:
    import json

    ensure_folder(out)
    files = {"summary": str(out / "summary.json"), "trajectory": str(out / "trajectory.json"),
             "plot": str(out / "assembly.png"), "replay": str(out / "replay.html")}
    write_replay(simulate_replay(result, plant, graph, kit, *replay), out / "replay.html")
    if result.trace:
        files["trace"] = str(out / "trace.json")
        atomic_write(files["trace"], json.dumps([e.to_json() for e in result.trace], ensure_ascii=False))
    atomic_write(files["trajectory"], json.dumps(result.log))
    atomic_write(files["plot"], _plot(plant, graph, kit))
    result = SimulationResult(**{**result.__dict__, "files": files})
    atomic_write(files["summary"], json.dumps(result.summary(), ensure_ascii=False, indent=2))
    return result


def _plot(plant: AssemblyPlant, graph: ConnectionGraph, kit) -> bytes:
    """Top view of the final assembly (filled) over the plan (dashed outlines), PNG bytes."""
    import io

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon

    fig, ax = plt.subplots(figsize=(6, 6), dpi=100)
    for o, kind in graph.objects:
        for frame, style in ((plant.planned[o], dict(fill=False, ls="--", ec="grey")),
                             (plant.parts[o], dict(fc="#c49254" if o.type == BAR else "#466ebe", ec="black",
                                                   alpha=0.85))):
            if o.type == BAR:
                bar = kit.bar(kind)
                corners = [(sx * bar.length / 2, sy * bar.width / 2) for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
                pts = [(frame @ np.array([u, v, 0.0, 1.0]))[:2] for u, v in corners]
                ax.add_patch(Polygon(pts, closed=True, **style))
                for off in bar.holes:
                    hx, hy = (frame @ np.array([off, 0.0, 0.0, 1.0]))[:2]
                    ax.add_patch(Circle((hx, hy), bar.hole_diameter / 2, fc="white", ec="black", lw=0.5))
            else:
                ax.add_patch(Circle(tuple(frame[:2, 3]), kit.screw.head_diameter / 2, zorder=3, **style))
        ax.annotate(part_name(o), tuple(plant.parts[o][:2, 3]), fontsize=7, ha="center", va="bottom")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("final assembly (filled) over the plan (dashed)")
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()
