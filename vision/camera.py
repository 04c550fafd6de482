"""The Kinect-like camera: intrinsics, a pose above the table, and per-pixel rays.

World (table) frame: origin on the table, Z up. The camera hangs `height` metres above the origin looking
down, tilted by `tilt` radians about its x axis; image x runs along world +X.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

WIDTH, HEIGHT = 640, 480
KINECT_FX = KINECT_FY = 525.0
KINECT_CX, KINECT_CY = 319.5, 239.5


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics in pixels (the Kinect's by default) and the image size."""

    fx: float = KINECT_FX
    fy: float = KINECT_FY
    cx: float = KINECT_CX
    cy: float = KINECT_CY
    width: int = WIDTH
    height: int = HEIGHT

    def to_json(self) -> dict:
        return {"fx": self.fx, "fy": self.fy, "cx": self.cx, "cy": self.cy,
                "width": self.width, "height": self.height}

    def camera_rays(self) -> np.ndarray:
        """Per-pixel ray directions in the camera frame with unit z: array (H, W, 3) float64."""
        u = (np.arange(self.width) - self.cx) / self.fx
        v = (np.arange(self.height) - self.cy) / self.fy
        rays = np.empty((self.height, self.width, 3))
        rays[..., 0] = u[None, :]
        rays[..., 1] = v[:, None]
        rays[..., 2] = 1.0
        return rays


@dataclass(frozen=True)
class CameraPose:
    """Where the camera hangs: `height` above the table origin, tilted `tilt` radians about its x axis."""

    height: float = 1.0
    tilt: float = math.radians(3.0)

    @property
    def rotation(self) -> np.ndarray:
        """R_wc: camera axes in world coordinates (looking down, image y along world −Y)."""
        down = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
        c, s = math.cos(self.tilt), math.sin(self.tilt)
        tilt = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
        return down @ tilt

    @property
    def position(self) -> np.ndarray:
        return np.array([0.0, 0.0, self.height])

    def world_rays(self, intrinsics: Intrinsics) -> np.ndarray:
        """Per-pixel ray directions in the world frame, scaled so that camera depth is the ray parameter."""
        return intrinsics.camera_rays() @ self.rotation.T

    def project(self, intrinsics: Intrinsics, points: np.ndarray) -> np.ndarray:
        """World points (N, 3) → pixel coordinates (N, 2) and depth (N,) as columns of an (N, 3) array."""
        cam = (points - self.position) @ self.rotation
        z = cam[:, 2]
        return np.stack([intrinsics.fx * cam[:, 0] / z + intrinsics.cx,
                         intrinsics.fy * cam[:, 1] / z + intrinsics.cy, z], axis=1)

    def visible_table(self, intrinsics: Intrinsics, margin_px: float = 0.0) -> tuple[float, float, float, float]:
        """(xmin, xmax, ymin, ymax) of the table rectangle seen by every image corner ray."""
        rays = self.world_rays(intrinsics)
        corners = [(margin_px, margin_px), (intrinsics.width - 1 - margin_px, margin_px),
                   (margin_px, intrinsics.height - 1 - margin_px),
                   (intrinsics.width - 1 - margin_px, intrinsics.height - 1 - margin_px)]
        pts = []
        for u, v in corners:
            r = rays[int(v), int(u)]
            t = -self.height / r[2]
            pts.append((t * r[0], t * r[1]))
        xs = sorted(p[0] for p in pts)
        ys = sorted(p[1] for p in pts)
        return xs[1], xs[2], ys[1], ys[2]
