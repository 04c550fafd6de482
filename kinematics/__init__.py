"""The robot: URDF → frozen numpy `Model`, batched FK and Jacobians, DLS control (seed 001, Eqs. 1–2),
trapezoidal profiles (Fig. 12), Cartesian tracking, IK, the FCL collision world, and the executor of plans.

    >>> from kinematics import load_urdf, fk                       # doctest: +SKIP
    >>> model = load_urdf(grammars.path("robots", "lwa3.urdf"))
    >>> poses = fk(model, model.random_configurations(10_000, rng))  # (10000, links, 4, 4)

Modules: `model` (the values), `urdf` (loading), `fk`, `control`, `profiles`, `tracking`, `ik`,
`ik_batch`, `collision`, `scene` (object poses for a `.mg` domain), `executor` and `routines` (primitive actions).
"""
from kinematics.collision import PATH_STEP, CollisionWorld, Contact, PathCheck
from kinematics.control import Gains, control_law, dls_inverse, nullspace_projector, orientation_error, pose_error
from kinematics.executor import (Execution, ExecutedAction, MotionSettings, Segment, Simulation, SimState, Violation,
                       execute, initial_state, make_simulation)
from kinematics.fk import fk, jacobian, link_pose
from kinematics.ik import IkResult, solve_ik
from kinematics.ik_batch import solve_ik_batch
from kinematics.model import Geometry, Model
from kinematics.profiles import CartesianProfile, Trapezoid
from kinematics.scene import Scene, SceneObject, load_scene
from kinematics.tracking import Tracking, track
from kinematics.urdf import load_urdf

__all__ = [
    "PATH_STEP", "CartesianProfile", "CollisionWorld", "Contact", "Execution", "ExecutedAction", "Gains",
    "Geometry", "IkResult", "Model", "MotionSettings", "PathCheck", "Scene", "SceneObject", "Segment",
    "SimState", "Simulation", "Tracking", "Trapezoid", "Violation", "control_law", "dls_inverse", "execute",
    "fk", "initial_state", "jacobian", "link_pose", "load_scene", "load_urdf", "make_simulation",
    "nullspace_projector", "orientation_error", "pose_error", "solve_ik", "solve_ik_batch", "track",
]
