"""The FTC(PD+) closed loop on a URDF robot written with Pinocchio's Python API and numpy, for
bench/run.py (the robot counterpart of bench/peers.py).

Same scenario and same equations as gpiftc (docs/discrete-equations.md) on the robot's Pinocchio
model, actuated joints as the Scenario's Urdf plant names them and the others locked
(``pinocchio.buildReducedModel``):

* nominal closed loop: PD+ on the design model (the plant without friction), saturation, one step
  with τ_n held of the Scenario's nominal-model integrator (``Scenario.nominal_model_integrator``:
  RK4, four ``pinocchio.aba`` calls, or semi-implicit Euler, one);
* FTC law (eq. 13) τ_FTC = H(q) v, v = −2ζωₙ ê₂ − ωₙ² e − ẑ₁ from the prior estimates, injected
  into the reference (eq. 12) of the inner PD+ τ = K_p(q_d + τ_FTC − q) + K_v(q̇_d − q̇)
  + H(q) q̈_d + C(q, q̇) q̇_d + g(q), with H by ``pinocchio.crba`` (symmetrized), C by
  ``pinocchio.computeCoriolisMatrix`` and g by ``pinocchio.computeGeneralizedGravity``;
* the §4.3 GPI observer of each joint discretized by ZOH (Φ, Γ_u, Γ_y as in bench/peers.py), fed
  with v and e;
* the true plant: RK4 of ``pinocchio.aba`` with τ_p = sat(τ) + f_a + Δd − (B q̇ + F_c sign q̇), the
  joints' damping and Coulomb friction.

C(q, q̇) q̇_d is not C(q, q̇) q̇, so PD+ takes the Coriolis matrix rather than
``pinocchio.nonLinearEffects``, as gpiftc does. ``pinocchio_loop`` returns the true q at every
tick, steps × n, so that run.py can check it against gpiftc.simulate().
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from peers import observer_matrices


@dataclass
class RobotProblem:
    urdf: str
    joints: tuple
    locked: dict
    gravity: np.ndarray
    dt: float
    steps: int
    damping: np.ndarray  # the true plant's friction (the design model has none)
    coulomb: np.ndarray
    kp: np.ndarray
    kv: np.ndarray
    zeta: np.ndarray
    wn: np.ndarray
    tau_max: np.ndarray
    fault: np.ndarray
    onset: float
    dist_offset: np.ndarray
    dist_amp: np.ndarray
    dist_freq: float
    dist_phase: float
    phi: np.ndarray
    gu: np.ndarray
    gy: np.ndarray
    q_d: np.ndarray
    qd_d: np.ndarray
    qdd_d: np.ndarray
    q0: np.ndarray
    qd0: np.ndarray
    nominal_integrator: str = "rk4"  # the nominal model's: rk4 or semi_implicit_euler


def problem_from_scenario(sc, steps: int | None = None) -> RobotProblem:
    """A URDF FTC(PD+) scenario as plain numbers (steps: a shorter horizon if given)."""
    p = sc.plant
    assert p.kind == "urdf" and sc.ftc is not None and sc.nominal.kind == "pd_plus" and sc.integrator == "rk4"
    assert not p.parameters and sc.model is None  # the URDF's masses; the design model: no friction
    assert sc.sensor_fault is None and sc.parameter_fault is None and not any(sc.noise_std)
    n = p.dof
    lambdas = sc.ftc.observer.lambdas
    assert len(set(map(tuple, lambdas))) == 1, "one observer polynomial for every joint"
    phi, gu, gy = observer_matrices(lambdas[0], sc.dt)
    K = sc.steps if steps is None else int(steps)
    q_d, qd_d, qdd_d = sc.reference()
    q0, qd0 = sc.initial_state()
    a, d = sc.actuator_fault, sc.disturbance

    def vec(x):
        return np.broadcast_to(np.asarray(x, float), (n,)).copy()

    return RobotProblem(
        urdf=p.path,
        joints=tuple(p.joint_names),
        locked=dict(p.locked),
        gravity=np.asarray(p.gravity, float),
        dt=sc.dt,
        steps=K,
        damping=np.array([p.parameter(f"{j}.damping") for j in p.joint_names]),
        coulomb=np.array([p.parameter(f"{j}.friction") for j in p.joint_names]),
        kp=vec(sc.nominal.kp),
        kv=vec(sc.nominal.kv),
        zeta=vec(sc.ftc.zeta),
        wn=vec(sc.ftc.omega_n),
        tau_max=vec(sc.tau_max),
        fault=vec(0.0 if a is None else a.magnitude),
        onset=math.inf if a is None else a.onset,
        dist_offset=vec(0.0 if d is None else d.offset),
        dist_amp=vec(0.0 if d is None else d.amplitude),
        dist_freq=1.0 if d is None else d.frequency,
        dist_phase=0.0 if d is None else d.phase,
        phi=phi,
        gu=gu,
        gy=gy,
        q_d=q_d[:K].copy(),
        qd_d=qd_d[:K].copy(),
        qdd_d=qdd_d[:K].copy(),
        q0=np.array(q0),
        qd0=np.array(qd0),
        nominal_integrator=sc.nominal_model_integrator,
    )


def reduced_model(P: RobotProblem):
    """The robot's Pinocchio model with the joints not in P.joints locked (at P.locked, else 0)."""
    import pinocchio as pin

    full = pin.buildModelFromUrdf(P.urdf)
    q_ref = pin.neutral(full)
    lock = []
    for jid in range(1, full.njoints):
        name = full.names[jid]
        if name in P.joints:
            continue
        if full.joints[jid].nv == 1:
            q_ref[full.joints[jid].idx_q] = P.locked.get(name, 0.0)
        lock.append(jid)
    model = pin.buildReducedModel(full, lock, q_ref)
    model.gravity.linear = P.gravity
    assert tuple(model.names[1:]) == P.joints and model.nq == model.nv == len(P.joints)
    return model


