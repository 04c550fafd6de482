"""Noise-free rendering of a scripted frame: a numpy z-buffer of flat-topped primitives.

Every part is drawn by its top face (seen from above, side walls are a pixel or less at 1 m): a bar is a
rectangle with round holes, a screw a round head with a coloured dot, the hand a palm ellipse and an arm
capsule running to the shoulder. For each primitive the rays of the pixels in its image bounding box are
intersected with the plane of its top face; the nearest hit wins. The result is depth (m along the camera
axis), linear colour (0–255) and the instance mask: 0 table, i+1 for object i, `HAND_ID` for the hand.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dsl.assembly import BAR, Kit, ObjectId

from vision.camera import CameraPose, Intrinsics
from vision.scene import FrameState

HAND_ID = 255
TABLE_COLOUR = (188, 196, 204)
SKIN_COLOUR = (222, 170, 138)
PALM = (0.05, 0.04)
ARM_RADIUS = 0.035
ARM_RISE = 0.05


@dataclass(frozen=True)
class Renderer:
    """Camera and per-pixel world rays, computed once per recording."""

    intrinsics: Intrinsics
    camera: CameraPose
    rays: np.ndarray  # (H, W, 3) float32, world frame, camera depth = ray parameter
    table_colour: tuple[float, float, float] = TABLE_COLOUR

    @staticmethod
    def make(intrinsics: Intrinsics, camera: CameraPose,
             table_colour: tuple[float, float, float] = TABLE_COLOUR) -> "Renderer":
        return Renderer(intrinsics, camera, camera.world_rays(intrinsics).astype(np.float32),
                        tuple(float(c) for c in table_colour))

    def _box(self, x: float, y: float, z: float, radius: float):
        c = self.camera.project(self.intrinsics, np.array([[x, y, z]]))[0]
        r = self.intrinsics.fx * radius / c[2] + 3
        u0, u1 = int(max(0, math.floor(c[0] - r))), int(min(self.intrinsics.width, math.ceil(c[0] + r) + 1))
        v0, v1 = int(max(0, math.floor(c[1] - r))), int(min(self.intrinsics.height, math.ceil(c[1] + r) + 1))
        if u0 >= u1 or v0 >= v1:
            return None
        return v0, v1, u0, u1

    def _hits(self, box, z: float):
        v0, v1, u0, u1 = box
        r = self.rays[v0:v1, u0:u1]
        t = (z - self.camera.height) / r[..., 2]
        return t, self.camera.position[0] + t * r[..., 0], self.camera.position[1] + t * r[..., 1]

    def render(self, frame: FrameState, objects: tuple[tuple[ObjectId, str], ...], kit: Kit,
               shoulder: tuple[float, float]):
        h, w = self.intrinsics.height, self.intrinsics.width
        depth = (-self.camera.height / self.rays[..., 2]).astype(np.float32)
        rgb = np.empty((h, w, 3), np.float32)
        rgb[:] = self.table_colour
        ids = np.zeros((h, w), np.uint8)

        def draw(box, z, inside_fn, colour_fn, ident):
            if box is None:
                return
            t, x, y = self._hits(box, z)
            inside = inside_fn(x, y)
            v0, v1, u0, u1 = box
            zb = depth[v0:v1, u0:u1]
            m = inside & (t < zb)
            if not m.any():
                return
            zb[m] = t[m]
            rgb[v0:v1, u0:u1][m] = colour_fn(x, y)[m] if callable(colour_fn) else colour_fn
            ids[v0:v1, u0:u1][m] = ident

        for i, ((obj, kind), pose) in enumerate(zip(objects, frame.poses)):
            if obj.type == BAR:
                bar = kit.bar(kind)
                z = pose.z + bar.thickness
                c, s = math.cos(pose.theta), math.sin(pose.theta)
                holes = bar.holes
                r2 = (bar.hole_diameter / 2) ** 2

                def inside(x, y, pose=pose, c=c, s=s, bar=bar, holes=holes, r2=r2):
                    u = (x - pose.x) * c + (y - pose.y) * s
                    v = -(x - pose.x) * s + (y - pose.y) * c
                    m = (np.abs(u) <= bar.length / 2) & (np.abs(v) <= bar.width / 2)
                    for off in holes:
                        m &= (u - off) ** 2 + v ** 2 > r2
                    return m

                draw(self._box(pose.x, pose.y, z, math.hypot(bar.length, bar.width) / 2), z, inside,
                     bar.colour, i + 1)
            else:
                sc = kit.screw
                z = pose.z + sc.head_height
                rh2, rd2 = (sc.head_diameter / 2) ** 2, (sc.dot_diameter / 2) ** 2

                def inside(x, y, pose=pose, rh2=rh2):
                    return (x - pose.x) ** 2 + (y - pose.y) ** 2 <= rh2

                def colour(x, y, pose=pose, rd2=rd2, sc=sc):
                    dot = ((x - pose.x) ** 2 + (y - pose.y) ** 2 <= rd2)[..., None]
                    return np.where(dot, np.array(sc.dot_colour, np.float32), np.array(sc.colour, np.float32))

                draw(self._box(pose.x, pose.y, z, sc.head_diameter / 2), z, inside, colour, i + 1)
        if frame.hand is not None:
            hand = frame.hand
            a, b = PALM
            heading = math.atan2(hand.y - shoulder[1], hand.x - shoulder[0])
            c, s = math.cos(heading), math.sin(heading)

            def palm(x, y):
                u = (x - hand.x) * c + (y - hand.y) * s
                v = -(x - hand.x) * s + (y - hand.y) * c
                return (u / a) ** 2 + (v / b) ** 2 <= 1.0

            draw(self._box(hand.x, hand.y, hand.height, a), hand.height, palm, SKIN_COLOUR, HAND_ID)
            arm_z = hand.height + ARM_RISE
            p0 = np.array([hand.x - c * a * 0.6, hand.y - s * a * 0.6])
            p1 = np.array(shoulder)
            seg = p1 - p0
            length2 = float(seg @ seg)

            def arm(x, y):
                t = np.clip(((x - p0[0]) * seg[0] + (y - p0[1]) * seg[1]) / length2, 0.0, 1.0)
                return (x - p0[0] - t * seg[0]) ** 2 + (y - p0[1] - t * seg[1]) ** 2 <= ARM_RADIUS ** 2

            mid = (p0 + p1) / 2
            draw(self._box(mid[0], mid[1], arm_z, math.sqrt(length2) / 2 + ARM_RADIUS), arm_z, arm,
                 SKIN_COLOUR, HAND_ID)
        return depth, rgb, ids
