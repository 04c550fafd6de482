"""The robot: URDF → frozen numpy `Model`, batched FK and Jacobians, DLS control (seed 001, Eqs. 1–2),
trapezoidal profiles (Fig. 12), Cartesian tracking, IK, the FCL collision world, and the executor of plans.

    >>> import numpy as np, grammars                 # (the shipped arm; the application passes the path in)
    >>> model = load_urdf(grammars.path("robots", "lwa3.urdf"))
    >>> fk(model, model.random_configurations(10_000, np.random.default_rng(0))).shape[:2]
    (10000, 14)

Modules: `model` (the values), `urdf` (loading), `fk`, `control`, `profiles`, `tracking`, `ik`,
`ik_batch`, `collision`, `scene` (object poses for a `.mg` domain), `executor` and `routines` (primitive actions).

Public names:

- `PATH_STEP`: Largest joint-space distance (max-norm over the coordinates, rad or m) between two configurations checked along a path
- `CartesianProfile`: Reference pose and twist from `start` to `goal` (4×4 poses)
- `CollisionWorld`: FCL objects for a robot and named world objects, queried for collisions and distances
- `Contact`: Two named objects in collision
- `Execution`: The executed actions, the trajectory (per control tick) and every violation that stopped the run
- `ExecutedAction`: An action as executed
- `Gains`: Gains of Eq
- `Geometry`: One ``<collision>`` element of a link
- `IkResult`: `success` when both residuals are below the tolerance
- `Model`: A kinematic tree with `dof` independent coordinates (actuated joints
- `MotionSettings`: Speeds, heights and control parameters of the motion routines (SI units)
- `PathCheck`: The result of checking a path
- `Scene`: Scene(robot
- `SceneObject`: A task object
- `Segment`: What a routine produced
- `SimState`: The simulated world at `time`
- `Simulation`: The robot, its scene and collision world, and the motion settings
- `Tracking`: A tracked move
- `Trapezoid`: A scalar profile from 0 to `distance`
- `Violation`: A collision (`links`
- `control_law`: Eq
- `dls_inverse`: Eq
- `execute`: Run `actions` in order
- `fk`: World poses of every link
- `initial_state`: TODO
- `jacobian`: Geometric Jacobian (N, 6, dof) of a point of `link` (its origin, or `point` in the link's frame)
- `link_pose`: World pose of one link
- `load_scene`: Read a scene JSON file (format in the module docstring)
- `load_urdf`: Read a URDF file into a frozen `Model`
- `make_simulation`: Bind a scene to a robot model
- `nullspace_projector`: ``I − J⁺ J`` with the exact (SVD) pseudoinverse
- `orientation_error`: Rotation vector of ``R_r Rᵀ`` (world frame)
- `pose_error`: ``x_r − x`` as a 6-vector
- `solve_ik`: A configuration placing `link` at the 4×4 `target`
- `solve_ik_batch`: One `IkResult` per 4×4 target of `targets` (M, 4, 4)
- `track`: Follow `profile` with the pose of `link` from configuration `q0`
- `ArmChain`: The joints that move `link`, restricted to the coordinates `dofs`, in a form for `chain_jacobian`
- `AssemblyWorld`: The arm and the kit's parts in one FCL world (see the module docstring)
- `E_REACH`: An assembly the arm cannot build
- `FINGER_OPEN`: Finger joint value of the open hand (m from the centre)
- `HOME`: Start configuration
- `HOVER`: Height of the approach pose above a grasp or release pose (``above(x)``)
- `MoveProfile`: Fig
- `REACH_TOLERANCE`: Largest distance (m, task coordinates
- `YAW_SCALE`: Metres per radian of TCP heading in task coordinates
- `check_placements`: Place the parts at their planned poses one after another (the others where they lie) and report every part whose placement collides, with the names it collides with
- `describe`: TODO
- `eq2_velocity`: Eq
- `grasp_heading`: The TCP heading for grasping `obj` at frame `part` on its way to frame `goal`
- `grasp_x4`: Task coordinates of the TCP grasping a part at frame `part`
- `loose_layout`: Where the parts lie before the assembly, well inside the arm's reach
- `part_name`: ``bar0``, ``screw2``
- `part_transform`: The 4×4 frame of a part lying at a planar `Pose` (heading about z, height `z`)
- `path_shortfall`: How far (task coordinates) the end of a predicted `path` is from `goal`, and the joints of `arm` that end at a limit (what stops the arm when it falls short)
- `placement_order`: The order in which Fig
- `planar_pose`: The planar pose of a part frame (heading from its x axis)
- `predict_path`: The joint path (K, dof) the arm will follow for `move`, simulated with Eq
- `release_x4`: Task coordinates of the TCP that puts a part held with TCP-to-part transform `grasp` at frame `target`
- `site_layout`: Every part's planned pose (`dsl.assembly.plan_layout`) placed inside the arm's assembly site
- `static_check`: Every placement and every arm path of Fig
- `tcp_yaw`: Heading ψ of a top-down TCP pose ``Rz(ψ) · diag(−1, 1, −1)`` (its y axis is ``Rz(ψ) e_y``)
- `tilt`: Angle (rad) between a part's z axis and the vertical
- `up_front_reach`: The reach checks made before anything moves, after `site_layout` has placed the plan (`layout`) in the site
- `wrist_heading`: The representative of heading `yaw` (mod 2π) nearest `neutral_yaw(position)`
- `x4_of`: Task coordinates of a TCP pose
"""
from __future__ import annotations

