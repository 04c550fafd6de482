"""The robot: URDF → frozen numpy `Model`, batched FK and Jacobians, DLS control (seed 001, Eqs. 1–2),
trapezoidal profiles (Fig. 12), Cartesian tracking, IK, the FCL collision world, and the executor of plans.

    >>> import numpy as np, grammars                 # (the shipped arm; the application passes the path in)
    >>> model = load_urdf(grammars.path("robots", "lwa3.urdf"))
    >>> fk(model, model.random_configurations(10_000, np.random.default_rng(0))).shape[:2]
    (10000, 14)

Modules: `model` (the values), `urdf` (loading URDF and xacro), `forward` (FK and Jacobians), `control`
(Eqs. 1–2), `chain` (one configuration: FK of every link, a link's pose and Jacobian), `task_control` (Eq. 2
at control-loop speed), `profiles`, `tracking`, `ik` (one target, or many in a batch), `reach` (every target
of a plan by IK before the arm moves), `collision` (contacts with depth, the contact tolerance), `scene`
(object poses for a `.mg` domain), `executor` and `routines` (primitive actions). The
construction kit's assembly in the robot's world — coordinates, collision world, reach checks and the plant
`mgc simulate` drives — is the subpackage `kinematics.assembly`, with its own door.

Public names:

- `ArmChain`: The joints that move a link, precomputed once for Eq. (2) at control-loop speed
- `CartesianProfile`: Reference pose and twist of a straight Cartesian move from `start` to `goal` (Fig. 12)
- `check_start`: Diagnostics for a world that cannot start: locations below a surface (E417), interpenetration (E418)
- `Chain`: The movable joints that carry one link: its pose and Jacobian for one configuration at control-loop speed
- `check_reach`: Every target pose that a link cannot reach (IK within the limits, optionally the path between)
- `CollisionWorld`: FCL objects for a robot and named world objects, queried for collisions and distances
- `Contact`: Two named objects in contact, with FCL's penetration depth, a contact point, and whether it is allowed
- `CONTACT_TOLERANCE`: Deepest penetration (0.5 mm) at which an allowed contact is touching; deeper is a collision
- `control_law`: Eq. (2), corrected: joint velocities from a Jacobian, a pose error and a reference twist
- `dls_inverse`: Eq. (1): the damped least-squares inverse ``Jᵀ (J Jᵀ + λ I)⁻¹``
- `dls_step`: One damped least-squares IK step with the coordinates a step would push past a limit frozen
- `execute`: Run primitive actions in order on the simulated arm; stop at the first failure or violation
- `expand_xacro`: The URDF a ROS ``.xacro`` file expands to (the xacro package, packages found without ROS)
- `ExecutedAction`: An action as executed: its outcome, start and end times
- `Execution`: The executed actions, the trajectory (per control tick) and every violation that stopped the run
- `fk`: World poses of every link, batched over configurations (N, dof) → (N, links, 4, 4)
- `fk_buffer`: An array for ``fk(..., out=)``: allocate once, fill many times (Pinocchio's `Data`)
- `format_contacts`: The pairs in contact as one phrase for a message (``"bar0 and table; …"``)
- `Gains`: Gains of Eq. (2): task gain K_x, null-space gain K_q, damping λ, rest configuration
- `Geometry`: One ``<collision>`` element of a link (box, cylinder, sphere or mesh, in the link's frame)
- `IkResult`: An inverse-kinematics solution, `success` when both residuals are below the tolerance
- `initial_state`: The simulated world before the first action: the arm at the scene's home, objects at their poses
- `jacobian`: Geometric (world-aligned) Jacobian (N, 6, dof) of a point of a link
- `link_pose`: World pose of one link
- `load_scene`: Read a scene JSON file (object poses for a `.mg` domain)
- `load_urdf`: Read a URDF file into a frozen `Model`
- `make_simulation`: Bind a scene to a robot model: collision world, TCP, gripper
- `Model`: A kinematic tree with `dof` independent coordinates, frozen numpy arrays inside
- `MOTION_ROUTINES`: The motion routines of the primitive actions, by action (``go_to``, ``pick``, …)
- `MotionRoutines`: The type of `MOTION_ROUTINES`: one field per primitive action's routine
- `MotionSettings`: Speeds, heights and control parameters of the motion routines (SI units)
- `nullspace_projector`: ``I − J⁺ J`` with the exact (SVD) pseudoinverse
- `orientation_error`: Rotation vector of ``R_r Rᵀ`` (world frame)
- `PATH_STEP`: Largest joint-space distance between two configurations checked along a path
- `PathCheck`: The result of checking a path: free, or the first colliding sample and its contacts
- `plan_reach`: `check_reach` of every TCP pose a plan's motion routines will drive to, before anything moves
- `pose_error`: ``x_r − x`` as a 6-vector: position difference, then `orientation_error`
- `ReachTarget`: A pose a link must reach, the object it is for, and what it is ("the grasp")
- `resolve_filename`: The file a URDF mesh name (relative, ``file://`` or ``package://``) refers to, or None
- `Scene`: A scene file read: robot and TCP, home configuration, task objects, locations, allowed contacts
- `SceneObject`: A task object: its collision shape and its initial 4×4 pose in the world
- `Segment`: What a motion routine produced: configurations, the state it ends in, allowed contacts, outcome
- `SimState`: The simulated world at a time: joints, object poses, the grasp
- `Simulation`: The robot, its scene and collision world, and the motion settings
- `solve_ik`: A configuration placing a link at a 4×4 target (DLS iterations with restarts)
- `solve_ik_batch`: `solve_ik` for many targets at once, every attempt in one batch
- `track`: Follow a Cartesian profile with the pose of a link, by Eq. (2) at the control rate
- `Tracking`: A tracked move: per tick the time, configuration, actual and reference pose, and errors
- `Trapezoid`: A scalar trapezoidal (or triangular) velocity profile from 0 to a distance (Fig. 12)
- `Unreachable`: A target no configuration reaches: object, pose, best residual, joints at a limit
- `Violation`: A collision or joint-limit violation that stopped an execution
"""
from __future__ import annotations

