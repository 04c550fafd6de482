"""The teleoperation console's 3D view: `mgc.scene3d.Scene3D` (the one 3D scene of the project, shared with
the replays of `mgc run --out`) filled from a `kinematics.Simulation` — the arm from its URDF, the task objects
in their colours with their names, the named locations, a floor grid — and `SceneView.show(q, objects)` to
move them live.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from kinematics import Simulation
from mgc.scene3d import Scene3D

OBJECT_COLOURS = ((204, 115, 51), (64, 128, 204), (77, 166, 89), (191, 77, 140), (217, 179, 51), (115, 115, 115))
"""Colours of the task objects, in scene order (a name that says "red" or "blue" gets its own colour)."""

_NAMED = {"red": (217, 51, 51), "blue": (51, 89, 217), "green": (51, 166, 77), "wood": (179, 128, 77),
          "block": (179, 128, 77)}

LOCATION_MARK = (0.08, 0.08, 0.002)
"""A named location is drawn as a thin grey square (m) on its surface."""


def _colour(name: str, i: int) -> tuple[int, int, int]:
    return next((c for word, c in _NAMED.items() if word in name.lower()), OBJECT_COLOURS[i % len(OBJECT_COLOURS)])


class SceneView:
    """The simulated scene drawn in a viser server (see the module docstring); `scene` is its `Scene3D`."""

    def __init__(self, server, sim: Simulation):
        self.scene = Scene3D(server, sim.model, sim.scene.robot)
        server.scene.add_grid("/floor", width=2.0, height=2.0, cell_size=0.1, position=(0.0, 0.0, -0.001))
        for i, (name, obj) in enumerate(sim.scene.objects.items()):
            self.scene.add_object(name, obj.geometry, np.asarray(obj.pose), _colour(name, i))
            server.scene.add_label(f"/objects/{name}/label", name, position=(0.0, 0.0, obj.half_height + 0.03))
        for name, xyz in sim.scene.locations.items():
            server.scene.add_box(f"/locations/{name}", dimensions=LOCATION_MARK, color=(153, 153, 153),
                                 position=tuple(float(v) for v in np.asarray(xyz)[:3]))
            server.scene.add_label(f"/locations/{name}/label", name, position=(0.0, 0.0, 0.01))

    def show(self, q: np.ndarray, objects: Mapping[str, np.ndarray]) -> None:
        """Put the arm at joint values `q` (the model's order) and every object at its 4×4 pose."""
        self.scene.set_configuration(q)
        for name, pose in objects.items():
            if name in self.scene.objects:
                self.scene.set_object_pose(name, pose)
