"""A plant's dynamics, eq. (1), H(q) q̈ + C(q, q̇) q̇ + g(q) + friction(q̇) = τ, evaluated by the same
C++ model the simulator integrates (Pinocchio for a :class:`~gpiftc.Urdf` robot). With them a model
can be checked, or driven by one's own integrator, without restating its equations.

q, dq and tau are the actuated joints' positions, velocities and torques (one entry per joint; a
continuous joint by its angle). Each function refuses a wrong shape or a non-finite entry with a
ValueError naming the argument.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .config.plants import PlanarArm, Pendulum, Urdf, _plant_config
from .robots import kernel_for

Plant = Any  # Pendulum, PlanarArm or Urdf


def _call(name: str, plant: Plant, *vectors: Any) -> np.ndarray:
    if not isinstance(plant, (Pendulum, PlanarArm, Urdf)):
        raise ValueError(f"plant must be a gpiftc.Pendulum, PlanarArm or Urdf, got {type(plant).__name__}")
    config = _plant_config(plant)
    kernel = kernel_for(_Spec(config))
    return getattr(kernel, name)(config, *(np.ascontiguousarray(v, dtype=float).reshape(-1) for v in vectors))


class _Spec:
    """The little of a run configuration kernel_for reads (which module runs the plant)."""

    def __init__(self, plant_config: Any) -> None:
        self.nominal = type("Nominal", (), {"model": plant_config})()


def inertia(plant: Plant, q: Any) -> np.ndarray:
    """H(q), n × n, symmetric positive definite."""
    return _call("inertia", plant, q)


def bias(plant: Plant, q: Any, dq: Any) -> np.ndarray:
    """C(q, q̇) q̇ + g(q) (friction not included)."""
    return _call("bias", plant, q, dq)


def gravity(plant: Plant, q: Any) -> np.ndarray:
    """g(q)."""
    return _call("gravity", plant, q)


def friction(plant: Plant, dq: Any) -> np.ndarray:
    """The viscous and Coulomb friction torque at q̇ (sign(0) = 0)."""
    return _call("friction", plant, dq)


def forward_dynamics(plant: Plant, q: Any, dq: Any, tau: Any) -> np.ndarray:
    """q̈ = H(q)⁻¹ (τ − C(q, q̇) q̇ − g(q) − friction(q̇)), as the simulator integrates it."""
    return _call("forward_dynamics", plant, q, dq, tau)
