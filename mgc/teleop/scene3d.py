"""The arm and its scene in viser's 3D view: the robot from its URDF (yourdfpy, `viser.extras.ViserUrdf`), the
task objects, the named locations, a floor grid; `SceneView.show(q, objects)` moves them.

A small interface on purpose — built from a `kinematics.Simulation`, shown from joint values and object poses —
so that the 3D replay of `mgc run --out` and this console can share one scene module later.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from kinematics import Simulation

OBJECT_COLOURS = ((0.80, 0.45, 0.20), (0.25, 0.50, 0.80), (0.30, 0.65, 0.35), (0.75, 0.30, 0.55),
                  (0.85, 0.70, 0.20), (0.45, 0.45, 0.45))
"""Colours of the task objects, in scene order (a name that says "red" or "blue" gets its own colour)."""

_NAMED = {"red": (0.85, 0.20, 0.20), "blue": (0.20, 0.35, 0.85), "green": (0.20, 0.65, 0.30),
          "wood": (0.70, 0.50, 0.30), "block": (0.70, 0.50, 0.30)}


def _colour(name: str, i: int) -> tuple[float, float, float]:
    return next((c for word, c in _NAMED.items() if word in name.lower()), OBJECT_COLOURS[i % len(OBJECT_COLOURS)])


class SceneView:
    """The simulated scene drawn in a viser server (see the module docstring)."""

    def __init__(self, server, sim: Simulation):
        from pathlib import Path

        import trimesh
        from viser.extras import ViserUrdf

        self.server = server
        self.sim = sim
        # the shipped arm describes its links by their collision shapes (no visual meshes): those are drawn
        self.robot = ViserUrdf(server, Path(sim.scene.robot), root_node_name="/robot", load_meshes=False,
                               load_collision_meshes=True, collision_mesh_color_override=(0.62, 0.66, 0.72))
        names = self.robot.get_actuated_joint_names()
        self._index = np.array([sim.model.dof_names.index(n) for n in names], dtype=int)
        server.scene.add_grid("/floor", width=2.0, height=2.0, cell_size=0.1, position=(0.0, 0.0, -0.001))
        self._objects = {}
        for i, (name, obj) in enumerate(sim.scene.objects.items()):
            g = obj.geometry
            colour = _colour(name, i)
            if g.kind == "box":
                handle = server.scene.add_box(f"/objects/{name}", dimensions=tuple(g.size), color=colour)
            elif g.kind == "sphere":
                handle = server.scene.add_icosphere(f"/objects/{name}", radius=float(g.size[0]), color=colour)
            else:
                mesh = (trimesh.creation.cylinder(radius=float(g.size[0]), height=float(g.size[1]))
                        if g.kind == "cylinder" else trimesh.Trimesh(g.vertices, g.faces))
                mesh.visual.face_colors = [int(255 * c) for c in colour] + [255]
                handle = server.scene.add_mesh_trimesh(f"/objects/{name}", mesh)
            self._objects[name] = (handle, np.asarray(g.origin))
            server.scene.add_label(f"/objects/{name}/label", name, position=(0.0, 0.0, obj.half_height + 0.03))
        for name, xyz in sim.scene.locations.items():
            server.scene.add_box(f"/locations/{name}", dimensions=(0.08, 0.08, 0.002), color=(0.6, 0.6, 0.6),
                                 position=tuple(float(v) for v in np.asarray(xyz)[:3]))
            server.scene.add_label(f"/locations/{name}/label", name, position=(0.0, 0.0, 0.01))

    def show(self, q: np.ndarray, objects: Mapping[str, np.ndarray]) -> None:
        """Put the arm at joint values `q` (the model's order) and every object at its 4×4 pose."""
        from viser.transforms import SO3

        self.robot.update_cfg(np.asarray(q, dtype=float)[self._index])
        for name, pose in objects.items():
            entry = self._objects.get(name)
            if entry is None:
                continue
            handle, origin = entry
            placed = np.asarray(pose) @ origin
            handle.position = tuple(float(v) for v in placed[:3, 3])
            handle.wxyz = tuple(float(v) for v in SO3.from_matrix(placed[:3, :3]).wxyz)
