"""Where the parts lie in the robot's world: the assembly site and the loose rows (seed 001, Section VI.B).

`site_layout` places the layout `dsl.assembly.plan_layout` plans (from the whole connection graph) inside
the arm's assembly site — the `REACH` annulus about the base, below `SITE_Y_MAX` — moving the assembly
rigidly when it does not fit as planned; an assembly that fits nowhere is E805 (`E_REACH`). `loose_layout`
lays out the parts before the assembly, in rows beside the site.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from dsl.assembly import BAR, SCREW, ConnectionGraph, Kit, ObjectId, Pose, plan_layout
from dsl.core import MgError, Span, error

from kinematics.assembly.coordinates import part_name, part_transform
from kinematics.assembly.reach import E_REACH

ASSEMBLY_ORIGIN = Pose(0.45, -0.17, 0.0)
"""Where the first bar of the assembly goes when the whole assembly then lies in the site (`site_layout`);
the loose parts lie in rows at y ≥ 0.12 m."""

REACH = (0.43, 0.66)
"""Distances (m) from the arm's base axis between which the site's grasps lie. Top-down grasps at table height
are reachable within the joint limits from 0.40 to 0.70 m (inverse kinematics over the table; closer in, the
elbow `arm_4_joint` would have to fold past its 1.97 rad limit, farther out the arm is stretched); the margins
leave room for the straight-line moves of Fig. 12 between them."""

SITE_Y_MAX = 0.06
"""The assembly site ends 6 cm before the row of loose screws (y = 0.12 m), so the hand never reaches for a
loose part over the assembly."""

LOOSE_BARS_PER_COLUMN = 4
"""Loose bars lie side by side, this many per column, the columns one bar length (plus a gap) apart."""

SCREWS_PER_ROW = 4
"""Loose screws stand in rows of this many, 4.5 cm apart: the first row from (0.52, 0.12) ends at x = 0.655 m,
inside the arm's reach (`REACH`); the next rows lie beyond the loose bars, from (0.31, 0.40) outward."""


def loose_layout(graph: ConnectionGraph, kit: Kit) -> dict[ObjectId, np.ndarray]:
    """Where the parts lie before the assembly, well inside the arm's reach: bars along x, side by side at
    6 cm spacing from (0.40, 0.16); screws standing head up in rows of `SCREWS_PER_ROW`, 4.5 cm apart, the
    first from (0.52, 0.12), the others beyond the bars from (0.31, 0.40)."""
    out = {}
    x, row, widest = 0.40, 0, 0.0
    for o, kind in graph.objects:
        if o.type == BAR:
            length = kit.bar(kind).length
            if row == LOOSE_BARS_PER_COLUMN:
                x, row, widest = x + widest + 0.04, 0, 0.0
            widest = max(widest, length)
            out[o] = part_transform(Pose(x, 0.16 + 0.06 * row, 0.0, 0.0))
            row += 1
    for i, o in enumerate(sorted(o for o, _ in graph.objects if o.type == SCREW)):
        row, col = divmod(i, SCREWS_PER_ROW)
        x, y = (0.52 + 0.045 * col, 0.12) if row == 0 else (0.31 + 0.045 * col, 0.40 + 0.045 * (row - 1))
        out[o] = part_transform(Pose(x, y, 0.0, kit.screw.shaft_length))
    return out


SITE_STEP = 0.005
"""Grid step (m) of the translations `site_layout` tries; 161 × 161 translations per rotation, vectorized."""

SITE_SHIFT = 0.4
"""Largest translation (m, each axis) `site_layout` tries from `ASSEMBLY_ORIGIN`."""

SITE_TURNS = tuple(sorted(range(-180, 181, 15), key=lambda d: (abs(d), d)))
"""Rotations (degrees) of the whole assembly about its first bar that `site_layout` tries, smallest first."""


def _site_points(layout: Mapping[ObjectId, Pose], graph: ConnectionGraph, kit: Kit):
    """Grasp points (a part's frame: they must be within `REACH`) and outline points (bar ends and screws:
    they must stay on the site's side of `SITE_Y_MAX`), with the part each belongs to."""
    kinds = graph.kinds
    grasp, outline = [], []
    for o, p in sorted(layout.items()):
        grasp.append((o, (p.x, p.y)))
        if o.type == BAR:
            half = kit.bar(kinds[o]).length / 2
            outline.extend((o, p.apply(u)) for u in (-half, half))
        else:
            outline.append((o, (p.x, p.y)))
    return grasp, outline


