"""The construction kit's assembly in the robot's world (seed 001, Section VI): the parts' frames, shapes and
grasps in task coordinates, Eq. (2) on them, the collision world with its allowed contacts, the reach checks
made before anything moves, and the plant `mgc simulate` drives.

Modules, in the order a placement passes through them: `coordinates` (part frames, shapes, grasps, task
coordinates), `site` (where the parts lie: the assembly site, the loose rows), `reach` (stack and IK reach
checks), `world` (the FCL world, allowed contacts, placement and path checks, the gripper), `motion` (Eq. (2)
on task coordinates, Fig. 12's moves, predicted paths), `static` (every placement and path of a plan checked
before anything moves), `plant` (the simulated arm and parts, tick by tick). The kit (`dsl.assembly.Kit`) and
the arm (`kinematics.Model`) are passed in.

Public names:

- `allowed_contacts`: Contacts by design that touch (within the tolerance): every bar on the table, bars joined by a screw
- `ASSEMBLY_ORIGIN`: Where the first bar of the assembly goes before the assembly is moved into the site
- `AssemblyPlant`: The simulated arm, parts and grasp that `mgc simulate`'s controller acts on, tick by tick
- `AssemblyWorld`: The arm, the table and the kit's parts in one FCL world, with the allowed contacts
- `check_placements`: Place the parts at their planned poses in order and report every placement that collides
- `E_REACH`: The code (E805) of an assembly the arm cannot build
- `eq2_velocity`: Eq. (2), corrected, for a task-coordinate reference: the arm's joint velocities
- `Finding`: A collision `static_check` found: a placement, or an arm path while handling a part
- `FINGER_OPEN`: Finger joint value of the open hand (m from the centre)
- `FINGER_SPEED`: Speed (m/s) at which the plant's fingers open and close
- `grasp_heading`: The TCP heading for grasping a part on its way to its goal (the wrist turning least)
- `grasp_x4`: Task coordinates of the TCP grasping a part at its frame
- `Gripper`: The hand that grasps the parts: TCP, arm and finger coordinates, finger links, how far it closes
- `HOME`: Start configuration of the LWA3: the TCP 0.4 m above the table, pointing down, fingers open
- `HOVER`: Height of the approach pose above a grasp or release pose (``above(x)``)
- `hover_above`: Task coordinates raised by `HOVER` (the approach pose)
- `joined_contacts`: Pairs that interpenetrate by design: each screw with the bars it joins and with the table
- `loose_layout`: Where the parts lie before the assembly: rows beside the site, well inside the arm's reach
- `MoveProfile`: Fig. 12's constants for one straight move in task coordinates (what ``{trapezoid(x_g)}`` sets)
- `part_geometry`: The collision shape of a part, in the part's frame
- `part_name`: ``bar0``, ``screw2``: the collision world's name of a part
- `part_transform`: The 4×4 frame of a part lying at a planar `dsl.assembly.Pose`
- `path_shortfall`: How far a predicted path ends from its goal, and the joints that end at a limit
- `placement_order`: The order in which Fig. 13 places the parts of a string of connections
- `planar_pose`: The planar `dsl.assembly.Pose` of a part frame
- `pose_of`: The top-down 4×4 TCP pose of task coordinates
- `predict_path`: The joint path the arm will follow for a move, simulated with Eq. (2)
- `REACH`: Distances (m) from the arm's base axis between which the site's grasps lie
- `reach_check`: Every part whose top-down grasp, or the approach above it, no configuration reaches
- `REACH_TOLERANCE`: Largest distance (task coordinates) from a move's goal at which a predicted path has reached it
- `ReachProblem`: One failed up-front reach check: the part, the joints involved, the message
- `release_x4`: Task coordinates of the TCP that puts a held part at its planned frame
- `site_layout`: Every part's planned pose, moved rigidly into the arm's assembly site (E805 when it fits nowhere)
- `SITE_Y_MAX`: Where the assembly site ends, before the rows of loose parts (m)
- `stack_check`: Screws of the planned layout whose shaft does not reach down into every bar they join
- `static_check`: Every placement and arm path of a plan's Fig. 13 expansion, checked before anything moves
- `StaticCheck`: What `static_check` found, and how many placements and arm paths it checked
- `tcp_yaw`: Heading ψ of a top-down TCP pose
- `tilt`: Angle (rad) between a part's z axis and the vertical
- `up_front_reach`: The reach checks before anything moves: stacks first, then every planned and loose grasp by IK
- `wrist_heading`: The representative of a heading (mod 2π) nearest the wrist's neutral heading at a position
- `x4_of`: Task coordinates of a TCP pose
- `YAW_SCALE`: Metres per radian of TCP heading in task coordinates
"""
from __future__ import annotations

from .coordinates import (FINGER_OPEN, grasp_heading, grasp_x4, HOME, HOVER, hover_above, part_geometry, part_name,
    part_transform, planar_pose, pose_of, release_x4, tcp_yaw, tilt, wrist_heading, x4_of, YAW_SCALE)
from .motion import eq2_velocity, MoveProfile, path_shortfall, predict_path, REACH_TOLERANCE
from .plant import AssemblyPlant, FINGER_SPEED
from .reach import E_REACH, reach_check, ReachProblem, stack_check, up_front_reach
from .site import ASSEMBLY_ORIGIN, loose_layout, REACH, site_layout, SITE_Y_MAX
from .static import Finding, static_check, StaticCheck
from .world import allowed_contacts, AssemblyWorld, check_placements, Gripper, joined_contacts, placement_order

__all__ = [
    "allowed_contacts", "ASSEMBLY_ORIGIN", "AssemblyPlant", "AssemblyWorld", "check_placements", "E_REACH",
    "eq2_velocity", "Finding", "FINGER_OPEN", "FINGER_SPEED", "grasp_heading", "grasp_x4", "Gripper", "HOME",
    "HOVER", "hover_above", "joined_contacts", "loose_layout", "MoveProfile", "part_geometry", "part_name", "part_transform",
    "path_shortfall", "placement_order", "planar_pose", "pose_of", "predict_path", "REACH", "reach_check",
    "REACH_TOLERANCE", "ReachProblem", "release_x4", "site_layout", "SITE_Y_MAX", "stack_check", "static_check",
    "StaticCheck", "tcp_yaw", "tilt", "up_front_reach", "wrist_heading", "x4_of", "YAW_SCALE",
]
