"""The paper's closed loop written four other ways, for bench/run.py.

Same scenario and same equations as gpiftc (docs/discrete-equations.md): the geared pendulum (eq. 19)
with viscous + Coulomb friction in the true plant and none in the nominal model, PD+ inner loop
(K_p = 100, K_v = 50), FTC outer loop (ζ = 10, ωₙ = 60) with the §4.3 GPI observer discretized by
ZOH, the nominal closed loop alongside, saturation at 4.48 N m, the disturbance 0.02 sin(2π t) N m
and the actuator step fault f₁ at t_f = 10 s; 10 kHz.

* python_loop  plain Python floats and ``math`` (RK4 plant and nominal model);
* numpy_loop   the same with numpy arrays for every vector/matrix (written for any n);
* scipy_solve_ivp  the controller in plain Python, plant and nominal model integrated by
                   ``scipy.integrate.solve_ivp`` (RK45) over each 0.1 ms sample interval with the
                   torques held (the usual way to simulate a sampled-data loop with solve_ivp);
* python_control   a discrete-time ``NonlinearIOSystem`` for the controller and one for the plant
                   (RK4 inside its update), connected with ``control.interconnect`` and run by
                   ``control.input_output_response``.

Each returns the true q at every tick (numpy array), so run.py can check it against gpiftc's trace.
Only the observer matrices Φ, Γ_u, Γ_y are taken from scipy (expm of the augmented matrix), as the
oracle in tests/reference_impl.py does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass
class Problem:
    dt: float
    steps: int
    H: float  # nominal inertia (same as the plant's: friction is the only difference)
    G: float  # gravity gain
    B: float  # plant viscous friction
    Fc: float  # plant Coulomb friction
    kp: float
    kv: float
    zeta: float
    wn: float
    tau_max: float
    threshold: float
    fault: float
    onset: float
    dist_amp: float
    dist_freq: float
    phi: np.ndarray
    gu: np.ndarray
    gy: np.ndarray
    q_d: np.ndarray
    qd_d: np.ndarray
    qdd_d: np.ndarray
    q0: float
    qd0: float


def observer_matrices(lambdas, dt: float):
    """Φ, Γ_u, Γ_y of one joint's GPI observer (coefficients λ), discretized by ZOH: the exponential
    of the augmented matrix [[A, e₂, λ], [0, 0, 0], [0, 0, 0]] dt."""
    from scipy.linalg import expm

    lam = np.array(lambdas, float)
    m = len(lam)
    A = np.diag(np.ones(m - 1), 1)
    A[:, 0] -= lam
    aug = np.zeros((m + 2, m + 2))
    aug[:m, :m] = A
    aug[1, m] = 1.0
    aug[:m, m + 1] = lam
    E = expm(aug * dt)
    return E[:m, :m].copy(), E[:m, m].copy(), E[:m, m + 1].copy()


def problem_from_scenario(sc, steps: int | None = None) -> Problem:
    """The pendulum FTC(PD+) scenario as plain numbers (steps: a shorter horizon if given)."""
    p = sc.plant
    nom = sc.design_model
    assert p.kind == "pendulum" and sc.ftc is not None and sc.nominal.kind == "pd_plus"
    phi, gu, gy = observer_matrices(sc.ftc.observer.lambdas[0], sc.dt)
    q_d, qd_d, qdd_d = sc.reference()
    K = sc.steps if steps is None else int(steps)
    a = sc.actuator_fault
    d = sc.disturbance
    return Problem(
        dt=sc.dt,
        steps=K,
        H=nom.inertia,
        G=nom.gravity_gain,
        B=p.B,
        Fc=p.Fc,
        kp=sc.nominal.kp[0],
        kv=sc.nominal.kv[0],
        zeta=sc.ftc.zeta[0],
        wn=sc.ftc.omega_n[0],
        tau_max=sc.tau_max[0],
        threshold=sc.ftc.threshold[0],
        fault=0.0 if a is None else a.magnitude[0],
        onset=math.inf if a is None else a.onset,
        dist_amp=0.0 if d is None else d.amplitude[0],
        dist_freq=1.0 if d is None else d.frequency,
        phi=phi,
        gu=gu,
        gy=gy,
        q_d=q_d[:K, 0].copy(),
        qd_d=qd_d[:K, 0].copy(),
        qdd_d=qdd_d[:K, 0].copy(),
        q0=float(q_d[0, 0]),
        qd0=float(qd_d[0, 0]),
    )


def _sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


# ----------------------------------------------------------------------------- plain Python
def python_loop(P: Problem) -> np.ndarray:
    sin = math.sin
    H, G, B, Fc, dt = P.H, P.G, P.B, P.Fc, P.dt
    kp, kv, tmax = P.kp, P.kv, P.tau_max
    c2 = 2.0 * P.zeta * P.wn
    c1 = P.wn * P.wn
    Phi = [list(map(float, row)) for row in P.phi]
    Gu = list(map(float, P.gu))
    Gy = list(map(float, P.gy))
    m = len(Gu)
    rng = range(m)
    Qd, Qdd, Qddd = P.q_d.tolist(), P.qd_d.tolist(), P.qdd_d.tolist()
    two_pi_f = 2.0 * math.pi * P.dist_freq
    invH = 1.0 / H
    h2, h6 = dt / 2.0, dt / 6.0

    def acc_plant(q, v, tau):
        return (tau - G * sin(q) - B * v - Fc * _sign(v)) * invH

    def acc_nom(q, v, tau):
        return (tau - G * sin(q)) * invH

    def rk4(f, q, v, tau):
        k1v = f(q, v, tau)
        k2q = v + h2 * k1v
        k2v = f(q + h2 * v, k2q, tau)
        k3q = v + h2 * k2v
        k3v = f(q + h2 * k2q, k3q, tau)
        k4q = v + dt * k3v
        k4v = f(q + dt * k3q, k4q, tau)
        return q + h6 * (v + 2.0 * k2q + 2.0 * k3q + k4q), v + h6 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)

    q, qd = P.q0, P.qd0
    qn, qdn = q, qd
    x = [0.0] * m
    out = [0.0] * P.steps
    alarm_time = None
    for k in range(P.steps):
        t = k * dt
        rq, rqd, rqdd = Qd[k], Qdd[k], Qddd[k]
        out[k] = q
        # nominal model: output, then one RK4 step with τ_n held
        tau_n = kp * (rq - qn) + kv * (rqd - qdn) + H * rqdd + G * sin(qn)
        tau_n = tmax if tau_n > tmax else (-tmax if tau_n < -tmax else tau_n)
        qn_k = qn
        qn, qdn = rk4(acc_nom, qn, qdn, tau_n)
        # FTC law (eq. 13) from the prior estimate, injected into the reference (eq. 12)
        e = q - qn_k
        z1 = x[2]
        w = -c2 * x[1] - c1 * e - z1
        tau = kp * (rq + H * w - q) + kv * (rqd - qd) + H * rqdd + G * sin(q)
        tau_a = tmax if tau > tmax else (-tmax if tau < -tmax else tau)
        # observer update, detector
        x = [sum(Phi[i][j] * x[j] for j in rng) + Gu[i] * w + Gy[i] * e for i in rng]
        if abs(z1) > P.threshold and alarm_time is None:
            alarm_time = t
        # true plant: τ_p = sat(τ) + f_a + Δd
        tau_p = tau_a + (P.fault if t >= P.onset else 0.0) + P.dist_amp * sin(two_pi_f * t)
        q, qd = rk4(acc_plant, q, qd, tau_p)
    return np.array(out)


# ----------------------------------------------------------------------------- numpy
def numpy_loop(P: Problem) -> np.ndarray:
    """Vectors and matrices as numpy arrays (n = 1 here, but nothing assumes it)."""
    n = 1
    Hm = np.array([[P.H]])
    Hinv = np.linalg.inv(Hm)
    G, B, Fc, dt = np.array([P.G]), np.array([P.B]), np.array([P.Fc]), P.dt
    kp, kv = np.full(n, P.kp), np.full(n, P.kv)
    zeta, wn = np.full(n, P.zeta), np.full(n, P.wn)
    tmax = np.full(n, P.tau_max)
    Phi = np.broadcast_to(P.phi, (n,) + P.phi.shape).copy()
    Gu = np.tile(P.gu, (n, 1))
    Gy = np.tile(P.gy, (n, 1))
    fault = np.full(n, P.fault)
    amp = np.full(n, P.dist_amp)
    Qd, Qdd, Qddd = P.q_d[:, None], P.qd_d[:, None], P.qdd_d[:, None]

    def acc(q, v, tau, friction):
        rhs = tau - G * np.sin(q)
        if friction:
            rhs = rhs - B * v - Fc * np.sign(v)
        return Hinv @ rhs

    def rk4(q, v, tau, friction):
        k1v = acc(q, v, tau, friction)
        k2q = v + dt / 2 * k1v
        k2v = acc(q + dt / 2 * v, k2q, tau, friction)
        k3q = v + dt / 2 * k2v
        k3v = acc(q + dt / 2 * k2q, k3q, tau, friction)
        k4q = v + dt * k3v
        k4v = acc(q + dt * k3q, k4q, tau, friction)
        return q + dt / 6 * (v + 2 * k2q + 2 * k3q + k4q), v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)

    q, qd = np.array([P.q0]), np.array([P.qd0])
    qn, qdn = q.copy(), qd.copy()
    x = np.zeros((n, P.phi.shape[0]))
    out = np.empty(P.steps)
    alarmed = False
    for k in range(P.steps):
        t = k * dt
        rq, rqd, rqdd = Qd[k], Qdd[k], Qddd[k]
        out[k] = q[0]
        tau_n = np.clip(kp * (rq - qn) + kv * (rqd - qdn) + Hm @ rqdd + G * np.sin(qn), -tmax, tmax)
        qn_k = qn
        qn, qdn = rk4(qn, qdn, tau_n, False)
        e = q - qn_k
        z1 = x[:, 2].copy()
        w = -2 * zeta * wn * x[:, 1] - wn * wn * e - z1
        tau = kp * (rq + Hm @ w - q) + kv * (rqd - qd) + Hm @ rqdd + G * np.sin(q)
        tau_a = np.clip(tau, -tmax, tmax)
        x = np.einsum("cij,cj->ci", Phi, x) + Gu * w[:, None] + Gy * e[:, None]
        alarmed = alarmed or bool(np.any(np.abs(z1) > P.threshold))
        tau_p = tau_a + (fault if t >= P.onset else 0.0) + amp * np.sin(2 * np.pi * P.dist_freq * t)
        q, qd = rk4(q, qd, tau_p, True)
    return out


# ----------------------------------------------------------------------------- scipy solve_ivp
def scipy_solve_ivp(P: Problem, rtol: float = 1e-9, atol: float = 1e-12) -> np.ndarray:
    """Controller in plain Python; plant and nominal model by solve_ivp (RK45) per sample interval."""
    from scipy.integrate import solve_ivp

    sin = math.sin
    H, G, B, Fc, dt = P.H, P.G, P.B, P.Fc, P.dt
    kp, kv, tmax = P.kp, P.kv, P.tau_max
    c2, c1 = 2.0 * P.zeta * P.wn, P.wn * P.wn
    Phi = [list(map(float, row)) for row in P.phi]
    Gu, Gy = list(map(float, P.gu)), list(map(float, P.gy))
    rng = range(len(Gu))
    Qd, Qdd, Qddd = P.q_d.tolist(), P.qd_d.tolist(), P.qdd_d.tolist()
    two_pi_f = 2.0 * math.pi * P.dist_freq

    def rhs(t, y, tau_p, tau_n):
        q, v, qn, vn = y
        return [v, (tau_p - G * sin(q) - B * v - Fc * _sign(v)) / H, vn, (tau_n - G * sin(qn)) / H]

    y = [P.q0, P.qd0, P.q0, P.qd0]
    x = [0.0] * len(Gu)
    out = np.empty(P.steps)
    for k in range(P.steps):
        t = k * dt
        q, qd, qn, qdn = y
        rq, rqd, rqdd = Qd[k], Qdd[k], Qddd[k]
        out[k] = q
        tau_n = kp * (rq - qn) + kv * (rqd - qdn) + H * rqdd + G * sin(qn)
        tau_n = tmax if tau_n > tmax else (-tmax if tau_n < -tmax else tau_n)
        e = q - qn
        w = -c2 * x[1] - c1 * e - x[2]
        tau = kp * (rq + H * w - q) + kv * (rqd - qd) + H * rqdd + G * sin(q)
        tau_a = tmax if tau > tmax else (-tmax if tau < -tmax else tau)
        x = [sum(Phi[i][j] * x[j] for j in rng) + Gu[i] * w + Gy[i] * e for i in rng]
        tau_p = tau_a + (P.fault if t >= P.onset else 0.0) + P.dist_amp * sin(two_pi_f * t)
        sol = solve_ivp(rhs, (t, t + dt), y, method="RK45", args=(tau_p, tau_n), rtol=rtol, atol=atol)
        y = sol.y[:, -1].tolist()
    return out


# ----------------------------------------------------------------------------- python-control
def python_control(P: Problem) -> np.ndarray:
    """Discrete-time controller and plant as NonlinearIOSystems, interconnected, simulated by
    control.input_output_response (inputs: the sampled reference; output: q)."""
    import control as ct

    sin = math.sin
    H, G, B, Fc, dt = P.H, P.G, P.B, P.Fc, P.dt
    kp, kv, tmax = P.kp, P.kv, P.tau_max
    c2, c1 = 2.0 * P.zeta * P.wn, P.wn * P.wn
    Phi, Gu, Gy = P.phi, P.gu, P.gy
    m = len(Gu)
    two_pi_f = 2.0 * math.pi * P.dist_freq
    h2, h6 = dt / 2.0, dt / 6.0

    def rk4(q, v, tau, friction):
        def f(q, v):
            a = tau - G * sin(q)
            if friction:
                a -= B * v + Fc * _sign(v)
            return a / H

        k1v = f(q, v)
        k2q = v + h2 * k1v
        k2v = f(q + h2 * v, k2q)
        k3q = v + h2 * k2v
        k3v = f(q + h2 * k2q, k3q)
        k4q = v + dt * k3v
        k4v = f(q + dt * k3q, k4q)
        return q + h6 * (v + 2 * k2q + 2 * k3q + k4q), v + h6 * (k1v + 2 * k2v + 2 * k3v + k4v)

    def sat(u):
        return tmax if u > tmax else (-tmax if u < -tmax else u)

    # controller state: [q_n, q̇_n, x̂ (m)]; inputs: q, q̇, q_d, q̇_d, q̈_d; output: τ_applied
    def law(x, u):
        q, qd, rq, rqd, rqdd = u
        qn, qdn = x[0], x[1]
        tau_n = sat(kp * (rq - qn) + kv * (rqd - qdn) + H * rqdd + G * sin(qn))
        e = q - qn
        w = -c2 * x[3] - c1 * e - x[4]
        tau_a = sat(kp * (rq + H * w - q) + kv * (rqd - qd) + H * rqdd + G * sin(q))
        return tau_n, e, w, tau_a

    def ctrl_update(t, x, u, params):
        tau_n, e, w, _ = law(x, u)
        qn, qdn = rk4(x[0], x[1], tau_n, False)
        xo = Phi @ x[2:] + Gu * w + Gy * e
        return np.concatenate(([qn, qdn], xo))

    def ctrl_output(t, x, u, params):
        return [law(x, u)[3]]

    def plant_update(t, x, u, params):
        tau_p = u[0] + (P.fault if t >= P.onset else 0.0) + P.dist_amp * sin(two_pi_f * t)
        return list(rk4(x[0], x[1], tau_p, True))

    def plant_output(t, x, u, params):
        return [x[0], x[1]]

    ctrl = ct.nlsys(
        ctrl_update, ctrl_output, inputs=["q", "qd", "r", "rd", "rdd"], outputs=["tau"], states=2 + m, dt=dt, name="ftc"
    )
    plant = ct.nlsys(plant_update, plant_output, inputs=["tau"], outputs=["q", "qd"], states=2, dt=dt, name="pendulum")
    loop = ct.interconnect([ctrl, plant], inplist=["r", "rd", "rdd"], outlist=["q"], dt=dt)
    T = np.arange(P.steps) * dt
    U = np.vstack([P.q_d, P.qd_d, P.qdd_d])
    X0 = np.concatenate(([P.q0, P.qd0], np.zeros(m), [P.q0, P.qd0]))
    # state order of the interconnection follows the system list: controller, then plant
    res = ct.input_output_response(loop, T, U, X0)
    return np.asarray(res.outputs).ravel()


PEERS = {
    "python_loop": python_loop,
    "numpy_loop": numpy_loop,
    "scipy_solve_ivp": scipy_solve_ivp,
    "python_control": python_control,
}
