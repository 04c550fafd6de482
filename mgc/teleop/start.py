"""Opening a session on a `.mg` file: the domain, its scene, the simulated arm and the deliberator.

The scene is found as `mgc run` finds it (``--scene``, else ``scenes/<name>.json`` next to the file, else the
shipped one); primitive actions are bound to the arm's motion routines by `mgc.run.motion_registry`.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable

import dsl
from kinematics import load_scene, load_urdf, make_simulation

from mgc.run import find_scene, motion_registry
from mgc.teleop.engine import Session
from mgc.teleop.vocabulary import MAX_COMMAND_LENGTH
from mgc.teleop.world import World
from mgc.teleop.worker import DELIBERATION_TIME, InlineDeliberator, ProcessDeliberator


def open_session(mg_path: str | Path, scene_path: str | Path | None = None, *,
                 on_event: Callable[[dict], None] = lambda event: None, worker: bool = True,
                 time_limit: float = DELIBERATION_TIME, max_command_length: int = MAX_COMMAND_LENGTH) -> Session:
    """A fresh session on `mg_path` (MgError for a bad file or scene). With `worker`, commands are decided in a
    worker process within `time_limit` seconds each; without, inline (the planner's node limits only)."""
    domain = dsl.load(mg_path)
    scene = load_scene(find_scene(mg_path, scene_path))
    world = World(make_simulation(scene, load_urdf(scene.robot)), motion_registry())
    deliberator = ProcessDeliberator(str(mg_path), time_limit) if worker else InlineDeliberator(domain)
    return Session(domain, world, on_event, deliberator=deliberator, max_command_length=max_command_length)
