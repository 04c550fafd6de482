"""The `mgc run` pipeline: command → task network → plan → execution on the simulated arm → recognition.

1. *translate*: the operator's command is parsed with the file's CCG lexicon into a task network — or the
   network is given directly as tasks (``--task 'pick_up(block1)'``), or, with neither, the file's own
   ``init tasks`` are planned, as ``mgc plan`` does (`dsl.request.task_request`);
2. *plan*: `dsl.htn.plan`, verified by the independent checker;
3. *execute*: the primitive actions run on the LWA3 in simulation (`kinematics.execute`) through the motion
   registry below, with collision and joint-limit checks;
4. *recognize*: the recognizer (`dsl.recognize`) reads the actions that were **executed** (with outcome
   ok), not the plan — so a failed action leaves its goal pending in the report.

Object positions come from a scene file (`kinematics.scene`): ``--scene PATH``, or else
``scenes/<name>.json`` next to the `.mg` file, or else the shipped ``grammars/scenes/<name>.json``, where
<name> is the `.mg` file's stem. Outputs under ``--out DIR``: ``trajectory.json`` (per control tick: time,
joints, TCP pose; events, executed actions, violations), ``trajectory.png`` (joints and TCP over time) and
``summary.json`` (what `--format json` prints).
"""
from __future__ import annotations

import io
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import dsl
import grammars
from dsl.core import Domain, MgError, Span, TaskNetwork, error
from dsl.htn import Plan, plan
from dsl.recognize import Recognizer, Report
from dsl.request import task_request
from kinematics import Execution, execute, load_scene, load_urdf, make_simulation, plan_reach
from kinematics import MOTION_ROUTINES as routines
from kinematics import Scene

from mgc.output import atomic_write
from mgc.replay import Replay, ReplayObject, write_replay


def motion_registry() -> dict:
    """Action name → motion routine: the binding of a domain's primitive actions to the arm."""
    return {
        "GO_TO": routines.go_to,
        "SEARCH": routines.search,
        "MOVE_HAND_TO": routines.move_hand_to,
        "CLOSE_FINGERS": routines.close_fingers,
        "MOVE_HAND_UP": routines.move_hand_up,
        "OPEN_FINGERS": routines.open_fingers,
        "PLACE": routines.place,
        "PUT_DOWN": routines.place,
        "PICK": routines.pick,
    }


@dataclass(frozen=True, eq=False)
class RunResult:
    """Everything one run produced; `summary()` is the documented JSON of ``mgc run --format json``."""

    domain: Domain
    command: str | None
    network: TaskNetwork
    plan: Plan
    scene: Scene
    execution: Execution
    reports: tuple[Report, ...]
    files: dict
    warnings: tuple[str, ...] = ()

    @property
    def completed(self) -> bool:
        return self.execution.succeeded and len(self.execution.actions) == len(self.plan.actions)

    def summary(self) -> dict:
        ex = self.execution
        last = self.reports[-1] if self.reports else None
        return {
            "file": self.domain.source,
            "command": self.command,
            "task_network": self.network.to_json(),
            "plan": [a.to_json() for a in self.plan.actions],
            "scene": self.scene.source,
            "executed": [a.to_json() for a in ex.actions],
            "completed": self.completed,
            "duration": float(ex.times[-1]) if len(ex.times) else 0.0,
            "collisions": [v.to_json() for v in ex.violations if v.kind == "collision"],
            "violations": [v.to_json() for v in ex.violations],
            "contacts": [c.to_json() for c in ex.contacts],
            "recognition": [r.to_json() for r in self.reports],
            "goals": {"completed": [c.to_json() for c in last.completed if c.goal] if last else [],
                      "pending": [p.to_json() for p in last.pending] if last else []},
            "files": dict(self.files),
            "warnings": list(self.warnings),
        }


def find_scene(mg_path: str | Path, explicit: str | Path | None = None) -> Path:
    """The scene for a `.mg` file (see the module docstring); MgError naming the places looked at."""
    if explicit is not None:
        return Path(explicit)
    stem = Path(mg_path).stem
    candidates = [Path(mg_path).parent / "scenes" / f"{stem}.json", grammars.path("scenes", f"{stem}.json")]
    for c in candidates:
        if c.is_file():
            return c
    raise MgError(error("E414", f"no scene with object positions for {Path(mg_path).name}",
                        Span.unknown(str(mg_path)), "looked for " + " and ".join(str(c) for c in candidates),
                        "give one with --scene PATH (format: docs/cli.md, `mgc run`)"))


