"""Linear analysis of the cascade FTC loop (docs/reproduction.md, "The three readings").

Two models, named for what they model:

``continuous_cascade_*`` — the continuous-time error loop on a 1-DOF plant H q̈ = τ with a PD+
inner loop, the nominal model assumed to track q_d exactly (PD+ cancels H q̈_d + g):
    H ë = K_p (r − e) − K_v ė + τ_inj,   r, τ_inj = (H w, 0) for injection "reference",
                                                      (0, H w) for injection "torque",
    w = −2ζωₙ ê₂ − ωₙ² e − ẑ₁,   x̂' = A_L x̂ + b u + L e,
    u = w ("ftc_output", eq. 13 read literally) or u = H⁻¹(τ − τ_n) ("applied_torque").
With reference injection the true gain from w to ë is K_p (the observer assumes 1). These poles
say what the readings of eqs. (12)–(13) do for an infinitely fast controller.

``sampled_*`` — the whole loop as the kernel runs it (docs/discrete-equations.md): the plant,
linearized at rest, integrated over each step by the kernel's integrator (RK4 or semi-implicit
Euler) with the torque held; the inner controller (PD+, GPI or computed torque) computing that torque from the
sample at t_k; the nominal model, a second sampled copy of that loop; the FTC observer (and the
inner GPI observers) discretized by ZOH or forward Euler as the kernel does (A_L is the kernel's,
``_core.observer_matrices``; its increment form is computed here), in predictor form; the optional prefilter. One
tick is the linear map X_{k+1} = M X_k = X_k + dt·D X_k of the stacked state; the loop is stable
iff the spectral radius of M is < 1 (read from the eigenvalues of D, exact for any dt).

``continuous_loop_matrix`` is the same whole loop in continuous time (every block continuous).

Not modelled (the analysis is linear): saturation, Coulomb friction, the motion along the
trajectory (each linearization is at rest at one configuration), measurement noise.

:func:`linearize` gives the sampled loop of any Scenario (built-in or URDF plant) as a discrete
state-space model (A, B, C, D) from the actuator fault to e = q − q_d and the plant's torque
(:class:`Linearization`, ``to_control()`` for python-control; docs/analysis.md).

The scenario-level functions (:func:`sampled_stability`, :func:`check_sampled_stability`,
:func:`check_ftc_reading`) linearize a Scenario at rest at a few configurations of its reference
(and, with a parameter fault, for the faulty plant too) and warn with
:class:`SampledInstabilityWarning` / :class:`UnstableReadingWarning`.
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from .config import (
    ComputedTorque,
    Discretization,
    Ftc,
    FtcObserverInput,
    GpiController,
    Injection,
    Integrator,
    Nominal,
    ObserverDesign,
    ParameterFault,
    PdPlus,
    Pendulum,
    PlanarArm,
    Urdf,
    Scenario,
    VectorLike,
)

Plant = Union[Pendulum, PlanarArm, Urdf]


class LoopInstabilityWarning(RuntimeWarning):
    """The linear analysis predicts that a configured loop is unstable."""


class SampledInstabilityWarning(LoopInstabilityWarning):
    """The loop sampled at the chosen dt is unstable: spectral radius ≥ 1.

    Attributes: dt, radius, stable_dt (the largest dt ≤ dt found stable, None if none).
    """

    def __init__(
        self, message: str, dt: float = math.nan, radius: float = math.nan, stable_dt: Optional[float] = None
    ) -> None:
        super().__init__(message)
        self.dt, self.radius, self.stable_dt = dt, radius, stable_dt


class UnstableReadingWarning(LoopInstabilityWarning):
    """A non-default reading of eqs. (12)–(13) (``ftc.injection``, ``ftc.observer_input``) gives a
    loop that the linear analysis predicts unstable, in continuous time or sampled."""


# ============================================================================ continuous error loop
def _paper_lambdas() -> List[float]:
    return list(_core.FtcConfig().lambdas[0])  # the kernel's default observer, the paper's §4.3 design


@functools.lru_cache(maxsize=256)
def _kernel_observer(lambdas: tuple, dt: float, discretization: Discretization) -> dict:
    """The kernel's observer of one channel (_core.observer_matrices): phi, gamma_u, gamma_y,
    error_matrix, spectral_radius. ValueError for gains the kernel refuses (not Hurwitz, p ∉ 1..6)."""
    return _core.observer_matrices(list(lambdas), dt, discretization)


def observer_error_matrix(lambdas: Union[Sequence[float], np.ndarray]) -> np.ndarray:
    """A_L = S − L cᵀ of one observer channel (x̂' = A_L x̂ + b u + L y), the kernel's error_matrix.
    It is the same for every dt and discretization: read at dt = 1 with forward Euler (no matrix
    exponential)."""
    return np.array(_kernel_observer(tuple(float(v) for v in lambdas), 1.0, "euler")["error_matrix"])


def continuous_cascade_matrix(
    kp: float,
    kv: float,
    inertia: float,
    zeta: float = 10.0,
    omega_n: float = 60.0,
    lambdas: Optional[Sequence[float]] = None,
    injection: Injection = "reference",
    observer_input: FtcObserverInput = "ftc_output",
) -> np.ndarray:
    """The continuous-time error loop (module docstring): the matrix of the state
    (e, ė, ê₁, ê₂, ẑ₁ … ẑ_p) of the FTC around a continuous PD+ on H q̈ = τ."""
    lam = list(lambdas) if lambdas is not None else _paper_lambdas()
    m = len(lam)
    n = 2 + m
    H = float(inertia)
    w = np.zeros(n)  # w as a row over the state
    w[0] = -(omega_n**2)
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
    A[2:, 2:] = observer_error_matrix(lam)  # x̂' = A_L x̂ + b u + L e
    A[2:, 0] = lam
    A[3] += u
    return A


def continuous_cascade_poles(
    kp: float,
    kv: float,
    inertia: float,
    zeta: float = 10.0,
    omega_n: float = 60.0,
    lambdas: Optional[Sequence[float]] = None,
    injection: Injection = "reference",
    observer_input: FtcObserverInput = "ftc_output",
) -> np.ndarray:
    """Poles [rad/s] of the continuous-time error loop (:func:`continuous_cascade_matrix`)."""
    return np.linalg.eigvals(
        continuous_cascade_matrix(kp, kv, inertia, zeta, omega_n, lambdas, injection, observer_input)
    )


def continuous_stable_kp_range(
    kv_over_kp: float = 0.5, inertia: float = 0.0079068, kp_grid: Optional[Sequence[float]] = None, **loop: Any
) -> Dict[str, Optional[float]]:
    """Scan K_p (with K_v = kv_over_kp·K_p) over the continuous-time error loop and report the
    stable interval containing the smallest stable K_p of the grid. ``loop``: the keyword
    arguments of :func:`continuous_cascade_poles` (zeta, omega_n, lambdas, injection, observer_input)."""
    grid = np.asarray(kp_grid if kp_grid is not None else np.logspace(-2, 5, 400))
    stable = np.array([np.max(continuous_cascade_poles(k, kv_over_kp * k, inertia, **loop).real) < 0 for k in grid])
    out = {
        "kp_min_stable": float(grid[stable][0]) if stable.any() else None,
        "kp_max_stable": None,
        "all_stable_on_grid": bool(stable.all()),
    }
    if stable.any():
        first = int(np.argmax(stable))
        last = first
        while last + 1 < len(grid) and stable[last + 1]:
            last += 1
        out["kp_max_stable"] = float(grid[last]) if last + 1 < len(grid) else None  # None: up to the grid's end
    return out


# ============================================================================ the plant, linearized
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
    from .dynamics import gravity, inertia

    h, eye = 1e-6, np.eye(len(q))
    dg = np.column_stack([(gravity(model, q + h * e) - gravity(model, q - h * e)) / (2 * h) for e in eye])
    dH = tuple((inertia(model, q + h * e) - inertia(model, q - h * e)) / (2 * h) for e in eye)
    return RestLinearization(inertia(model, q), dg, np.diag(damping), gravity(model, q), dH)


# ============================================================================ held-input integrators
# Each discrete block is kept in increment form x⁺ = x + dt (Δ x + Γ̄ u): the tick map is
# M = I + dt·D, and its eigenvalues z = 1 + dt μ are read from those μ of D, which stay accurate
# for any dt (forming I + dt·D would round away a slow mode for a small dt).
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


# ============================================================================ the whole loop
def _per_channel(values: VectorLike, n: int) -> np.ndarray:
    v = np.asarray(values, dtype=float).ravel()
    return np.broadcast_to(v, (n,)).copy()


class _Loop:
    """The stacked state of the cascade and the linear maps of one tick (or of d/dt)."""

    def __init__(self, n: int) -> None:
        self.blocks: Dict[str, Tuple[int, int]] = {}
        self.n, self.size = n, 0

    def add(self, name: str, size: int) -> None:
        self.blocks[name] = (self.size, size)
        self.size += size

    def pick(self, name: str, index: Optional[Sequence[int]] = None) -> np.ndarray:
        """Rows selecting a block (or some of its entries) from the stacked state."""
        start, size = self.blocks[name]
        idx = range(size) if index is None else index
        P = np.zeros((len(idx), self.size))
        for r, i in enumerate(idx):
            P[r, start + i] = 1.0
        return P

    def component(self, name: str, j: int, m: int) -> np.ndarray:
        """Entry j of every channel of an observer block of m states per channel."""
        return self.pick(name, [i * m + j for i in range(self.n)])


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


def _observer_blocks(
    design: ObserverDesign, n: int, dt: Optional[float], discretization: Discretization
) -> Tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Block-diagonal (Δ, Γ̄_u, Γ̄_y) over the channels (continuous A_L, b, L when dt is None)."""
    lam = design.lambdas
    m = len(lam[0])
    F, Gu, Gy = np.zeros((n * m, n * m)), np.zeros((n * m, n)), np.zeros((n * m, n))
    for i in range(n):
        A, B = _observer_increment_cached(tuple(lam[i] if len(lam) > 1 else lam[0]), dt, discretization)
        s = slice(i * m, (i + 1) * m)
        F[s, s], Gu[s, i], Gy[s, i] = A, B[:, 0], B[:, 1]
    return F, Gu, Gy, m


def _prefilter_blocks(ftc: Ftc, n: int, dt: Optional[float]) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The FTC prefilter per channel: continuous (A, B) or ZOH (Δ, Γ̄) (prefilter.hpp), output C."""
    w, order = ftc.prefilter_cutoff, ftc.prefilter_order
    if order == 1:
        A, B = np.array([[-w]]), np.array([[w]])
    else:
        A, B = np.array([[0.0, 1.0], [-w * w, -2 * ftc.prefilter_damping * w]]), np.array([[0.0], [w * w]])
    if dt is not None:
        A, B = zoh_increment(A, B, dt)
    C = np.zeros((1, order))
    C[0, 0] = 1.0
    k = np.eye(n)
    return np.kron(k, A), np.kron(k, B), np.kron(k, C)


def _mechanical(lin: RestLinearization, dt: Optional[float], integrator: Integrator) -> Tuple[np.ndarray, np.ndarray]:
    """The plant at rest, x = (δq, δq̇), input δτ: continuous (A, B) or one held-input step (Δ, Γ̄)."""
    n = lin.dof
    Hinv = np.linalg.inv(lin.inertia)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Hinv @ lin.stiffness, -Hinv @ lin.damping]])
    B = np.vstack([np.zeros((n, n)), Hinv])
    return (A, B) if dt is None else held_input_increment(A, B, dt, integrator)


def _build_loop(
    plant: RestLinearization,
    model: RestLinearization,
    nominal: Nominal,
    ftc: Optional[Ftc],
    dt: Optional[float],
    integrator: Integrator = "rk4",
    nominal_integrator: Optional[Integrator] = None,
) -> np.ndarray:
    with np.errstate(over="ignore", invalid="ignore"):  # a step that overflows gives inf: unstable
        return _loop_matrix(plant, model, nominal, ftc, dt, integrator, nominal_integrator)


def _loop_matrix(
    plant: RestLinearization,
    model: RestLinearization,
    nominal: Nominal,
    ftc: Optional[Ftc],
    dt: Optional[float],
    integrator: Integrator,
    nominal_integrator: Optional[Integrator] = None,
) -> np.ndarray:
    """D with X_{k+1} = X_k + dt D X_k (dt given) or Ẋ = D X (dt None) for the stacked state
    (q, q̇ | inner GPI observer | q_n, q̇_n | nominal GPI observer | FTC observer | prefilter),
    each block present only where the configuration has it (docs/discrete-equations.md). The
    plant steps with `integrator`, the nominal model with `nominal_integrator` (None: the same)."""
    return _loop_parts(plant, model, nominal, ftc, dt, integrator, nominal_integrator).D


@dataclass(frozen=True)
class _LoopParts:
    """One tick of the loop with its actuator-fault input f (added to the plant's torque,
    faulty_plant.hpp): X_{k+1} = X_k + dt (D X_k + G f_k); the applied torque τ_k = T X_k."""

    D: np.ndarray
    G: np.ndarray
    T: np.ndarray
    loop: "_Loop"


def _loop_parts(
    plant: RestLinearization,
    model: RestLinearization,
    nominal: Nominal,
    ftc: Optional[Ftc],
    dt: Optional[float],
    integrator: Integrator,
    nominal_integrator: Optional[Integrator] = None,
) -> _LoopParts:
    """The loop of :func:`_loop_matrix`, with the fault input G and the torque rows T."""
    n = plant.dof
    gpi = isinstance(nominal, GpiController)
    if not isinstance(nominal, (PdPlus, GpiController, ComputedTorque)):
        raise ValueError(f"nominal must be PdPlus, GpiController or ComputedTorque, got {nominal!r}")
    ftc = ftc.around(nominal) if ftc is not None else None  # its fields left at None: the nominal's
    loop = _Loop(n)
    loop.add("x", 2 * n)
    if isinstance(nominal, GpiController):  # gpi
        Fg, Gug, Gyg, mg = _observer_blocks(nominal.observer, n, dt, nominal.discretization)
        loop.add("inner_obs", n * mg)
    if ftc is not None:
        loop.add("x_n", 2 * n)
        if gpi:
            loop.add("nominal_obs", n * mg)
        assert ftc.observer is not None  # around() fills it in
        Ff, Guf, Gyf, mf = _observer_blocks(ftc.observer, n, dt, ftc.discretization)
        loop.add("ftc_obs", n * mf)
        if ftc.prefilter_order:
            loop.add("prefilter", n * ftc.prefilter_order)
    M = np.zeros((loop.size, loop.size))

    def rows(name: str) -> slice:
        start, size = loop.blocks[name]
        return slice(start, start + size)

    def inner_torque(x_name: str, obs_name: str, shift: np.ndarray, rest: RestLinearization) -> np.ndarray:
        """The inner (nominal) controller at this tick as rows over the state; a GPI controller's
        observer update goes into M. shift: the reference offset (τ_FTC for eq. 12); rest: the
        loop's plant (its gravity sets the torque that holds it at rest)."""
        pos, vel = loop.pick(x_name, range(n)), loop.pick(x_name, range(n, 2 * n))
        if isinstance(nominal, PdPlus):  # eq. (21) at rest: K_p (r − q) − K_v q̇ + g_n(q)
            kp, kv = np.diag(_per_channel(nominal.kp, n)), np.diag(_per_channel(nominal.kv, n))
            return kp @ (shift - pos) - kv @ vel + model.stiffness @ pos
        if isinstance(nominal, ComputedTorque):  # at rest: H_n (K_p (r − q) − K_v q̇) + g_n(q) [+ D_n q̇]
            kp, kv = np.diag(_per_channel(nominal.kp, n)), np.diag(_per_channel(nominal.kv, n))
            tau = model.inertia @ (kp @ (shift - pos) - kv @ vel) + model.stiffness @ pos
            return tau + model.damping @ vel if nominal.compensate_friction else tau
        zeta, wn = _per_channel(nominal.zeta, n), _per_channel(nominal.omega_n, n)
        e_in = pos - shift
        v = (
            -np.diag(2 * zeta * wn) @ loop.component(obs_name, 1, mg)
            - np.diag(wn**2) @ e_in
            - loop.component(obs_name, 2, mg)
        )  # eq. (3)
        M[rows(obs_name)] = Fg @ loop.pick(obs_name) + Gug @ v + Gyg @ e_in
        v_rest = np.linalg.solve(model.inertia, rest.gravity)  # v* holding the plant at rest
        dH = sum(np.outer(model.inertia_gradient[j] @ v_rest, np.eye(n)[j]) for j in range(n))
        return model.inertia @ v + dH @ pos  # τ = H(q) v, linearized

    G = np.zeros((loop.size, n))

    def advance(x_name: str, lin: RestLinearization, tau: np.ndarray) -> None:
        A, B = _mechanical(lin, dt, nominal_integrator if x_name == "x_n" and nominal_integrator else integrator)
        M[rows(x_name)] = A @ loop.pick(x_name) + B @ tau
        if x_name == "x":  # the plant receives τ + f_a (the nominal model no fault)
            G[rows(x_name)] = B

    zero_shift = np.zeros((n, loop.size))
    if ftc is None:
        tau = inner_torque("x", "inner_obs", zero_shift, plant)
        advance("x", plant, tau)
    else:
        tau_n = inner_torque("x_n", "nominal_obs", zero_shift, model)  # the nominal model's own loop
        advance("x_n", model, tau_n)
        e = loop.pick("x", range(n)) - loop.pick("x_n", range(n))  # eq. (11)
        if ftc.prefilter_order:
            Pf, Gf, Cf = _prefilter_blocks(ftc, n, dt)
            M[rows("prefilter")] = Pf @ loop.pick("prefilter") + Gf @ e
            if dt is None:
                e = Cf @ loop.pick("prefilter")
            else:  # updated with this tick's input before its output is read
                e = Cf @ (loop.pick("prefilter") + dt * M[rows("prefilter")])
        zeta, wn = _per_channel(ftc.zeta, n), _per_channel(ftc.omega_n, n)
        w = (
            -np.diag(2 * zeta * wn) @ loop.component("ftc_obs", 1, mf)
            - np.diag(wn**2) @ e
            - loop.component("ftc_obs", 2, mf)
        )  # eq. (13)
        tau_ftc = model.inertia @ w
        if ftc.injection == "reference":  # eq. (12)
            tau = inner_torque("x", "inner_obs", tau_ftc, plant)
        else:
            tau = inner_torque("x", "inner_obs", zero_shift, plant) + tau_ftc
        u = w if ftc.observer_input == "ftc_output" else np.linalg.solve(model.inertia, tau - tau_n)
        M[rows("ftc_obs")] = Ff @ loop.pick("ftc_obs") + Guf @ u + Gyf @ e
        advance("x", plant, tau)
    return _LoopParts(M, G, tau, loop)


def spectral_radius(M: np.ndarray) -> float:
    """max |eigenvalue| of a matrix (inf if it has non-finite entries: the map overflows)."""
    if not np.all(np.isfinite(M)):
        return math.inf
    return float(np.max(np.abs(np.linalg.eigvals(M))))


def sampled_growth_rate(D: np.ndarray, dt: float) -> float:
    """log ρ(I + dt D) / dt [1/s]: < 0 iff the tick map M = I + dt D is stable. From the
    eigenvalues μ of D, |1 + dt μ|² = 1 + dt (2 Re μ + dt |μ|²), which stays exact for a small dt.
    inf when D has non-finite entries (the step overflows)."""
    if not np.all(np.isfinite(D)):
        return math.inf
    return _growth(np.linalg.eigvals(D), dt)


def _growth(mu: np.ndarray, dt: float) -> float:
    if len(mu) == 0:
        return -math.inf
    s = float(np.max(2 * mu.real + dt * np.abs(mu) ** 2))
    return math.log1p(dt * s) / (2 * dt) if dt * s > -1.0 else -math.inf


def neutral_tolerance(X: np.ndarray) -> float:
    """|λ| below which an eigenvalue of X cannot be told from 0 in double precision: rounding of
    size ε·n·max|X| moves a zero eigenvalue of a Jordan block of up to 3 by (ε n max|X|)^(1/3)."""
    return float((np.finfo(float).eps * len(X) * np.abs(X).max()) ** (1.0 / 3.0))


def _split_neutral(X: np.ndarray) -> Tuple[np.ndarray, int]:
    """The eigenvalues of X that are not at 0 (to neutral_tolerance), and how many are."""
    ev = np.linalg.eigvals(X)
    neutral = np.abs(ev) < neutral_tolerance(X)
    return ev[~neutral], int(neutral.sum())


def sampled_loop_increment(
    dt: float,
    plant: RestLinearization,
    nominal: Nominal,
    ftc: Optional[Ftc] = None,
    model: Optional[RestLinearization] = None,
    integrator: Integrator = "rk4",
) -> np.ndarray:
    """D of one tick of the sampled loop as the kernel runs it (module docstring):
    X_{k+1} = X_k + dt D X_k.

    plant, model: the true plant and the nominal model linearized at rest (model defaults to the
    plant); nominal: a PdPlus, GpiController or ComputedTorque; ftc: an Ftc, or None for the nominal loop alone.
    """
    dt = _positive_dt(dt)
    return _build_loop(plant, model if model is not None else plant, nominal, ftc, dt, integrator)


def sampled_loop_matrix(
    dt: float,
    plant: RestLinearization,
    nominal: Nominal,
    ftc: Optional[Ftc] = None,
    model: Optional[RestLinearization] = None,
    integrator: Integrator = "rk4",
) -> np.ndarray:
    """M = I + dt D of :func:`sampled_loop_increment`: one tick, X_{k+1} = M X_k."""
    D = sampled_loop_increment(dt, plant, nominal, ftc, model, integrator)
    return np.eye(len(D)) + dt * D


def sampled_loop_radius(
    dt: float,
    plant: RestLinearization,
    nominal: Nominal,
    ftc: Optional[Ftc] = None,
    model: Optional[RestLinearization] = None,
    integrator: Integrator = "rk4",
) -> float:
    """Spectral radius of :func:`sampled_loop_matrix` (computed as exp(dt·sampled_growth_rate))."""
    dt = _positive_dt(dt)
    return math.exp(dt * sampled_growth_rate(sampled_loop_increment(dt, plant, nominal, ftc, model, integrator), dt))


def continuous_loop_matrix(
    plant: RestLinearization, nominal: Nominal, ftc: Optional[Ftc] = None, model: Optional[RestLinearization] = None
) -> np.ndarray:
    """The same loop as :func:`sampled_loop_matrix` with every block in continuous time, Ẋ = A X."""
    return _build_loop(plant, model if model is not None else plant, nominal, ftc, None)


def _positive_dt(dt: Any) -> float:
    try:
        v = float(dt)
    except (TypeError, ValueError):
        raise ValueError(f"dt must be a number, got {dt!r}") from None
    if not (v > 0 and math.isfinite(v)):
        raise ValueError(f"dt must be positive and finite, got {dt!r}")
    return v


# ============================================================================ 1-DOF, paper-style entry points
def _ftc_of(
    zeta: VectorLike,
    omega_n: VectorLike,
    lambdas: Optional[Sequence[float]],
    injection: Injection,
    observer_input: FtcObserverInput,
    discretization: Discretization,
) -> Ftc:
    observer = ObserverDesign(tuple(lambdas)) if lambdas is not None else ObserverDesign.paper()
    return Ftc(
        zeta=zeta,
        omega_n=omega_n,
        observer=observer,
        injection=injection,
        observer_input=observer_input,
        discretization=discretization,
    )


def sampled_cascade_matrix(
    dt: float,
    kp: float,
    kv: float,
    inertia: float,
    zeta: float = 10.0,
    omega_n: float = 60.0,
    lambdas: Optional[Sequence[float]] = None,
    injection: Injection = "reference",
    observer_input: FtcObserverInput = "ftc_output",
    discretization: Discretization = "zoh",
    integrator: Integrator = "rk4",
) -> np.ndarray:
    """One tick of FTC(PD+) on H q̈ = τ as the kernel samples it: the plant and the nominal model
    each integrated over dt with the PD+ torque of t_k held, the FTC observer with the kernel's
    discretization, the tick order of docs/discrete-equations.md. Stable iff its spectral radius < 1."""
    lin = RestLinearization.double_integrator(inertia)
    ftc = _ftc_of(zeta, omega_n, lambdas, injection, observer_input, discretization)
    return sampled_loop_matrix(dt, lin, PdPlus(kp, kv), ftc, integrator=integrator)


def sampled_spectral_radius(
    dt: float,
    kp: float,
    kv: float,
    inertia: float,
    zeta: float = 10.0,
    omega_n: float = 60.0,
    lambdas: Optional[Sequence[float]] = None,
    injection: Injection = "reference",
    observer_input: FtcObserverInput = "ftc_output",
    discretization: Discretization = "zoh",
    integrator: Integrator = "rk4",
) -> float:
    """Spectral radius of :func:`sampled_cascade_matrix` (FTC(PD+) on H q̈ = τ as the kernel samples it)."""
    lin = RestLinearization.double_integrator(inertia)
    ftc = _ftc_of(zeta, omega_n, lambdas, injection, observer_input, discretization)
    return sampled_loop_radius(dt, lin, PdPlus(kp, kv), ftc, integrator=integrator)


def sampled_pd_plus_radius(dt: float, kp: float, kv: float, inertia: float, integrator: Integrator = "rk4") -> float:
    """Spectral radius of the PD+ loop alone on H q̈ = τ, torque of t_k held over the step."""
    lin = RestLinearization.double_integrator(inertia)
    return sampled_loop_radius(dt, lin, PdPlus(kp, kv), None, integrator=integrator)


def sampled_gpi_radius(
    dt: float,
    inertia: float,
    zeta: float = 10.0,
    omega_n: float = 60.0,
    lambdas: Optional[Sequence[float]] = None,
    discretization: Discretization = "zoh",
    integrator: Integrator = "rk4",
) -> float:
    """Spectral radius of the GPI loop alone (eq. 3) on H q̈ = τ as the kernel samples it."""
    lin = RestLinearization.double_integrator(inertia)
    observer = ObserverDesign(tuple(lambdas)) if lambdas is not None else ObserverDesign.paper()
    gpi = GpiController(zeta=zeta, omega_n=omega_n, observer=observer, discretization=discretization)
    return sampled_loop_radius(dt, lin, gpi, None, integrator=integrator)


def largest_stable_dt(
    is_stable: Callable[[float], bool], dt: float, lowest: Optional[float] = None, rtol: float = 1e-4
) -> Optional[float]:
    """The largest step ≤ dt at which is_stable(step): steps down from dt by factors of 0.8 to the
    first stable step (not below ``lowest``, default dt/10⁴), then bisects to relative precision
    rtol. None when no step tried in [lowest, dt] is stable."""
    dt = _positive_dt(dt)
    lowest = dt * 1e-4 if lowest is None else _positive_dt(lowest)
    if is_stable(dt):
        return dt
    hi, lo = dt, dt * 0.8
    while not is_stable(lo):
        hi, lo = lo, lo * 0.8
        if lo < lowest:
            return None
    while hi - lo > rtol * lo:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if is_stable(mid) else (lo, mid)
    return lo


# ============================================================================ scenarios
REST_POINTS = 9  # configurations of the reference at which a scenario is linearized
STABLE_DT_SEARCH = 1e-4  # largest_stable_dt looks down to dt·STABLE_DT_SEARCH


@dataclass(frozen=True)
class LoopStability:
    """The linear analysis of one scenario at its dt (the worst over its rest configurations)."""

    dt: float
    radius: float  # spectral radius of the sampled loop's tick map (1 with neutral modes)
    growth_rate: float  # log ρ / dt [1/s] over the modes that are not neutral: < 0 iff they decay
    abscissa: float  # largest real part of the continuous-time poles that are not neutral [1/s]
    neutral_modes: int  # modes at z = 1 (s = 0) to rounding: redundant states that neither grow nor decay
    stable_dt: Optional[float]  # the largest dt ≤ dt found stable (dt itself when stable), None if none
    observer_radii: Tuple[Tuple[str, float], ...]  # forward-Euler observers alone: (which, radius)

    @property
    def sampled_stable(self) -> bool:
        """No mode of the sampled loop grows (neutral modes, if any, neither grow nor decay)."""
        return self.growth_rate < 0.0

    @property
    def continuous_stable(self) -> bool:
        """No mode of the continuous-time loop grows (neutral modes aside)."""
        return self.abscissa < 0.0


def _rest_configurations(trajectory: Any, duration: float, dof: int) -> List[np.ndarray]:
    t = np.linspace(0.0, duration, REST_POINTS)
    q, _, _ = trajectory.sample(t, dof)
    unique: Dict[tuple, np.ndarray] = {}
    for row in np.asarray(q, dtype=float):
        unique.setdefault(tuple(np.round(row, 12)), row)
    return list(unique.values())


def _plants(plant: Plant, parameter_fault: Optional[ParameterFault], duration: float) -> Iterator[Plant]:
    yield plant
    if parameter_fault is not None and parameter_fault.onset < duration:
        yield parameter_fault.faulty(plant)  # by the plant's own parameter API (a URDF robot's are named)


def _finite_linearization(model: Plant, q: np.ndarray) -> RestLinearization:
    lin = linearize_at_rest(model, q)
    parts = (lin.inertia, lin.stiffness, lin.damping, lin.gravity, *lin.inertia_gradient)
    if not all(np.all(np.isfinite(a)) for a in parts) or not np.linalg.cond(lin.inertia) < 1e15:
        raise ValueError(f"the linear analysis needs a finite model with an invertible inertia, got {model!r}")
    return lin


@functools.lru_cache(maxsize=512)
def _stability(
    plant: Plant,
    model: Plant,
    nominal: Nominal,
    ftc: Optional[Ftc],
    dt: float,
    integrator: Integrator,
    trajectory: Any,
    duration: float,
    parameter_fault: Optional[ParameterFault],
    nominal_integrator: Optional[Integrator] = None,
) -> LoopStability:
    configs = _rest_configurations(trajectory, duration, plant.dof)
    pairs = [
        (_finite_linearization(p, q), _finite_linearization(model, q))
        for p in _plants(plant, parameter_fault, duration)
        for q in configs
    ]

    def sampled(step: float) -> Tuple[float, int]:
        """Growth rate of the modes that are not neutral, and the neutral ones, worst configuration."""
        g, neutral = -math.inf, 0
        for p, m in pairs:
            D = _build_loop(p, m, nominal, ftc, step, integrator, nominal_integrator)
            if not np.all(np.isfinite(D)):
                return math.inf, 0
            mu, k = _split_neutral(D)
            g, neutral = max(g, _growth(mu, step)), max(neutral, k)
        return g, neutral

    g, neutral = sampled(dt)
    abscissa = -math.inf
    for p, m in pairs:
        ev, _ = _split_neutral(_build_loop(p, m, nominal, ftc, None))
        abscissa = max(abscissa, float(np.max(ev.real)) if len(ev) else -math.inf)
    if math.isnan(g) or math.isnan(abscissa):
        raise ValueError("the linear analysis of this loop is not finite (gains or model out of range)")
    stable_dt = largest_stable_dt(lambda step: sampled(step)[0] < 0.0, dt, lowest=dt * STABLE_DT_SEARCH)
    radii = []
    for where, block in (("nominal", nominal), ("ftc", ftc)):
        if isinstance(block, (GpiController, Ftc)) and block.discretization == "euler":  # the observers
            assert block.observer is not None  # the Ftc around() the nominal
            for ch in block.observer.lambdas:  # ρ(Φ) of the kernel's Euler observer, Φ = I + dt A_L
                radii.append((where, spectral_radius(np.array(_kernel_observer(tuple(ch), dt, "euler")["phi"]))))
    radius = max(math.exp(dt * g), 1.0 if neutral else 0.0)
    return LoopStability(dt, radius, g, abscissa, neutral, stable_dt, tuple(radii))


def sampled_stability(scenario: Scenario) -> LoopStability:
    """The linear analysis of a Scenario's loop at its dt: the sampled loop (as the kernel runs
    it) and the continuous-time loop, linearized at rest at REST_POINTS configurations of the
    reference, for the plant and (with a parameter fault before the end) the faulty plant; the
    worst of them. Cached per configuration (plant, model, controllers, dt, integrators, trajectory,
    duration, parameter fault). ValueError if the model is not finite."""
    s = scenario
    return _stability(
        s.plant,
        s.design_model,
        s.nominal,
        s.ftc,
        s.dt,
        s.integrator,
        s.trajectory,
        s.duration,
        s.parameter_fault,
        s.nominal_model_integrator,
    )


def _analysable(scenario: Scenario) -> Optional[LoopStability]:
    """sampled_stability, or None for a loop the analysis cannot linearize: a non-finite model
    (refused where it is built, and a warning hook must not raise), or a nominal controller it has
    no linearization of (a PythonController)."""
    if not isinstance(scenario.nominal, (PdPlus, GpiController, ComputedTorque)):
        return None
    try:
        return sampled_stability(scenario)
    except (ValueError, ArithmeticError, np.linalg.LinAlgError):
        return None


def _radius_text(st: LoopStability) -> str:
    """ρ to 6 digits, or 1 ± |log ρ| when that would print as 1."""
    if abs(st.radius - 1.0) < 1e-5:
        return f"1 {'+' if st.growth_rate > 0 else '-'} {abs(st.growth_rate) * st.dt:.3g}"
    return f"{st.radius:.6g}"


def _stable_dt_text(st: LoopStability) -> str:
    if st.stable_dt is not None:
        return f"the largest stable dt is about {st.stable_dt:.3g} s"
    why = " (the continuous-time loop is unstable too)" if not st.continuous_stable else ""
    return f"no dt down to {st.dt * STABLE_DT_SEARCH:.3g} s is stable{why}"


def check_sampled_stability(scenario: Scenario, stacklevel: int = 2) -> Optional[LoopStability]:
    """Warn (SampledInstabilityWarning) when the loop of this scenario, sampled at its dt, is
    unstable by the linear analysis (:func:`sampled_stability`). The one check that Controller,
    simulate and sweep make; cached per configuration."""
    st = _analysable(scenario)
    if st is not None and not st.sampled_stable:
        loop = "FTC" if scenario.ftc is not None else "nominal"
        msg = (
            f"the sampled {loop} loop is unstable at dt={st.dt:g} s: the linearized loop as the kernel runs it "
            f"has spectral radius {_radius_text(st)} > 1; {_stable_dt_text(st)}"
        )
        bad = [f"{where}.observer (spectral radius {r:.4g})" for where, r in st.observer_radii if r >= 1.0]
        if bad:
            msg += f"; the forward-Euler observer is unstable at this dt: {', '.join(bad)}, use discretization='zoh'"
        warnings.warn(SampledInstabilityWarning(msg, st.dt, st.radius, st.stable_dt), stacklevel=stacklevel + 1)
    return st


def check_ftc_reading(scenario: Scenario, stacklevel: int = 2) -> Optional[LoopStability]:
    """Warn (UnstableReadingWarning) when a non-default reading of eqs. (12)–(13) —
    ftc.injection='torque' or ftc.observer_input='applied_torque' — gives a loop the linear
    analysis predicts unstable, in continuous time or sampled at the scenario's dt."""
    ftc = scenario.ftc
    if ftc is None or ftc.literal_reading:
        return None
    st = _analysable(scenario)
    if st is None or (st.continuous_stable and st.sampled_stable):
        return st
    options = [
        f"ftc.{k}={getattr(ftc, k)!r}"
        for k, default in (("injection", "reference"), ("observer_input", "ftc_output"))
        if getattr(ftc, k) != default
    ]
    if not st.continuous_stable:
        what = (
            f"unstable in continuous time (a pole with real part {st.abscissa:+.3g} rad/s: the error grows "
            f"like exp({st.abscissa:.3g} t))"
        )
    else:
        what = "stable in continuous time"
    if not st.sampled_stable:
        what += f", unstable sampled at dt={st.dt:g} s (spectral radius {_radius_text(st)}; {_stable_dt_text(st)})"
    else:
        what += f", spectral radius {_radius_text(st)} sampled at dt={st.dt:g} s"
    warnings.warn(
        UnstableReadingWarning(
            f"{' with '.join(options)}: the linear analysis predicts this loop "
            f"{what} (docs/reproduction.md, 'The three readings')"
        ),
        stacklevel=stacklevel + 1,
    )
    return st


# ============================================================================ the readings table
READINGS: Tuple[Tuple[str, Optional[Tuple[Injection, FtcObserverInput]]], ...] = (
    ("PD+ alone", None),
    ("GPI alone", None),
    ("FTC(PD+), literal: τ_FTC into the reference, observer fed H⁻¹τ_FTC (default)", ("reference", "ftc_output")),
    ("FTC(PD+), reference, observer fed H⁻¹(τ_applied − τ_n)", ("reference", "applied_torque")),
    ("FTC(PD+), τ_FTC added as a torque, observer fed H⁻¹τ_FTC", ("torque", "ftc_output")),
    ("FTC(PD+), τ_FTC added as a torque, observer fed H⁻¹(τ_applied − τ_n)", ("torque", "applied_torque")),
)


def readings_table(dt: float = 1e-4, kp: float = 100.0, kv: float = 50.0, inertia: float = 0.0079068) -> List[dict]:
    """For the paper's gains on H q̈ = τ, each loop of READINGS: the slowest pole of the whole
    continuous loop and of the continuous error loop (FTC rows), the sampled spectral radius at dt
    (RK4 plant, ZOH observers, as the kernel runs it) and the largest stable dt below 10 ms."""
    lin = RestLinearization.double_integrator(inertia)
    rows = []
    for name, reading in READINGS:
        if reading is None:
            nominal, ftc, error_loop = (PdPlus(kp, kv) if name.startswith("PD+") else GpiController()), None, None
        else:
            nominal, ftc = PdPlus(kp, kv), Ftc(injection=reading[0], observer_input=reading[1])
            error_loop = continuous_cascade_poles(kp, kv, inertia, injection=reading[0], observer_input=reading[1])

        def stable(step: float, nominal: Nominal = nominal, ftc: Optional[Ftc] = ftc) -> bool:
            return sampled_growth_rate(sampled_loop_increment(step, lin, nominal, ftc), step) < 0.0

        poles = np.linalg.eigvals(continuous_loop_matrix(lin, nominal, ftc))
        rows.append(
            {
                "loop": name,
                "slowest_pole": complex(poles[np.argmax(poles.real)]),
                "slowest_error_loop_pole": None
                if error_loop is None
                else complex(error_loop[np.argmax(error_loop.real)]),
                "radius": sampled_loop_radius(dt, lin, nominal, ftc),
                "largest_stable_dt": largest_stable_dt(stable, 1e-2, lowest=1e-8),
            }
        )
    return rows


def print_readings_table(dt: float = 1e-4) -> None:
    """:func:`readings_table` as the markdown table of docs/reproduction.md."""

    def pole(p: Optional[complex]) -> str:
        return "" if p is None else f"{p.real:+.3g} ± {abs(p.imag):.3g}j" if abs(p.imag) > 1e-9 else f"{p.real:+.3g}"

    print(
        f"| loop | slowest pole, whole loop [1/s] | slowest pole, error loop [1/s] | spectral radius at "
        f"dt = {dt:g} s | largest stable dt [s] |"
    )
    print("|---|---|---|---|---|")
    for r in readings_table(dt):
        sdt = "none" if r["largest_stable_dt"] is None else f"{r['largest_stable_dt']:.3g}"
        print(
            f"| {r['loop']} | {pole(r['slowest_pole'])} | {pole(r['slowest_error_loop_pole'])} | "
            f"{r['radius']:.6f} | {sdt} |"
        )


# ============================================================================ a scenario's loop, linearized
@dataclass(frozen=True, eq=False)
class Linearization:
    """The sampled loop of a Scenario linearized at one operating point (:func:`linearize`):
    X_{k+1} = A X_k + B f_k, y_k = C X_k + D f_k, one tick of dt.

    f: the actuator fault per joint, additive at the plant's input (eq. 8, faulty_plant.hpp:
    τ_p = sat(τ) + f_a + Δd; a disturbance Δd enters the same way). y: e = q − q_d per joint,
    then the torque the plant receives τ_p = τ + f (``Result.tracking_error``,
    ``Result.tau_plant``); the controller's torque is τ_p − f. X, y: the deviations from the
    operating point (y's torques from τ*, the torque that holds the plant at q*); X is the stacked
    loop state, named by ``state_names``.

    spectral_radius: max |eig A| (1 to rounding with neutral modes, which neither grow nor decay;
    ``neutral_modes`` counts them); stable: no other mode grows. continuous_poles: log(eig A)/dt
    [1/s], the continuous-time equivalents. at, q: the time of the operating point and q_d(at).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float
    at: float
    q: np.ndarray
    spectral_radius: float
    continuous_poles: np.ndarray
    neutral_modes: int
    stable: bool
    state_names: Tuple[str, ...]
    input_names: Tuple[str, ...]
    output_names: Tuple[str, ...]

    def step_response(self, magnitude: VectorLike, duration: float) -> Tuple[np.ndarray, np.ndarray]:
        """The linear prediction of a step fault f = magnitude (per joint, or one for all) from
        t = 0 on the loop at rest: t (k,) and y (k, outputs), y_k = C X_k + D f at t_k = k dt,
        what ``simulate`` records at tick k (tracking_error, tau_plant)."""
        n = self.B.shape[1]
        try:
            f = np.broadcast_to(np.asarray(magnitude, dtype=float).ravel(), (n,))
        except (TypeError, ValueError):
            raise ValueError(f"magnitude must be one number or {n} (one per joint), got {magnitude!r}") from None
        if not np.all(np.isfinite(f)):
            raise ValueError(f"magnitude must be finite, got {magnitude!r}")
        if isinstance(duration, bool) or not isinstance(duration, (int, float)) or not 0 < duration < math.inf:
            raise ValueError(f"duration must be a positive, finite time in seconds, got {duration!r}")
        steps = int(round(duration / self.dt))
        x, Bf, X = np.zeros(len(self.A)), self.B @ f, np.empty((steps, len(self.A)))
        for k in range(steps):
            X[k] = x
            x = self.A @ x + Bf
        return np.arange(steps) * self.dt, X @ self.C.T + self.D @ f

    def to_control(self) -> Any:
        """The model as a python-control ``StateSpace`` with dt set and the signals named, for
        ``control.step_response``, ``control.bode``, ``control.margins``… python-control is
        optional: ImportError naming it when it is not installed."""
        try:
            import control
        except ImportError as e:
            raise ImportError(
                "Linearization.to_control needs python-control: pip install control "
                "(or the bench extra, pip install 'gpiftc[bench]')"
            ) from e
        return control.ss(
            self.A,
            self.B,
            self.C,
            self.D,
            self.dt,
            states=list(self.state_names),
            inputs=list(self.input_names),
            outputs=list(self.output_names),
        )

    def __repr__(self) -> str:
        slow = self.continuous_poles[np.argmax(self.continuous_poles.real)] if len(self.continuous_poles) else 0j
        return (
            f"Linearization(states={len(self.A)}, inputs={self.B.shape[1]}, outputs={self.C.shape[0]}, "
            f"dt={self.dt:g}, at={self.at:g}, spectral_radius={self.spectral_radius:.9g}, stable={self.stable}, "
            f"slowest pole {slow.real:+.4g}{slow.imag:+.4g}j 1/s)"
        )


def linearize(scenario: Scenario, at: Optional[float] = None) -> Linearization:
    """The whole sampled loop of a Scenario, linearized: the plant under the held torque (its
    integrator), the nominal model in closed loop with its own copy of the nominal controller, the
    inner controller (PD+, eqs. 20–21; GPI, eq. 3; computed torque), the FTC law and observer
    (eqs. 11–13, every reading of ``ftc.injection`` × ``ftc.observer_input``, the Ftc's None
    fields filled by ``Ftc.around``) and the prefilter, in the tick order of
    docs/discrete-equations.md; from the actuator fault to e = q − q_d and τ_p (:class:`Linearization`).

    The operating point is the plant at rest at q* = q_d(at), with the plant of that time (the
    parameter-faulted plant from ``parameter_fault.onset`` on) and the scenario's design model.
    ``at`` None: the worst point of the run, the one whose loop has the largest spectral radius
    among t = 0, T/8, …, T (REST_POINTS times) and the parameter fault's onset (the earliest on a tie).

    What it predicts: for a constant reference (gpiftc.Constant), a loop resting at q*, the exact
    first-order response of the kernel's run to a small actuator fault or disturbance, and its
    stability. What it does not: along a moving reference it is a frozen-time model at rest at
    q_d(at): it leaves out q̇_d and q̈_d (the Coriolis terms and the inertia's variation along the
    motion) and the time variation itself, so a spectral radius below 1 at every frozen point does
    not prove the time-varying loop stable, and its responses are an approximation for slow
    references only. Not modelled anywhere: saturation, Coulomb friction, sensor faults, noise.

    ValueError for a scenario that is not a Scenario, a nominal controller without a linear model
    (a PythonController), an ``at`` that is not a finite time in [0, duration], or a model whose
    linearization is not finite.
    """
    s = _linearizable(scenario)
    times = [_operating_time(s, at)] if at is not None else _candidate_times(s)
    worst: Optional[Linearization] = None
    for t in times:
        lin = _linearization_at(s, t)
        if worst is None or lin.spectral_radius > worst.spectral_radius:
            worst = lin
    assert worst is not None
    return worst


def _linearizable(scenario: Any) -> Scenario:
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a gpiftc.Scenario, got {type(scenario).__name__} {scenario!r}")
    if not isinstance(scenario.nominal, (PdPlus, GpiController, ComputedTorque)):
        raise ValueError(
            f"nominal: the linear analysis models PdPlus, GpiController and ComputedTorque, "
            f"got {type(scenario.nominal).__name__} {scenario.nominal!r}"
        )
    return scenario


def _operating_time(scenario: Scenario, at: Any) -> float:
    if isinstance(at, bool) or not isinstance(at, (int, float, np.integer, np.floating)):
        raise ValueError(f"at must be a time in seconds or None, got {at!r}")
    t = float(at)
    if not (math.isfinite(t) and 0.0 <= t <= scenario.duration):
        raise ValueError(f"at must be a finite time in [0, duration = {scenario.duration:g}] s, got {at!r}")
    return t


def _candidate_times(scenario: Scenario) -> List[float]:
    times = set(np.linspace(0.0, scenario.duration, REST_POINTS).tolist())
    if scenario.parameter_fault is not None:
        times.add(float(scenario.parameter_fault.onset))
    return sorted(times)


def _plant_at(scenario: Scenario, t: float) -> Plant:
    pf = scenario.parameter_fault
    if pf is not None and t >= pf.onset:
        return pf.faulty(scenario.plant)
    return scenario.plant


def _linearization_at(s: Scenario, t: float) -> Linearization:
    """The loop at rest at q_d(t): the tick map from the increment form, its eigenvalues from D."""
    n = s.plant.dof
    q = np.asarray(s.trajectory.sample(np.array([t]), n)[0][0], dtype=float)
    plant, model = _finite_linearization(_plant_at(s, t), q), _finite_linearization(s.design_model, q)
    with np.errstate(over="ignore", invalid="ignore"):  # a step that overflows: refused below
        parts = _loop_parts(plant, model, s.nominal, s.ftc, s.dt, s.integrator, s.nominal_model_integrator)
    if not all(np.all(np.isfinite(a)) for a in (parts.D, parts.G, parts.T)):
        raise ValueError(f"dt: the linearized loop overflows at dt = {s.dt!r} s (no finite tick map)")
    eye = np.eye(n)
    size = len(parts.D)
    radius, poles, neutral, stable = _sampled_spectrum(parts.D, s.dt)
    return Linearization(
        A=np.eye(size) + s.dt * parts.D,
        B=s.dt * parts.G,
        C=np.vstack([parts.loop.pick("x", range(n)), parts.T]),
        D=np.vstack([np.zeros((n, n)), eye]),
        dt=s.dt,
        at=t,
        q=q,
        spectral_radius=radius,
        continuous_poles=poles,
        neutral_modes=neutral,
        stable=stable,
        state_names=_state_names(parts.loop),
        input_names=tuple(_label("f_a", i, n) for i in range(n)),
        output_names=tuple(_label(name, i, n) for name in ("e", "tau_plant") for i in range(n)),
    )


def _sampled_spectrum(D: np.ndarray, dt: float) -> Tuple[float, np.ndarray, int, bool]:
    """From the eigenvalues μ of D (z = 1 + dt μ, exact for any dt): the spectral radius, the
    continuous poles log(z)/dt, the neutral modes (μ ≈ 0) and whether no other mode grows."""
    mu = np.linalg.eigvals(D)
    with np.errstate(divide="ignore"):
        log_abs = 0.5 * np.log1p(np.maximum(dt * (2 * mu.real + dt * np.abs(mu) ** 2), -1.0))
    poles = (log_abs + 1j * np.arctan2(dt * mu.imag, 1.0 + dt * mu.real)) / dt
    others, neutral = _split_neutral(D)
    radius = float(np.exp(dt * np.max(poles.real))) if len(poles) else 0.0
    return radius, poles, neutral, _growth(others, dt) < 0.0


def _label(name: str, i: int, n: int) -> str:
    return name if n == 1 else f"{name}[{i}]"


def _state_names(loop: _Loop) -> Tuple[str, ...]:
    """q, dq | inner_obs | q_n, dq_n | nominal_obs | ftc_obs | prefilter, per joint; an observer's
    states per channel are e1, e2, z1 … zp (eq. 3), the prefilter's y (and dy)."""
    n, names = loop.n, []
    for block, (_, size) in loop.blocks.items():
        if block in ("x", "x_n"):
            suffix = "" if block == "x" else "_n"
            names += [_label(f"{v}{suffix}", i, n) for v in ("q", "dq") for i in range(n)]
            continue
        m = size // n
        parts = ("y", "dy")[:m] if block == "prefilter" else ("e1", "e2", *(f"z{j}" for j in range(1, m - 1)))
        names += [f"{_label(block, i, n)}.{c}" for i in range(n) for c in parts]
    return tuple(names)
