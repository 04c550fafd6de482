"""The shipped data (`grammars/`: the construction kit's geometry, the LWA3 arm's URDF): only the application
knows where it lives, and passes paths and models into the libraries (DESIGN.md, "Layout")."""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import grammars
from dsl.assembly import Kit, load_kit


def kit_path() -> Path:
    """``grammars/kit.json``: the wooden construction kit of seed 001 (Fig. 8)."""
    return grammars.path("kit.json")


@lru_cache(maxsize=1)
def kit() -> Kit:
    """The shipped kit, read once per process."""
    return load_kit(kit_path())


def robot_path() -> Path:
    """``grammars/robots/lwa3.urdf``: the simulated 7-DOF Schunk LWA3 with its gripper."""
    return grammars.path("robots", "lwa3.urdf")


@lru_cache(maxsize=1)
def robot():
    """The shipped arm as a `kinematics.Model`, read once per process."""
    from kinematics import load_urdf

    return load_urdf(robot_path())


def verify_options(**options):
    """`verify.VerifyOptions` with the shipped arm and kit (for the placement and reach properties)."""
    import verify

    return verify.VerifyOptions(robot=robot(), kit=kit(), **options)