from .assembly_world import (AssemblyWorld, check_placements, describe, E_REACH, eq2_velocity, FINGER_OPEN,
    grasp_heading, grasp_x4, HOME, HOVER, loose_layout, MoveProfile, part_name, part_transform, path_shortfall,
    placement_order, planar_pose, predict_path, REACH_TOLERANCE, release_x4, site_layout, static_check, tcp_yaw,
    tilt, up_front_reach, wrist_heading, x4_of, YAW_SCALE)
from .collision import CollisionWorld, Contact, PATH_STEP, PathCheck
from .control import control_law, dls_inverse, Gains, nullspace_projector, orientation_error, pose_error
from .executor import (execute, ExecutedAction, Execution, initial_state, make_simulation, MotionSettings,
    Segment, SimState, Simulation, Violation)
from .fk import fk, jacobian, link_pose
from .ik import IkResult, solve_ik
from .ik_batch import solve_ik_batch
from .model import Geometry, Model
from .profiles import CartesianProfile, Trapezoid
from .scene import load_scene, Scene, SceneObject
from .task_control import ArmChain
from .tracking import track, Tracking
from .urdf import load_urdf

__all__ = [
    "ArmChain", "AssemblyWorld", "CartesianProfile", "check_placements", "CollisionWorld", "Contact",
    "control_law", "describe", "dls_inverse", "E_REACH", "eq2_velocity", "execute", "ExecutedAction", "Execution",
    "FINGER_OPEN", "fk", "Gains", "Geometry", "grasp_heading", "grasp_x4", "HOME", "HOVER", "IkResult",
    "initial_state", "jacobian", "link_pose", "load_scene", "load_urdf", "loose_layout", "make_simulation",
    "Model", "MotionSettings", "MoveProfile", "nullspace_projector", "orientation_error", "part_name",
    "part_transform", "path_shortfall", "PATH_STEP", "PathCheck", "placement_order", "planar_pose", "pose_error",
    "predict_path", "REACH_TOLERANCE", "release_x4", "Scene", "SceneObject", "Segment", "SimState", "Simulation",
    "site_layout", "solve_ik", "solve_ik_batch", "static_check", "tcp_yaw", "tilt", "track", "Tracking",
    "Trapezoid", "up_front_reach", "Violation", "wrist_heading", "x4_of", "YAW_SCALE",
]
