"""URDF robots through Pinocchio (the ``robots`` extra: ``pip install 'gpiftc[robots]'``).

The compiled module ``gpiftc._robots`` is built with every install but links Pinocchio's shared
libraries, which only the robots extra installs (``pin``, with the ``libpinocchio`` it was built
against). This module imports without it; :func:`load_robot` and :func:`robots_module` raise
:class:`RobotsExtraMissing` (an ImportError) naming the extra when it is absent.

q, dq and tau of a robot are the actuated joints' positions, velocities and torques in joint order
(continuous joints by their angle), never Pinocchio's configuration vector.
"""

from __future__ import annotations

import importlib
import importlib.metadata
from pathlib import Path
from types import ModuleType
from typing import Any, Mapping, Optional, Sequence

EXTRA_HINT = "the robots extra is needed: pip install 'gpiftc[robots]'"


class RobotsExtraMissing(ImportError):
    """A URDF robot was asked for without the robots extra (Pinocchio, example-robot-data)."""


def robots_module() -> ModuleType:
    """The compiled module gpiftc._robots, or RobotsExtraMissing when Pinocchio's libraries are absent."""
    try:
        return importlib.import_module("gpiftc._robots")
    except ImportError as e:
        raise RobotsExtraMissing(f"{EXTRA_HINT} (importing gpiftc._robots failed: {e})") from e


def load_robot(
    path: str | Path,
    joints: Optional[Sequence[str]] = None,
    locked: Optional[Mapping[str, float]] = None,
    gravity: Optional[Sequence[float]] = None,
) -> Any:
    """The URDF robot at ``path`` (a ``gpiftc._robots.Robot``).

    joints: the actuated joints in the model's order (parent before child); None or empty: every
    movable joint. locked: {joint: value [rad or m]} of the other movable joints; an unlisted one is
    locked at 0. gravity: the gravity vector in the URDF's base frame [m/s²], by default
    ``gpiftc._robots.DEFAULT_GRAVITY`` (0, 0, -9.81). Invalid input raises ValueError naming the
    field (urdf.path, urdf.joints, urdf.locked, urdf.gravity) and the value.
    """
    mod = robots_module()
    return mod.Robot(
        str(path),
        list(joints or []),
        dict(locked or {}),
        mod.DEFAULT_GRAVITY if gravity is None else list(gravity),
    )


# The example-robot-data descriptions the tests and docs use: file under robots/, actuated joints.
EXAMPLE_ROBOTS = {
    "panda": ("panda_description/urdf/panda.urdf", tuple(f"panda_joint{i}" for i in range(1, 8))),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", ()),
}


def example_robot_urdf(name: str) -> Path:
    """The URDF of an example-robot-data robot ("panda", "ur5"), from the installed package.

    The Panda's actuated joints are EXAMPLE_ROBOTS["panda"][1] (the arm; the fingers are locked).
    """
    if name not in EXAMPLE_ROBOTS:
        raise ValueError(f"robot: no example robot {name!r}; the known ones are {', '.join(sorted(EXAMPLE_ROBOTS))}")
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as e:
        raise RobotsExtraMissing(f"{EXTRA_HINT} (the package example-robot-data is not installed)") from e
    path = Path(str(dist.locate_file(f"cmeel.prefix/share/example-robot-data/robots/{EXAMPLE_ROBOTS[name][0]}")))
    if not path.is_file():
        raise RobotsExtraMissing(f"{EXTRA_HINT} (example-robot-data {dist.version} has no {path})")
    return path


def kernel_for(*specs: Any) -> ModuleType:
    """The compiled module that runs these run configurations: gpiftc._robots for URDF robots
    (RobotsExtraMissing without the robots extra), gpiftc._core for the built-in plants. One call
    takes one kind: a batch mixing URDF and built-in plants is refused."""
    from . import _core

    urdf = {spec.nominal.model.kind == _core.PlantKind.urdf for spec in specs}
    if len(urdf) > 1:
        raise ValueError("a batch runs URDF robots or built-in plants, not both: split it")
    return robots_module() if urdf == {True} else _core
