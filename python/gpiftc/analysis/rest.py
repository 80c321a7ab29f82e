"""The plant linearized at rest at one configuration q*: the built-in models in closed form, a URDF
robot from the C++ model's H(q) and g(q) by central differences."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Tuple, Union

import numpy as np

from ..config import Pendulum, PlanarArm, Urdf, VectorLike

Plant = Union[Pendulum, PlanarArm, Urdf]


@dataclass(frozen=True)
class RestLinearization:
    """An Euler–Lagrange model at rest at q*: H δq̈ = δτ − K δq − D δq̇ (C(q, q̇)q̇ is quadratic in
    q̇ and drops out; Coulomb friction is not linear and is left out).

    inertia H(q*), stiffness K = ∂g/∂q(q*), damping D (viscous friction), gravity g(q*) and
    inertia_gradient[j] = ∂H/∂q_j(q*) (needed where a law multiplies a non-zero v* by H(q)).
    """

    inertia: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    gravity: np.ndarray
    inertia_gradient: Tuple[np.ndarray, ...]

    @property
    def dof(self) -> int:
        return self.inertia.shape[0]

    @classmethod
    def double_integrator(cls, inertia: Union[float, np.ndarray]) -> "RestLinearization":
        """H q̈ = τ: no gravity left (PD+ cancels it), no friction."""
        H = np.atleast_2d(np.asarray(inertia, dtype=float))
        z = np.zeros_like(H)
        return cls(H, z, z, np.zeros(len(H)), tuple(z for _ in range(len(H))))


def linearize_at_rest(model: Plant, q: VectorLike) -> RestLinearization:
    """The pendulum (eq. 19) or the planar arm (docs/discrete-equations.md) at rest at q."""
    q = np.atleast_1d(np.asarray(q, dtype=float))
    if isinstance(model, Pendulum):
        G = model.gravity_gain
        one = np.ones((1, 1))
        return RestLinearization(
            model.inertia * one, G * math.cos(q[0]) * one, model.B * one, np.array([G * math.sin(q[0])]), (0 * one,)
        )
    if isinstance(model, PlanarArm):
        p = model
        c2, s2 = math.cos(q[1]), math.sin(q[1])
        h11 = p.m1 * p.lc1**2 + p.m2 * (p.l1**2 + p.lc2**2 + 2 * p.l1 * p.lc2 * c2) + p.I1 + p.I2
        h12 = p.m2 * (p.lc2**2 + p.l1 * p.lc2 * c2) + p.I2
        h22 = p.m2 * p.lc2**2 + p.I2
        a, b = (p.m1 * p.lc1 + p.m2 * p.l1) * p.g, p.m2 * p.lc2 * p.g
        c1, c12 = math.cos(q[0]), math.cos(q[0] + q[1])
        s1, s12 = math.sin(q[0]), math.sin(q[0] + q[1])
        d = p.m2 * p.l1 * p.lc2 * s2
        return RestLinearization(
            np.array([[h11, h12], [h12, h22]]),
            np.array([[a * c1 + b * c12, b * c12], [b * c12, b * c12]]),
            np.diag([p.B1, p.B2]),
            np.array([a * s1 + b * s12, b * s12]),
            (np.zeros((2, 2)), np.array([[-2 * d, -d], [-d, 0.0]])),
        )
    if isinstance(model, Urdf):
        damping = np.array([model.parameter(f"{j}.damping") for j in model.joint_names])
        return _linearize_numerically(model, q, damping)
    raise ValueError(f"model must be a Pendulum, a PlanarArm or a Urdf robot, got {model!r}")


def _linearize_numerically(model: Any, q: np.ndarray, damping: np.ndarray) -> RestLinearization:
    """The same from the C++ model's H(q) and g(q) (gpiftc.dynamics), differentiated by central
    differences (step 1e-6: the Jacobians to about 1e-9 relative, ample for the loop's poles)."""
    from ..dynamics import gravity, inertia

    h, eye = 1e-6, np.eye(len(q))
    dg = np.column_stack([(gravity(model, q + h * e) - gravity(model, q - h * e)) / (2 * h) for e in eye])
    dH = tuple((inertia(model, q + h * e) - inertia(model, q - h * e)) / (2 * h) for e in eye)
    return RestLinearization(inertia(model, q), dg, np.diag(damping), gravity(model, q), dH)


def _finite_linearization(model: Plant, q: np.ndarray) -> RestLinearization:
    lin = linearize_at_rest(model, q)
    parts = (lin.inertia, lin.stiffness, lin.damping, lin.gravity, *lin.inertia_gradient)
    if not all(np.all(np.isfinite(a)) for a in parts) or not np.linalg.cond(lin.inertia) < 1e15:
        raise ValueError(f"the linear analysis needs a finite model with an invertible inertia, got {model!r}")
    return lin