from .chain import Chain
from .collision import CollisionWorld, Contact, CONTACT_TOLERANCE, format_contacts, PATH_STEP, PathCheck
from .control import control_law, dls_inverse, Gains, nullspace_projector, orientation_error, pose_error
from .executor import (check_start, execute, ExecutedAction, Execution, initial_state, make_simulation, MotionSettings,
    Segment, SimState, Simulation, Violation)
from .forward import fk, fk_buffer, jacobian, link_pose
from .ik import dls_step, IkResult, solve_ik, solve_ik_batch
from .model import Geometry, Model
from .profiles import CartesianProfile, Trapezoid
from .reach import check_reach, ReachTarget, Unreachable
from .routines import MOTION_ROUTINES, MotionRoutines, plan_reach
from .scene import load_scene, Scene, SceneObject
from .task_control import ArmChain
from .tracking import track, Tracking
from .urdf import expand_xacro, load_urdf, resolve_filename

__all__ = [
    "check_start",
    "ArmChain", "CartesianProfile", "Chain", "check_reach", "CollisionWorld", "Contact", "CONTACT_TOLERANCE", "control_law", "dls_inverse", "dls_step", "execute", "expand_xacro",
    "ExecutedAction", "Execution", "fk", "fk_buffer", "format_contacts", "Gains", "Geometry", "IkResult",
    "initial_state", "jacobian", "link_pose", "load_scene", "load_urdf", "make_simulation", "Model",
    "MOTION_ROUTINES", "MotionRoutines", "MotionSettings", "nullspace_projector", "orientation_error", "PATH_STEP",
    "PathCheck", "plan_reach", "pose_error", "ReachTarget", "resolve_filename", "Scene", "SceneObject", "Segment", "SimState", "Simulation", "solve_ik",
    "solve_ik_batch", "track", "Tracking", "Trapezoid", "Unreachable", "Violation",
]
