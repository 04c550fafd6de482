"""Debug images of the pipeline (`mgc vision REC.npz --debug DIR`), so a person can see what went wrong.

For the first frame, the last frame and every frame where a symbol was emitted, five PNGs are written:
``frame_NNNNNN_evidence.png`` (what the segmentation weighed: red the colour's distance from the table model,
green the height above the table, each at full brightness from the object threshold on; blue where a colour
channel is saturated and so censored in the table model), ``…_segmentation.png`` (object pixels green,
hand/arm red), ``…_clusters.png`` (one colour per cluster, set-aside clusters grey; in white the pixels
showing the table between packed parts that parted a cluster into pieces fitted apart, where its bars were
fitted anew), ``…_screws.png`` (each object pixel's screw share in grey, and every peak of the head-sized sum
from `DEBUG_SCREW_SCORE` up with its score and, once the colour is registered, its head's rise above the ring
around it: green a screw, orange one the depth refused, red one too faint or without a pure screw pixel — why
one was not found), ``…_lines.png`` (fitted bar lines with their holes, numbered by track) and
``…_connections.png`` (screws, and a line from each screw to every hole it is in).
"""
from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np

from dsl.assembly import Kit
from dsl.core import atomic_write

from vision.pipeline import FrameView
from vision.screws import screw_candidates, screw_shares
from vision.segment import SATURATED
from vision.structure import hole_positions

SCALE = 2
"""Debug images are drawn at twice the camera resolution so that 8-pixel bars stay legible."""
EVIDENCE_FULL = 6.0
"""Evidence (in the table model's spreads) drawn at full brightness: the pipeline's default object threshold."""
DEBUG_SCREW_SCORE = 0.2
"""Screw candidates scoring at least this (a fraction of a head's area) are drawn with their score."""
VERDICT_COLOURS = {"screw": (0, 220, 0), "trough": (255, 150, 0), "flat": (255, 150, 0)}
"""Colours of the screw candidates by verdict (`vision.screws.Candidate`): green a screw, orange one the depth
refused (its rise is drawn beside its score), red the rest (too faint, no pure screw pixel)."""


def _write(path: Path, image_rgb: np.ndarray) -> None:
    ok, data = cv2.imencode(".png", np.ascontiguousarray(image_rgb[..., ::-1]))
    if not ok:
        raise OSError(f"cannot encode {path.name}")
    atomic_write(path, data.tobytes())