def _site_violation(pts: np.ndarray, kind: np.ndarray) -> np.ndarray:
    """(…, n) violation (m) of each point: grasp points outside the `REACH` annulus, any point past
    `SITE_Y_MAX`."""
    r = np.hypot(pts[..., 0], pts[..., 1])
    reach = np.where(kind, np.maximum(REACH[0] - r, 0.0) + np.maximum(r - REACH[1], 0.0), 0.0)
    return reach + np.maximum(pts[..., 1] - SITE_Y_MAX, 0.0)


def site_layout(graph: ConnectionGraph, kit: Kit, span=None) -> dict[ObjectId, Pose]:
    """Every part's planned pose (`dsl.assembly.plan_layout`) placed inside the arm's assembly site.

    The layout is planned with the first bar at `ASSEMBLY_ORIGIN`; when a grasp point then lies outside the
    `REACH` annulus or a part beyond `SITE_Y_MAX`, the whole assembly is moved rigidly — the smallest
    rotation of `SITE_TURNS`, then the smallest translation — to where everything fits. An assembly that fits
    nowhere is an `MgError` (E805) at `span` naming the parts that stay out of reach."""
    layout = plan_layout(graph, kit, ASSEMBLY_ORIGIN)
    grasp, outline = _site_points(layout, graph, kit)
    owners = [o for o, _ in grasp] + [o for o, _ in outline]
    pts = np.array([p for _, p in grasp] + [p for _, p in outline], dtype=float)
    kind = np.array([True] * len(grasp) + [False] * len(outline))
    centre = np.array([ASSEMBLY_ORIGIN.x, ASSEMBLY_ORIGIN.y])
    steps = np.arange(-SITE_SHIFT, SITE_SHIFT + 1e-9, SITE_STEP)
    dx, dy = np.meshgrid(steps, steps, indexing="ij")
    shifts = np.stack([dx.ravel(), dy.ravel()], axis=1)
    order = np.argsort(np.hypot(shifts[:, 0], shifts[:, 1]), kind="stable")
    shifts = shifts[order]
    for deg in SITE_TURNS:
        c, s_ = math.cos(math.radians(deg)), math.sin(math.radians(deg))
        turned = (pts - centre) @ np.array([[c, s_], [-s_, c]]) + centre
        bad = _site_violation(turned[None, :, :] + shifts[:, None, :], kind).max(axis=1)
        ok = np.flatnonzero(bad <= 0.0)
        if ok.size:
            shift = shifts[ok[0]]
            if deg == 0 and not shift.any():
                return layout
            turn = Pose(centre[0] + shift[0], centre[1] + shift[1], math.radians(deg))
            return {o: _moved(turn, centre, p) for o, p in layout.items()}
    worst = _site_violation(pts, kind)
    out = sorted({part_name(o) for o, v in zip(owners, worst) if v > 0.0})
    listed = [f"{part_name(o)} at ({p.x:.3f}, {p.y:.3f}) m, {math.hypot(p.x, p.y):.3f} m from the base"
              for o, p in sorted(layout.items()) if part_name(o) in out]
    where = "; ".join(listed[:4]) + (f" and {len(listed) - 4} more" if len(listed) > 4 else "")
    raise MgError(error(E_REACH, f"the assembly does not fit the arm's reach: no rigid placement keeps every "
                        f"grasp {REACH[0]:.2f}–{REACH[1]:.2f} m from the LWA3's base and every part below "
                        f"y = {SITE_Y_MAX:.2f} m (the loose parts' rows); out of reach as planned: {where}",
                        span or Span.unknown()))


def _moved(turn: Pose, centre: np.ndarray, p: Pose) -> Pose:
    """`p` rotated by ``turn.theta`` about `centre` and then moved so that `centre` goes to ``turn``'s
    position."""
    c, s = math.cos(turn.theta), math.sin(turn.theta)
    u, v = p.x - centre[0], p.y - centre[1]
    return Pose(turn.x + c * u - s * v, turn.y + s * u + c * v, math.remainder(p.theta + turn.theta, 2 * math.pi),
                p.z)
