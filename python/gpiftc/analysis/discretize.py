"""The discrete blocks of the sampled loop as the kernel computes them: the plant's integrator step
with the torque held (RK4 or semi-implicit Euler), the exact zero-order hold, and one observer
channel discretized by ZOH or forward Euler (docs/discrete-equations.md).

Each discrete block is kept in increment form x⁺ = x + dt (Δ x + Γ̄ u): the tick map is
M = I + dt·D, and its eigenvalues z = 1 + dt μ are read from those μ of D, which stay accurate
for any dt (forming I + dt·D would round away a slow mode for a small dt).
"""

from __future__ import annotations

import functools
import math
from typing import Optional, Sequence, Tuple

import numpy as np

from ..config import Discretization, Integrator
from .continuous import observer_error_matrix


def held_input_increment(
    A: np.ndarray, B: np.ndarray, dt: float, integrator: Integrator = "rk4"
) -> Tuple[np.ndarray, np.ndarray]:
    """One integrator step of ẋ = A x + B u with u held, exactly as the kernel's integrator
    computes it on a linear plant, as x⁺ = x + dt (Δ x + Γ̄ u); returns (Δ, Γ̄).

    rk4: the four stages k₁ = f, k₂ = f + (h/2)A f, k₃ = f + (h/2)A k₂, k₄ = f + hA k₃ (f = Ax + Bu)
    sum to x⁺ = x + h S̄ (A x + B u) with S̄ = I + hA/2 + (hA)²/6 + (hA)³/24, so Δ = S̄ A,
    Γ̄ = S̄ B and Φ = I + hA + (hA)²/2 + (hA)³/6 + (hA)⁴/24.
    semi_implicit_euler (x = (q, q̇), A = [[0, I], [A₂₁, A₂₂]], B = [[0], [B₂]]):
    q̇⁺ = q̇ + h (A₂₁ q + A₂₂ q̇ + B₂ u), q⁺ = q + h q̇⁺.
    """
    h = float(dt)
    size = A.shape[0]
    eye = np.eye(size)
    if integrator == "rk4":
        hA = h * A
        S = eye + hA / 2 + hA @ hA / 6 + hA @ hA @ hA / 24
        return S @ A, S @ B
    if integrator == "semi_implicit_euler":
        n = size // 2
        if not (np.allclose(A[:n, :n], 0) and np.allclose(A[:n, n:], np.eye(n)) and np.allclose(B[:n], 0)):
            raise ValueError("semi_implicit_euler: A, B must describe a mechanical system x = (q, q̇)")
        vel_A, vel_B = A[n:], B[n:]  # (q̇⁺ − q̇)/h = vel_A x + vel_B u
        pos_A = eye[n:] + h * vel_A  # (q⁺ − q)/h = q̇⁺
        return np.vstack([pos_A, vel_A]), np.vstack([h * vel_B, vel_B])
    raise ValueError(f"integrator must be 'rk4' or 'semi_implicit_euler', got {integrator!r}")


def held_input_step(
    A: np.ndarray, B: np.ndarray, dt: float, integrator: Integrator = "rk4"
) -> Tuple[np.ndarray, np.ndarray]:
    """x⁺ = Φ x + Γ u of :func:`held_input_increment`: (Φ, Γ) = (I + dt Δ, dt Γ̄)."""
    D, G = held_input_increment(A, B, dt, integrator)
    return np.eye(A.shape[0]) + dt * D, dt * G


def _expm(A: np.ndarray) -> np.ndarray:
    """Matrix exponential (scaling and squaring, Taylor to order 20) for the small blocks here."""
    norm = np.max(np.sum(np.abs(A), axis=1)) if A.size else 0.0
    s = max(0, int(math.ceil(math.log2(norm))) + 1) if norm > 0.5 else 0
    X = A / 2**s
    E, term = np.eye(len(A)), np.eye(len(A))
    for j in range(1, 21):
        term = term @ X / j
        E = E + term
    for _ in range(s):
        E = E @ E
    return E


def _phi1(X: np.ndarray) -> np.ndarray:
    """φ₁(X) = Σ X^k/(k+1)! = ∫₀¹ e^{Xs} ds, the top-right block of exp([[X, I], [0, 0]])."""
    m = len(X)
    Z = np.zeros((2 * m, 2 * m))
    Z[:m, :m], Z[:m, m:] = X, np.eye(m)
    return _expm(Z)[:m, m:]


def zoh_increment(
    A: np.ndarray, B: np.ndarray, dt: float, scale: Optional[np.ndarray] = None
) -> Tuple[np.ndarray, np.ndarray]:
    """Exact zero-order hold of ẋ = A x + B u in increment form: Δ = φ₁(A dt) A, Γ̄ = φ₁(A dt) B.
    scale: a diagonal similarity d (x = d ∘ x̃) in which A is well balanced (the observer chain)."""
    d = np.ones(len(A)) if scale is None else np.asarray(scale, dtype=float)
    As = A * d[None, :] / d[:, None]
    P = _phi1(As * dt)
    return (P @ As) * d[:, None] / d[None, :], (P @ (B / d[:, None])) * d[:, None]


def observer_increment(
    lambdas: Sequence[float], dt: Optional[float], discretization: Discretization = "zoh"
) -> Tuple[np.ndarray, np.ndarray]:
    """One observer channel: continuous (A_L, [b L]) (dt None), or its ZOH / forward-Euler
    discretization in increment form (Δ, [Γ̄_u Γ̄_y]): x̂⁺ = x̂ + dt (Δ x̂ + Γ̄_u u + Γ̄_y y)
    (docs/discrete-equations.md; the kernel's _core.observer_matrices give Φ = I + dt Δ, Γ = dt Γ̄)."""
    L = np.asarray(lambdas, dtype=float)
    m = len(L)
    A = observer_error_matrix(L)
    B = np.zeros((m, 2))
    B[1, 0], B[:, 1] = 1.0, L
    if dt is None or discretization == "euler":
        return A, B
    if discretization != "zoh":
        raise ValueError(f"discretization must be 'zoh' or 'euler', got {discretization!r}")
    c = L[-1] ** (1.0 / m)  # λ₀^(1/m): the chain's coefficients grow like c^(r+1)
    return zoh_increment(A, B, dt, c ** np.arange(m))


@functools.lru_cache(maxsize=256)
def _observer_increment_cached(
    lambdas: Tuple[float, ...], dt: Optional[float], discretization: Discretization
) -> Tuple[np.ndarray, np.ndarray]:
    return observer_increment(lambdas, dt, discretization)  # the same for every rest configuration