class DebugWriter:
    """Receives every frame's view; writes the PNGs of the frames worth looking at into `folder`."""

    def __init__(self, folder: str | os.PathLike, kit: Kit, intrinsics: dict):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.kit = kit
        self.k = tuple(float(intrinsics[n]) for n in ("fx", "fy", "cx", "cy"))
        self.last: tuple[FrameView, np.ndarray] | None = None
        self.written: list[str] = []

    def frame(self, view: FrameView, rgb: np.ndarray) -> None:
        if view.index == 0 or view.new:
            self.draw(view, rgb)
        self.last = (view, rgb)

    def finish(self) -> None:
        if self.last is not None and self.last[0].index != 0 and not self.last[0].new:
            self.draw(*self.last)

    def _px(self, view: FrameView, xy, height: float = 0.006) -> tuple[int, int]:
        uv = view.frame.to_pixel(np.array([xy], float), height, *self.k)[0]
        return int(round(uv[0] * SCALE)), int(round(uv[1] * SCALE))

    def draw(self, view: FrameView, rgb: np.ndarray) -> None:
        base = cv2.resize(rgb, None, fx=SCALE, fy=SCALE, interpolation=cv2.INTER_NEAREST)
        seg = view.segmentation
        stem = f"frame_{view.index:06d}"

        self._evidence(seg, rgb, stem)
        img = base.copy()
        obj = cv2.resize(seg.objects.astype(np.uint8), None, fx=SCALE, fy=SCALE,
                         interpolation=cv2.INTER_NEAREST).astype(bool)
        occ = cv2.resize(seg.occluder.astype(np.uint8), None, fx=SCALE, fy=SCALE,
                         interpolation=cv2.INTER_NEAREST).astype(bool)
        img[obj] = (0.4 * img[obj] + 0.6 * np.array([0, 220, 0])).astype(np.uint8)
        img[occ] = (0.4 * img[occ] + 0.6 * np.array([230, 0, 0])).astype(np.uint8)
        _write(self.folder / f"{stem}_segmentation.png", img)

        rng = np.random.default_rng(1)
        palette = rng.integers(60, 255, size=(int(seg.labels.max()) + 1, 3)).astype(np.uint8)
        palette[0] = 0
        for c in seg.clusters:
            if c.occluded:
                palette[c.label] = 90
        lab = palette[seg.labels]
        for rows, cols in view.gaps:                 # the table seen between parts, which parted a cluster
            lab[rows, cols] = 255
        _write(self.folder / f"{stem}_clusters.png",
               cv2.resize(lab, None, fx=SCALE, fy=SCALE, interpolation=cv2.INTER_NEAREST))

        self._screws(view, rgb, stem)

        img = base.copy()
        for tid, bar in view.bars:
            c, u = np.array(bar.centre), np.array(bar.direction)
            half = self.kit.bar(bar.kind).length / 2
            cv2.line(img, self._px(view, c - half * u), self._px(view, c + half * u), (0, 90, 255), 1,
                     cv2.LINE_AA)
            for r, p in enumerate(hole_positions(bar, self.kit)):
                cv2.circle(img, self._px(view, p), 3, (255, 255, 0), 1)
                cv2.putText(img, str(r), self._px(view, p + 0.008 * np.array([-u[1], u[0]])),
                            cv2.FONT_HERSHEY_PLAIN, 0.7, (255, 255, 0), 1)
            cv2.putText(img, f"0.{tid}", self._px(view, c), cv2.FONT_HERSHEY_PLAIN, 0.9, (0, 0, 160), 1)
        _write(self.folder / f"{stem}_lines.png", img)

        img = base.copy()
        screws = dict(view.screws)
        bars = dict(view.bars)
        for tid, p in view.screws:
            cv2.circle(img, self._px(view, p, 0.01), 7, (255, 0, 255), 1)
            cv2.putText(img, f"1.{tid}", self._px(view, np.array(p) + 0.01), cv2.FONT_HERSHEY_PLAIN, 0.9,
                        (120, 0, 120), 1)
        for s, b, r in sorted(view.connections):
            if s in screws and b in bars:
                hole = hole_positions(bars[b], self.kit)[r]
                cv2.line(img, self._px(view, screws[s], 0.01), self._px(view, hole), (0, 200, 0), 2)
        for k, sym in enumerate(view.new):
            cv2.putText(img, sym.replace("→", "->"), (8, 20 + 18 * k), cv2.FONT_HERSHEY_PLAIN, 1.2, (0, 0, 0), 2)
        _write(self.folder / f"{stem}_connections.png", img)
        self.written += [f"{stem}_{n}.png" for n in ("evidence", "segmentation", "clusters", "screws", "lines", "connections")]

    def _evidence(self, seg, rgb: np.ndarray, stem: str) -> None:
        """The colour and height evidence against the table model, and the saturated (censored) pixels."""
        img = np.zeros(rgb.shape, np.uint8)
        if seg.colour_d2 is not None:
            img[..., 0] = np.clip(np.sqrt(np.maximum(seg.colour_d2, 0)) * (255 / EVIDENCE_FULL), 0, 255)
        if seg.height_z is not None:
            img[..., 1] = np.clip(seg.height_z * (255 / EVIDENCE_FULL), 0, 255)
        img[..., 2] = np.where((rgb >= SATURATED).any(axis=2), 255, 0)
        _write(self.folder / f"{stem}_evidence.png",
               cv2.resize(img, None, fx=SCALE, fy=SCALE, interpolation=cv2.INTER_NEAREST))

    def _screws(self, view: FrameView, rgb: np.ndarray, stem: str) -> None:
        """The screw shares of the clusters in view and the candidates of the head-sized sum, as the pipeline
        computes them (the head's radius at the table's distance, the table's colour at the cluster)."""
        seg = view.segmentation
        h, w = seg.labels.shape
        fx = self.k[0]
        radius = fx * self.kit.screw.head_diameter / 2 / view.frame.plane.offset
        share = np.zeros((h, w), np.float32)
        candidates = []
        for c in seg.clusters:
            if c.occluded:
                continue
            x, y, cw, ch = c.bbox
            ground = seg.stats.colour((x + cw / 2) / w - 0.5, (y + ch / 2) / h - 0.5)
            part = screw_shares(rgb, (x, y, x + cw, y + ch), self.kit, seg.objects, ground, radius)
            share[y:y + ch, x:x + cw] = np.maximum(share[y:y + ch, x:x + cw], part)
            candidates += screw_candidates(rgb, c.bbox, self.kit, radius, objects=seg.objects, table=ground,
                                           relief=view.relief, floor=DEBUG_SCREW_SCORE)
        grey = np.repeat((np.clip(share, 0, 1) * 255).astype(np.uint8)[..., None], 3, axis=2)
        img = cv2.resize(grey, None, fx=SCALE, fy=SCALE, interpolation=cv2.INTER_NEAREST)
        for cand in candidates:
            colour = VERDICT_COLOURS.get(cand.verdict, (230, 0, 0))
            centre = (int(round(cand.u * SCALE)), int(round(cand.v * SCALE)))
            cv2.circle(img, centre, int(round(radius * SCALE)) + 2, colour, 1)
            label = f"{cand.score:.2f}" if cand.rise is None else f"{cand.score:.2f} {cand.rise * 1000:+.0f}mm"
            cv2.putText(img, label, (centre[0] + 8, centre[1] - 6), cv2.FONT_HERSHEY_PLAIN, 0.8, colour, 1)
        _write(self.folder / f"{stem}_screws.png", img)
