"""The robot's structure as frozen numpy arrays: Pinocchio's `Model` (the `Data` is whatever `fk` returns).

A `Model` is built once from a URDF (`kinematics.urdf.load_urdf`) and never changes. Links are stored in
topological order (a parent always comes before its children, the root is index 0), so forward kinematics
is one pass over the links with every configuration of a batch handled at once.

Every link except the root has exactly one joint (the joint whose child it is); per-link arrays describe that
joint. A joint reads the configuration vector through ``value = scale * q[q_index] + offset`` — the identity
for an actuated joint, the URDF ``<mimic>`` law for a mimic joint, and ``q_index = -1`` for a fixed one.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

FIXED, REVOLUTE, PRISMATIC = 0, 1, 2
"""Joint kinds in `Model.joint_kind`; continuous joints are revolute without limits."""

GEOMETRY_KINDS = ("box", "cylinder", "sphere", "mesh")


def frozen_array(value, dtype=float) -> np.ndarray:
    """A read-only copy of `value`: the arrays inside a `Model` are never written to."""
    arr = np.array(value, dtype=dtype, copy=True)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Geometry:
    """One ``<collision>`` element of a link.

    `kind` is box | cylinder | sphere | mesh; `size` holds the box's (x, y, z), the cylinder's
    (radius, length), the sphere's (radius,) or the mesh's scale (sx, sy, sz). `origin` places the geometry
    in its link's frame; a mesh carries its (scaled) `vertices` and triangle `faces`.
    """

    kind: str
    origin: np.ndarray
    size: tuple[float, ...]
    vertices: np.ndarray | None = None
    faces: np.ndarray | None = None
    source: str | None = None


@dataclass(frozen=True)
class JointInfo:
    """The URDF joint whose child is a link: names, kind and limits as read (radians or metres)."""

    name: str
    type: str
    parent: str
    child: str
    lower: float
    upper: float
    velocity: float
    mimic: str | None = None
    multiplier: float = 1.0
    offset: float = 0.0


def _z_to_axis(axis: np.ndarray) -> np.ndarray:
    """A rotation Q with Q e_z = axis (the identity for the z axis itself)."""
    z = np.asarray(axis, dtype=float)
    if np.allclose(z, [0.0, 0.0, 1.0]):
        return np.eye(3)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def _fk_plan(model: "Model") -> tuple:
    """Constants that let batched FK spend one 4×4 matrix product per link (derived once, read-only).

    Each revolute joint is turned into a rotation about z by a constant change of frame Q (Q e_z = axis):
    FK keeps an internal frame ``F_i = T_i diag(Q_i, 1)`` per link, so that a child's frame is
    ``F_c = F_p G_c Rz(θ)`` with the constant ``G_c = [Q_pᵀ P_c Q_c, Q_pᵀ o_c; 0 1]`` — one product and a
    planar rotation of two columns. Per link: (kind, parent, G_c, prismatic direction [Q_pᵀ P_c a_c; 0] or
    None, Q_iᵀ or None when Q_i is the identity).
    """
    n = len(model.links)
    qs = [np.eye(3)] * n
    for i in range(1, n):
        if model.joint_kind[i] == REVOLUTE:
            qs[i] = _z_to_axis(model.axis[i])
    plan = [None]
    for i in range(1, n):
        p = int(model.parent[i])
        placement, offset = model.origin[i, :3, :3], model.origin[i, :3, 3]
        g = np.eye(4)
        g[:3, :3] = qs[p].T @ placement @ qs[i]
        g[:3, 3] = qs[p].T @ offset
        slide = None
        if model.joint_kind[i] == PRISMATIC:
            slide = frozen_array(np.r_[qs[p].T @ placement @ model.axis[i], 0.0])
        out = None if np.array_equal(qs[i], np.eye(3)) else frozen_array(qs[i].T)
        plan.append((int(model.joint_kind[i]), p, frozen_array(g), slide, out))
    return tuple(plan)


@dataclass(frozen=True, eq=False)
class Model:
    """A kinematic tree with `dof` independent coordinates (actuated joints; mimic joints follow them).

    Per-link arrays (length ``len(links)``; entry 0 is the root, which has no joint): `parent` (index, -1 for
    the root), `origin` (4×4 joint placement in the parent's frame), `joint_kind`, `axis` (unit, joint frame),
    `q_index`, `scale`, `offset`. Per-dof arrays: `dof_names`, `lower`, `upper`, `velocity`.
    `geometries[i]` are the collision geometries of link i. `notes` are the loader's warnings (a mesh not
    found, a joint taken as unbounded) in words.
    """

    name: str
    links: tuple[str, ...]
    parent: np.ndarray
    origin: np.ndarray
    joint_kind: np.ndarray
    axis: np.ndarray
    q_index: np.ndarray
    scale: np.ndarray
    offset: np.ndarray
    joints: tuple[JointInfo | None, ...]
    dof_names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    geometries: tuple[tuple[Geometry, ...], ...]
    source: str = "<memory>"
    notes: tuple[str, ...] = ()
    _index: dict = field(default=None, repr=False, compare=False)
    _fk_plan: tuple = field(default=None, repr=False, compare=False)
    _derived: dict = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_index", {name: i for i, name in enumerate(self.links)})
        object.__setattr__(self, "_fk_plan", _fk_plan(self))
        object.__setattr__(self, "_derived", {})   # constants derived on first use (kinematics.chain.derived)

    @property
    def dof(self) -> int:
        return len(self.dof_names)

    def link_index(self, link: str | int) -> int:
        """Index of a link given by name (or already an index); KeyError names the unknown link."""
        if isinstance(link, (int, np.integer)):
            return int(link)
        try:
            return self._index[link]
        except KeyError:
            raise KeyError(f"no link {link!r} in robot {self.name!r}; links: {', '.join(self.links)}") from None

    def dof_index(self, joint: str) -> int:
        try:
            return self.dof_names.index(joint)
        except ValueError:
            raise KeyError(f"no actuated joint {joint!r} in robot {self.name!r}") from None

    def ancestors(self, link: str | int) -> tuple[int, ...]:
        """Indices of `link` and every link above it, the link itself first, the root last."""
        i = self.link_index(link)
        out = []
        while i >= 0:
            out.append(i)
            i = int(self.parent[i])
        return tuple(out)

    def chain_dofs(self, link: str | int) -> np.ndarray:
        """The dofs that move `link` (sorted): the coordinates its Jacobian can have non-zero columns for."""
        dofs = {int(self.q_index[i]) for i in self.ancestors(link) if self.q_index[i] >= 0}
        return np.array(sorted(dofs), dtype=int)

    def zero(self) -> np.ndarray:
        """The zero configuration, clipped into the limits (a prismatic finger may not allow 0)."""
        return np.clip(np.zeros(self.dof), self.lower, self.upper)

    def within_limits(self, q: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """Boolean (…,) array: every coordinate of each configuration inside [lower, upper] (± `tol`)."""
        q = np.asarray(q, dtype=float)
        return np.all((q >= self.lower - tol) & (q <= self.upper + tol), axis=-1)

    def random_configurations(self, n: int, rng: np.random.Generator, margin: float = 0.0) -> np.ndarray:
        """`n` configurations uniform inside the limits shrunk by `margin` on each side (at most a quarter of
        a coordinate's range); infinite limits count as ±π."""
        lo = np.where(np.isfinite(self.lower), self.lower, -np.pi)
        hi = np.where(np.isfinite(self.upper), self.upper, np.pi)
        shrink = np.minimum(margin, (hi - lo) / 4)
        return rng.uniform(lo + shrink, hi - shrink, size=(n, self.dof))
