"""The registry that binds the names of the pick-and-place Motion Grammar to the simulated arm.

`assembly_registry(plant, settings)` returns a plain ``dict`` name → callable, handed to
`dsl.mg.compile_grammar`; the `.mg` file only names these functions (never Python). The plant and the geometry
are `kinematics.assembly`'s; what each name means (Fig. 13 with the Section VI.B geometry planned before the
first move):

=================  ===========================================================================================
``part(p, q)``     the object ``p.q`` of a connection symbol (type 0 bar, 1 screw)
``placed(o)``      o lies at its planned pose (within `PLACED_TOLERANCE`) and is not held
``grip(o)``        task coordinates of the TCP grasping o where it lies now, at the heading that keeps the wrist
                   nearest its neutral (`grasp_heading`: a bar either way round; a screw at any heading)
``release(o)``     task coordinates of the TCP that puts the held o at its planned pose (a screw turned about
                   its axis to the wrist's neutral heading); refuses (fault) when that placement would collide
                   (`AssemblyWorld.check_placement`)
``above(x)``       x raised by the approach height `kinematics.assembly.HOVER`
``trapezoid(x)``   a Fig. 12 move from the current TCP to x: sets x_0, x_n, a_m, v_m, t0…t3, t_n and the clock;
                   predicts the arm path with Eq. (2) (joints stopping at their limits) — turning the wrist the
                   other way round when the shorter turn runs into a limit — and refuses it (a fault naming
                   the part and the joints at their limits) if it falls short of x, or if it collides
                   (carried part included)
``close(o)``       close the fingers on o; ``holding(o)`` holds once they touch it (o is then grasped)
``open(o)``        open the fingers; o is released at the gripper's forward-kinematics pose;
                   ``released(o)`` holds once the fingers are open
=================  ===========================================================================================
"""
from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np

from dsl.assembly import ObjectId
from dsl.mg import Refusal
from kinematics import format_contacts
from kinematics.assembly import (REACH_TOLERANCE, YAW_SCALE, AssemblyPlant, MoveProfile, grasp_heading, grasp_x4,
                                 hover_above, part_name, path_shortfall, predict_path, release_x4, wrist_heading)

PLACED_TOLERANCE = (0.002, math.radians(2.0))
"""A part counts as placed when within 2 mm and 2° of its planned pose (the acceptance of the issue)."""


def assembly_registry(plant: AssemblyPlant, settings: Any) -> dict[str, Callable[..., Any]]:
    """Name → function for the pick-and-place grammar, bound to `plant`; ``trapezoid`` moves within the
    speed, acceleration and gains of `settings` (a `mgc.simulate.SimulateSettings`)."""

    def part(p: float, q: float) -> ObjectId:
        obj = ObjectId(int(p), int(q))
        if obj not in plant.planned:
            raise ValueError(f"no object {obj} in this assembly")
        return obj

    def placed(o: ObjectId) -> bool:
        if plant.grasped == o:
            return False
        position, angle = plant.placement_error(o)
        return position <= PLACED_TOLERANCE[0] and angle <= PLACED_TOLERANCE[1]

    def grip(o: ObjectId) -> np.ndarray:
        plant.focus = o
        here = plant.parts[o]
        return grasp_x4(here, o, plant.kit, grasp_heading(here, o, plant.planned[o]))

    def release(o: ObjectId) -> np.ndarray:
        if plant.grasped != o:
            raise ValueError(f"release({o}): {part_name(o)} is not held")
        plant.focus = o
        target = plant.planned[o]
        hits = plant.world.check_placement(o, target)
        if hits:
            plant.collisions.append({"kind": "placement", "objects": [part_name(o), *hits]})
            raise Refusal(f"placing {part_name(o)} at its planned pose would collide with {', '.join(hits)}",
                          (part_name(o), *hits))
        return release_x4(target, plant.grasp, o)

    def trapezoid(x_g: np.ndarray) -> dict:
        x_0 = plant.x()
        goal = np.array(x_g, dtype=float)
        goal[3] = wrist_heading(goal[3] / YAW_SCALE, goal[:2]) * YAW_SCALE
        s = settings
        turn = 2 * math.pi * YAW_SCALE
        other = goal.copy()  # the same heading reached by turning the wrist the other way round
        other[3] -= math.copysign(turn, goal[3] - x_0[3]) if goal[3] != x_0[3] else turn
        short = None
        for candidate in (goal, other):
            move = MoveProfile.plan(x_0, candidate, s.v_lin, s.a_lin)
            path = predict_path(plant.model, plant.q, plant.tcp, plant.arm, move, s.gains, until=REACH_TOLERANCE)
            miss, stuck = path_shortfall(plant.model, path, plant.tcp, plant.arm, candidate)
            if miss <= REACH_TOLERANCE:
                goal = candidate
                break
            short = min(short, (miss, stuck)) if short else (miss, stuck)
        else:
            miss, stuck = short
            what = f" handling {part_name(plant.focus)}" if plant.focus is not None else ""
            names = (part_name(plant.focus),) if plant.focus is not None else ()
            plant.collisions.append({"kind": "reach", "objects": [*names, *stuck]})
            raise Refusal(f"the arm cannot reach {np.round(goal[:3], 3).tolist()}{what}: its path ends "
                          f"{miss * 1000:.0f} mm short" + (f", {', '.join(stuck)} at the limit" if stuck else ""),
                          (*names, *stuck))
        carried = (plant.grasped, plant.grasp) if plant.grasped is not None else None
        check = plant.world.check_path(path, carried, plant.focus)
        plant.paths_checked += 1
        if not check.free:
            names = sorted({n for c in check.contacts for n in (c.a, c.b)})
            plant.collisions.append({"kind": "path", "objects": names})
            raise Refusal(f"the arm path to {np.round(goal[:3], 3).tolist()} collides: "
                          f"{format_contacts(check.contacts)}", names)
        return move.variables(plant.time)

    def close(o: ObjectId) -> None:
        plant.command_close(o)

    def holding(o: ObjectId) -> bool:
        return plant.grasped == o

    def open_(o: ObjectId) -> None:
        plant.command_open(o)

    def released(o: ObjectId) -> bool:
        return plant.grasped != o and plant.fingers_open()

    return {"part": part, "placed": placed, "grip": grip, "release": release, "above": hover_above,
            "trapezoid": trapezoid, "close": close, "holding": holding, "open": open_, "released": released}
