"""Linear analysis of the cascade: where τ_FTC enters through the nominal controller's gains, the
input gain the outer observer assumes (1: ë = w + z) differs from the true one. This module
linearizes the pendulum cascade with a PD+ inner loop and returns the closed-loop poles, so the
admissible mismatch can be read off (docs/reproduction.md, "The three readings").

Linear model (PD+ cancels H q̈_d + g exactly, the nominal model tracks q_d):
    H ë = K_p (r − e) − K_v ė + τ_inj + d,   r, τ_inj = (H w, 0) for injection "reference",
                                                          (0, H w) for injection "torque",
    w = −2ζωₙ ê₂ − ωₙ² e − ẑ₁,   x̂' = A_L x̂ + b u + L e,
    u = w ("ftc_output", eq. 13 read literally) or u = H⁻¹(τ − τ_n) ("applied_torque").
With reference injection the true gain from w to ë is K_p (the observer assumes 1).
"""
from __future__ import annotations

from typing import Dict, Sequence

import numpy as np

from . import _core


def cascade_matrix(kp: float, kv: float, inertia: float, zeta: float = 10.0, omega_n: float = 60.0,
                   lambdas: Sequence[float] = None, injection: str = "reference",
                   observer_input: str = "ftc_output") -> np.ndarray:
    """The continuous closed-loop matrix of the state (e, ė, ê₁, ê₂, ẑ₁ … ẑ_p)."""
    lam = list(lambdas) if lambdas is not None else _core.paper_observer_coefficients(2.0, 10.0, 10.0)
    m = len(lam)
    n = 2 + m
    H = float(inertia)
    w = np.zeros(n)  # w as a row over the state
    w[0] = -omega_n**2
    w[3] = -2 * zeta * omega_n
    w[4] = -1.0
    # ë = (K_p/H)(r − e) − (K_v/H) ė + τ_inj/H  as a row over the state
    edd = np.zeros(n)
    edd[0] = -kp / H
    edd[1] = -kv / H
    if injection == "reference":
        edd += kp * w  # r = H w → (K_p/H) H w
    elif injection == "torque":
        edd += w  # τ_inj = H w → w
    else:
        raise ValueError(f"injection must be 'reference' or 'torque', got {injection!r}")
    if observer_input == "ftc_output":
        u = w
    elif observer_input == "applied_torque":
        u = edd  # H⁻¹(τ − τ_n) is exactly the modelled part of ë in the linear model
    else:
        raise ValueError(f"observer_input must be 'ftc_output' or 'applied_torque', got {observer_input!r}")
    A = np.zeros((n, n))
    A[0, 1] = 1.0
    A[1] = edd
    for r in range(m):
        if r + 1 < m:
            A[2 + r, 2 + r + 1] += 1.0
        A[2 + r, 0] += lam[r]
        A[2 + r, 2] -= lam[r]
    A[3] += u
    return A


def cascade_poles(*args, **kwargs) -> np.ndarray:
    return np.linalg.eigvals(cascade_matrix(*args, **kwargs))


def stable_kp_range(kv_over_kp: float = 0.5, inertia: float = 0.0079068, kp_grid=None, **kw) -> Dict[str, float]:
    """Scan K_p (with K_v = kv_over_kp·K_p) and report the stable interval containing the
    smallest stable K_p of the grid, and the slowest pole at the paper's K_p = 100."""
    grid = np.asarray(kp_grid if kp_grid is not None else np.logspace(-2, 5, 400))
    stable = np.array([np.max(cascade_poles(k, kv_over_kp * k, inertia, **kw).real) < 0 for k in grid])
    out = {"kp_min_stable": float(grid[stable][0]) if stable.any() else None,
           "kp_max_stable": None, "all_stable_on_grid": bool(stable.all())}
    if stable.any():
        first = int(np.argmax(stable))
        last = first
        while last + 1 < len(grid) and stable[last + 1]:
            last += 1
        out["kp_max_stable"] = float(grid[last]) if last + 1 < len(grid) else None  # None: up to the grid's end
    return out


def sampled_cascade_matrix(dt: float, kp: float, kv: float, inertia: float, zeta: float = 10.0,
                           omega_n: float = 60.0, lambdas: Sequence[float] = None, injection: str = "reference",
                           observer_input: str = "ftc_output", discretization: str = "zoh") -> np.ndarray:
    """The same loop as the kernel runs it: plant under a zero-order-held input, controller and
    observer at the sample instants (predictor form). Stable iff the spectral radius is < 1."""
    from scipy.linalg import expm

    lam = list(lambdas) if lambdas is not None else _core.paper_observer_coefficients(2.0, 10.0, 10.0)
    m = len(lam)
    n = 2 + m
    H = float(inertia)
    obs = _core.observer_matrices(lam, dt, discretization)
    Phi, Gu, Gy = np.asarray(obs["phi"]), np.asarray(obs["gamma_u"]), np.asarray(obs["gamma_y"])
    w = np.zeros(n)
    w[0] = -omega_n**2
    w[3] = -2 * zeta * omega_n
    w[4] = -1.0
    if injection not in ("reference", "torque"):
        raise ValueError(f"injection must be 'reference' or 'torque', got {injection!r}")
    gain = kp if injection == "reference" else 1.0  # ë = … + gain·w
    Ap = np.array([[0.0, 1.0], [-kp / H, -kv / H]])
    M = np.zeros((3, 3))
    M[:2, :2], M[1, 2] = Ap * dt, dt
    E = expm(M)
    Ad, bd = E[:2, :2], E[:2, 2]  # ZOH of the plant with the held acceleration input gain·w_k
    if observer_input == "ftc_output":
        u = w
    elif observer_input == "applied_torque":
        u = np.zeros(n)
        u[0], u[1] = -kp / H, -kv / H
        u = u + gain * w
    else:
        raise ValueError(f"observer_input must be 'ftc_output' or 'applied_torque', got {observer_input!r}")
    A = np.zeros((n, n))
    A[:2, :2] = Ad
    A[:2] += np.outer(bd, gain * w)
    A[2:, 2:] = Phi
    A[2:] += np.outer(Gu, u)
    A[2:, 0] += Gy
    return A


def sampled_spectral_radius(*args, **kwargs) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(sampled_cascade_matrix(*args, **kwargs)))))