def _check_scene_has_objects(found: Plan, scene: Scene) -> None:
    names = set(scene.objects) | set(scene.locations)
    missing = sorted({a for act in found.actions for a in act.args if a not in names})
    if missing:
        raise MgError(error("E416", f"the plan names {', '.join(missing)}, which the scene does not place",
                            Span.unknown(scene.source), "add them to \"objects\" or \"locations\""))


def run_pipeline(mg_path: str | Path, command: str | None = None, tasks: Sequence[str] = (), *,
                 scene_path: str | Path | None = None, out: str | Path | None = None,
                 fail_at: str | None = None, reading: int | None = None,
                 progress: Callable[[int, int, str], None] | None = None,
                 package_dirs: Sequence[str | Path] = ()) -> RunResult:
    """Translate, plan, execute and recognize; write the trajectory log and plot under `out` if given.
    `package_dirs` are where the scene's robot (URDF or xacro) finds ``package://`` and ``$(find)``."""
    domain = dsl.load(mg_path)
    network = task_request(domain, command, tasks, reading=reading).require()
    found = plan(domain, network)
    scene = load_scene(find_scene(mg_path, scene_path))
    _check_scene_has_objects(found, scene)
    model = load_urdf(scene.robot, package_dirs)
    sim = make_simulation(scene, model)
    execution = execute(sim, found.actions, motion_registry(), fail_at=fail_at, progress=progress,
                        reach=plan_reach)
    executed = [f"{a.name}({', '.join(a.args)})" for a in execution.actions if a.outcome == "ok"]
    reports = tuple(recognize_executed(domain, executed))
    files: dict = {}
    result = RunResult(domain, command, network, found, scene, execution, reports, files, model.notes)
    if out is not None:
        out = Path(out)
        log = dict(execution.log_json(), robot=str(scene.robot), scene=scene.source, rate=sim.settings.rate)
        atomic_write(out / "trajectory.json", json.dumps(log, indent=1))
        atomic_write(out / "trajectory.png", plot_png(execution))
        files.update(trajectory=str(out / "trajectory.json"), plot=str(out / "trajectory.png"),
                     replay=str(write_replay(run_replay(domain, scene, model, execution, package_dirs),
                                             out / "replay.html")),
                     summary=str(out / "summary.json"))
        atomic_write(out / "summary.json", json.dumps(result.summary(), indent=2, ensure_ascii=False))
    return result


def run_replay(domain: Domain, scene: Scene, model, execution: Execution,
               package_dirs: Sequence[str | Path] = ()) -> Replay:
    """The 3D replay of a run: the arm and its gripper, the scene's objects moving with the hand while held,
    and the executed actions as the timeline."""
    objects = {name: ReplayObject(scene.objects[name].geometry, poses)
               for name, poses in execution.object_poses().items() if name in scene.objects}
    timeline = [(a.start, a.end, f"{a}" + ("" if a.outcome == "ok" else f" — {a.outcome}"))
                for a in execution.actions]
    return Replay(model, scene.robot, execution.times, execution.q, objects, timeline,
                  f"mgc run {Path(domain.source).name}", package_dirs)


def recognize_executed(domain: Domain, actions: Sequence[str]) -> list[Report]:
    """A recognizer report after each executed action, with its sentences in the controlled language."""
    recognizer = Recognizer(domain)
    state = recognizer.initial()
    reports = []
    for i, text in enumerate(actions):
        state = recognizer.observe(state, recognizer.parse(text, i))
        reports.append(recognizer.report(state, render=True))
    return reports


def plot_png(execution: Execution) -> bytes:
    """Joint angles and TCP position over time, the actions marked, collisions in red (PNG bytes)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 7), dpi=100)
    ax_q, ax_x = fig.subplots(2, 1, sharex=True)
    t = execution.times
    for k, name in enumerate(execution.dof_names):
        ax_q.plot(t, execution.q[:, k], label=name, linewidth=1)
    for k, axis in enumerate("xyz"):
        ax_x.plot(t, execution.tcp[:, k, 3], label=f"TCP {axis}", linewidth=1.2)
    for a in execution.actions:
        for ax in (ax_q, ax_x):
            ax.axvline(a.start, color="0.8", linewidth=0.8)
        ax_x.annotate(a.name, (a.start, 1.0), xycoords=("data", "axes fraction"), rotation=90, fontsize=7,
                      va="top", ha="right")
    for v in execution.violations:
        for ax in (ax_q, ax_x):
            ax.axvline(v.time, color="red", linewidth=1.2)
    ax_q.set_ylabel("joint (rad, m)")
    ax_x.set_ylabel("TCP position (m)")
    ax_x.set_xlabel("time (s)")
    ax_q.legend(fontsize=7, ncol=4, loc="upper right")
    ax_x.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()