def pinocchio_loop(P: RobotProblem) -> np.ndarray:
    import pinocchio as pin

    model = reduced_model(P)
    data = model.createData()
    dt, h2, h6 = P.dt, P.dt / 2.0, P.dt / 6.0
    kp, kv, tmax = P.kp, P.kv, P.tau_max
    c2, c1 = 2.0 * P.zeta * P.wn, P.wn * P.wn
    phi_t, gu, gy = P.phi.T.copy(), P.gu, P.gy
    B, Fc = P.damping, P.coulomb
    zero = np.zeros_like(B)
    two_pi_f = 2.0 * math.pi * P.dist_freq

    def inertia(q):
        M = pin.crba(model, data, q)
        return np.triu(M) + np.triu(M, 1).T

    def pd_plus(q, dq, rq, rdq, rddq):
        coriolis = pin.computeCoriolisMatrix(model, data, q, dq) @ rdq
        gravity = pin.computeGeneralizedGravity(model, data, q).copy()
        return kp * (rq - q) + kv * (rdq - dq) + inertia(q) @ rddq + coriolis + gravity

    def rk4(q, v, tau, friction):
        def acc(q, v):
            f = B * v + Fc * np.sign(v) if friction else zero
            return pin.aba(model, data, q, v, tau - f).copy()

        k1v = acc(q, v)
        k2q = v + h2 * k1v
        k2v = acc(q + h2 * v, k2q)
        k3q = v + h2 * k2v
        k3v = acc(q + h2 * k2q, k3q)
        k4q = v + dt * k3v
        k4v = acc(q + dt * k3q, k4q)
        return q + h6 * (v + 2.0 * k2q + 2.0 * k3q + k4q), v + h6 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)

    def semi_implicit_euler(q, v, tau):  # the design model: no friction
        v = v + dt * pin.aba(model, data, q, v, tau)
        return q + dt * v, v

    sie_nominal = P.nominal_integrator == "semi_implicit_euler"

    q, dq = P.q0.copy(), P.qd0.copy()
    qn, dqn = q.copy(), dq.copy()
    x = np.zeros((len(q), len(gu)))  # one observer per joint: ê₁, ê₂, ẑ₁, ...
    out = np.empty((P.steps, len(q)))
    for k in range(P.steps):
        t = k * dt
        rq, rdq, rddq = P.q_d[k], P.qd_d[k], P.qdd_d[k]
        out[k] = q
        # nominal model: output, then one step with τ_n held
        tau_n = np.clip(pd_plus(qn, dqn, rq, rdq, rddq), -tmax, tmax)
        qn_k = qn
        qn, dqn = semi_implicit_euler(qn, dqn, tau_n) if sie_nominal else rk4(qn, dqn, tau_n, False)
        # FTC law (eq. 13) from the prior estimates, injected into the reference (eq. 12)
        e = q - qn_k
        v = -c2 * x[:, 1] - c1 * e - x[:, 2]
        tau = pd_plus(q, dq, rq + inertia(q) @ v, rdq, rddq)
        tau_a = np.clip(tau, -tmax, tmax)
        x = x @ phi_t + np.outer(v, gu) + np.outer(e, gy)
        # true plant: τ_p = sat(τ) + f_a + Δd
        tau_p = tau_a + (P.fault if t >= P.onset else 0.0) + P.dist_offset
        tau_p = tau_p + P.dist_amp * math.sin(two_pi_f * t + P.dist_phase)
        q, dq = rk4(q, dq, tau_p, True)
    return out
