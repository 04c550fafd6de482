"""The 3D scene of the arm, its gripper, the parts and the table in viser — built once, then driven frame by
frame (a replay records it; the teleoperation console drives it live).

    server = viser.ViserServer(host="127.0.0.1", port=8080)
    scene = Scene3D(server, model, urdf_path)                # every link, from the URDF (yourdfpy)
    scene.add_object("block1", geometry, pose)                # a task object or a kit part
    scene.set_configuration(q)                                # link poses = kinematics.fk(model, q)
    scene.set_object_pose("block1", pose)
    scene.set_caption("GO_TO(block1)")

Scene-tree names are stable, so another program (or a test) can find a link: ``/robot/<link>`` is a frame
at the link's world pose, with the link's geometry below it (its URDF ``<visual>`` elements read with
yourdfpy — meshes resolved through the same package folders as `kinematics.load_urdf` — or, for a link
without visuals, its collision geometry); ``/objects/<name>`` are the objects. Poses are world poses (z up,
metres), set from `kinematics.fk`, so what the viewer shows is the project's own forward kinematics.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence

import numpy as np
from scipy.spatial.transform import Rotation

from kinematics import Geometry, Model, expand_xacro, fk, resolve_filename

ROBOT_COLOUR = (170, 178, 190)
"""Links without a URDF material: aluminium grey."""

TABLE_COLOUR = (200, 170, 130)
"""The table (a link named ``table``): light wood."""

OBJECT_COLOUR = (70, 110, 190)
"""Objects without a colour of their own."""


def wxyz_position(pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A 4×4 pose as viser's (w, x, y, z) quaternion and position."""
    x, y, z, w = Rotation.from_matrix(np.asarray(pose)[:3, :3]).as_quat()
    return np.array([w, x, y, z]), np.asarray(pose)[:3, 3].copy()


def _visuals(urdf_path: Path, package_dirs: Sequence[str | os.PathLike]) -> dict[str, list]:
    """Each link's <visual> elements as (Geometry, RGB colour or None), read with yourdfpy; meshes loaded
    with trimesh from the file `kinematics.urdf.resolve_filename` finds (a mesh that is not found is left
    out — the link then shows its collision geometry)."""
    import io

    import trimesh
    import yourdfpy


    data = expand_xacro(urdf_path, package_dirs) if urdf_path.name.endswith(".xacro") else urdf_path.read_bytes()
    robot = yourdfpy.URDF.load(io.BytesIO(data), build_scene_graph=False, load_meshes=False,
                               build_collision_scene_graph=False, load_collision_meshes=False).robot
    out: dict[str, list] = {}
    for link in robot.links:
        for visual in link.visuals:
            geom = visual.geometry
            origin = np.eye(4) if visual.origin is None else np.asarray(visual.origin, dtype=float)
            colour = None
            if visual.material is not None and visual.material.color is not None:
                colour = tuple(int(255 * c) for c in visual.material.color.rgba[:3])
            if geom is None:
                continue
            if geom.box is not None:
                g = Geometry("box", origin, tuple(float(v) for v in geom.box.size))
            elif geom.cylinder is not None:
                g = Geometry("cylinder", origin, (float(geom.cylinder.radius), float(geom.cylinder.length)))
            elif geom.sphere is not None:
                g = Geometry("sphere", origin, (float(geom.sphere.radius),))
            elif geom.mesh is not None:
                path = resolve_filename(geom.mesh.filename, urdf_path, package_dirs)
                if path is None:
                    continue
                mesh = trimesh.load(str(path), force="mesh")
                scale = np.ones(3) if geom.mesh.scale is None else np.broadcast_to(
                    np.asarray(geom.mesh.scale, dtype=float), (3,))
                g = Geometry("mesh", origin, tuple(float(s) for s in scale),
                             np.asarray(mesh.vertices, dtype=float) * scale, np.asarray(mesh.faces), str(path))
            else:
                continue
            out.setdefault(link.name, []).append((g, colour))
    return out


class Scene3D:
    """A robot (every link from its URDF), objects and a caption in a viser scene, posed from `fk`."""

    def __init__(self, server, model: Model, urdf_path: str | os.PathLike | None = None, *,
                 package_dirs: Sequence[str | os.PathLike] = ()):
        self.server, self.model = server, model
        self.scene = server.scene
        self.scene.set_up_direction("+z")
        visuals = _visuals(Path(urdf_path), package_dirs) if urdf_path is not None else {}
        self.links = []
        for i, link in enumerate(model.links):
            parts = visuals.get(link) or [(g, None) for g in model.geometries[i]]
            handle = self.scene.add_frame(f"/robot/{link}", show_axes=False)
            default = TABLE_COLOUR if link == "table" else ROBOT_COLOUR
            for k, (geom, colour) in enumerate(parts):
                self._add_geometry(f"/robot/{link}/g{k}", geom, colour or default)
            self.links.append(handle)
        self.objects: dict[str, object] = {}
        self.caption = self.scene.add_label("/caption", "", position=(0.3, 0.0, 0.75))

    def _add_geometry(self, name: str, geom: Geometry, colour) -> None:
        wxyz, position = wxyz_position(geom.origin)
        if geom.kind == "box":
            self.scene.add_box(name, color=colour, dimensions=tuple(geom.size), wxyz=wxyz, position=position)
        elif geom.kind == "cylinder":
            self.scene.add_cylinder(name, radius=geom.size[0], height=geom.size[1], color=colour, wxyz=wxyz,
                                    position=position)
        elif geom.kind == "sphere":
            self.scene.add_icosphere(name, radius=geom.size[0], color=colour, wxyz=wxyz, position=position)
        elif geom.kind == "mesh" and geom.vertices is not None:
            self.scene.add_mesh_simple(name, np.asarray(geom.vertices, dtype=np.float32),
                                       np.asarray(geom.faces, dtype=np.uint32), color=colour, wxyz=wxyz,
                                       position=position)

    def add_object(self, name: str, geometry: Geometry, pose: np.ndarray, colour=OBJECT_COLOUR) -> None:
        """A task object (box, cylinder, sphere or mesh in its frame) at a 4×4 world pose."""
        wxyz, position = wxyz_position(pose)
        self.objects[name] = self.scene.add_frame(f"/objects/{name}", show_axes=False, wxyz=wxyz, position=position)
        self._add_geometry(f"/objects/{name}/shape", geometry, colour)

    def set_link_poses(self, poses: np.ndarray) -> None:
        """Place every link from (links, 4, 4) world poses (one configuration of `fk`)."""
        for handle, pose in zip(self.links, poses):
            handle.wxyz, handle.position = wxyz_position(pose)

    def set_configuration(self, q: np.ndarray) -> None:
        """Place every link at its `kinematics.fk` pose for configuration q."""
        self.set_link_poses(fk(self.model, np.asarray(q, dtype=float)))

    def set_object_pose(self, name: str, pose: np.ndarray) -> None:
        handle = self.objects[name]
        handle.wxyz, handle.position = wxyz_position(pose)

    def set_caption(self, text: str) -> None:
        """The caption above the scene (the action or parse token under way)."""
        self.caption.text = text
