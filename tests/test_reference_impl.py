"""Self-checks of the plain-Python oracle (tests/reference_impl.py) on its own.

These tests do not import the gpiftc package (it may not be built yet).
"""

import math
import os
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import reference_impl as ref  # noqa: E402

INF = float("inf")

# Smooth pendulum (no Coulomb friction) so that solve_ivp is a fair comparison.
PEND = {"L": 0.5, "M": 0.3, "m": 0.2, "N": 1.0, "J": 0.01, "g": 9.81, "B": 0.05, "Fc": 0.0}
PEND_H = PEND["J"] + PEND["L"] ** 2 / PEND["N"] ** 2 * (PEND["M"] / 3.0 + PEND["m"])

# Kelly-Santibanez Pelican prototype.
ARM = {
    "m1": 6.5225,
    "m2": 2.0458,
    "l1": 0.26,
    "lc1": 0.0983,
    "lc2": 0.0229,
    "I1": 0.1213,
    "I2": 0.0116,
    "g": 9.81,
    "B1": 2.288,
    "B2": 0.175,
    "Fc1": 7.17,
    "Fc2": 1.734,
}
ARM_SMOOTH = dict(ARM, Fc1=0.0, Fc2=0.0)


def _cfg(kind, params, n, dt, steps, q_d, nominal, ftc=None, **kw):
    cfg = {
        "plant": {"kind": kind, "params": params},
        "integrator": "rk4",
        "dt": dt,
        "steps": steps,
        "q_d": [list(q_d)] * steps,
        "qd_d": [[0.0] * n] * steps,
        "qdd_d": [[0.0] * n] * steps,
        "q0": list(q_d),
        "qd0": [0.0] * n,
        "nominal": nominal,
        "ftc": ftc,
        "tau_max": [INF] * n,
        "actuator_fault": {"shape": "none", "magnitude": [0.0] * n, "onset": 0.0, "frequency": 0.0},
        "sensor_fault": {"bias": [0.0] * n, "drift": [0.0] * n, "onset": 0.0},
        "parameter_fault": None,
        "disturbance": {"offset": [0.0] * n, "amplitude": [0.0] * n, "frequency": 0.0, "phase": 0.0},
    }
    cfg.update(kw)
    return cfg


def _poly_from_roots(roots):
    """[lam_{p+1}, ..., lam_0] of prod (s - r_i)."""
    c = np.real(np.poly(roots))
    return [float(x) for x in c[1:]]


def _pendulum_step_fault(steps, nominal, magnitude, onset, **kw):
    """The pendulum held at 0.5 rad (dt = 1 ms) with a step actuator fault from `onset`."""
    fault = {"shape": "step", "magnitude": [magnitude], "onset": onset, "frequency": 0.0}
    return _cfg("pendulum", PEND, 1, 1e-3, steps, [0.5], nominal, actuator_fault=fault, **kw)


# ---------------------------------------------------------------------------------------------
# plant / integrator
# ---------------------------------------------------------------------------------------------


def test_pendulum_rk4_matches_solve_ivp():
    dt, T = 1e-3, 5.0
    K = int(round(T / dt))
    tau0 = 0.05
    torques = [[tau0]] * K
    qs, _ = ref.simulate_plant("pendulum", PEND, "rk4", dt, [1.0], [0.0], torques)

    # independent right-hand side written straight from eq. (19)
    P = PEND
    H = P["J"] + P["L"] ** 2 / P["N"] ** 2 * (P["M"] / 3.0 + P["m"])
    G = (1.0 / P["N"]) * (P["M"] / 2.0 + P["m"]) * P["g"] * P["L"]

    def rhs(t, x):
        return [x[1], (tau0 - G * math.sin(x[0]) - P["B"] * x[1]) / H]

    t_eval = [k * dt for k in range(K + 1)]
    sol = solve_ivp(rhs, (0.0, T), [1.0, 0.0], t_eval=t_eval, rtol=1e-10, atol=1e-12, method="DOP853")
    err = max(abs(qs[k][0] - sol.y[0][k]) for k in range(K + 1))
    assert err < 1e-6


def test_arm_rk4_matches_solve_ivp():
    dt, T = 1e-3, 2.0
    K = int(round(T / dt))
    tau = [1.0, 0.3]
    qs, qds = ref.simulate_plant("arm", ARM_SMOOTH, "rk4", dt, [0.5, -0.4], [0.0, 0.0], [tau] * K)

    def rhs(t, x):
        a = ref.plant_accel("arm", ARM_SMOOTH, [x[0], x[1]], [x[2], x[3]], tau)
        return [x[2], x[3], a[0], a[1]]

    t_eval = [k * dt for k in range(K + 1)]
    sol = solve_ivp(rhs, (0.0, T), [0.5, -0.4, 0.0, 0.0], t_eval=t_eval, rtol=1e-10, atol=1e-12, method="DOP853")
    err = max(abs(qs[k][j] - sol.y[j][k]) for k in range(K + 1) for j in range(2))
    assert err < 1e-6


def test_arm_model_against_numpy_matrices():
    q, qd, tau = [0.7, -1.1], [0.4, -0.9], [2.0, -0.5]
    P = ARM
    c2, s2 = math.cos(q[1]), math.sin(q[1])
    H = np.array(
        [
            [
                P["m1"] * P["lc1"] ** 2
                + P["m2"] * (P["l1"] ** 2 + P["lc2"] ** 2 + 2 * P["l1"] * P["lc2"] * c2)
                + P["I1"]
                + P["I2"],
                P["m2"] * (P["lc2"] ** 2 + P["l1"] * P["lc2"] * c2) + P["I2"],
            ],
            [0.0, P["m2"] * P["lc2"] ** 2 + P["I2"]],
        ]
    )
    H[1, 0] = H[0, 1]
    h = P["m2"] * P["l1"] * P["lc2"] * s2
    C = np.array([[-h * qd[1], -h * (qd[0] + qd[1])], [h * qd[0], 0.0]])
    g = np.array(
        [
            (P["m1"] * P["lc1"] + P["m2"] * P["l1"]) * P["g"] * math.sin(q[0])
            + P["m2"] * P["lc2"] * P["g"] * math.sin(q[0] + q[1]),
            P["m2"] * P["lc2"] * P["g"] * math.sin(q[0] + q[1]),
        ]
    )
    fr = np.array([P["B1"] * qd[0] + P["Fc1"] * np.sign(qd[0]), P["B2"] * qd[1] + P["Fc2"] * np.sign(qd[1])])
    expected = np.linalg.solve(H, np.array(tau) - C @ np.array(qd) - g - fr)
    got = ref.plant_accel("arm", P, q, qd, tau)
    assert np.allclose(got, expected, rtol=1e-13, atol=1e-13)
    # sign(0) = 0: at rest with zero torque and q = 0 there is no Coulomb term
    assert ref.plant_accel("arm", P, [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]) == [0.0, 0.0]


def test_semi_implicit_euler_step():
    dt = 1e-2
    q, qd = [0.3], [0.2]
    a = ref.plant_accel("pendulum", PEND, q, qd, [0.1])
    qn, vn = ref.plant_step("pendulum", PEND, "semi_implicit_euler", dt, q, qd, [0.1])
    assert vn[0] == qd[0] + dt * a[0]
    assert qn[0] == q[0] + dt * vn[0]


# ---------------------------------------------------------------------------------------------
# observer matrices
# ---------------------------------------------------------------------------------------------

ROOTS = [-5.0, -11.0, -23.0, -47.0]  # p = 2, m = 4


def test_euler_phi_eigenvalues():
    dt = 1e-3
    lam = _poly_from_roots(ROOTS)
    Phi, Gu, Gy = ref.observer_matrices(lam, dt, "euler")
    ev = np.sort(np.real(np.linalg.eigvals(np.array(Phi))))
    assert np.allclose(ev, np.sort(1.0 + dt * np.array(ROOTS)), atol=1e-9)
    assert Gu == [0.0, dt, 0.0, 0.0]
    assert np.allclose(Gy, dt * np.array(lam))


def test_zoh_matrices():
    dt = 1e-3
    lam = _poly_from_roots(ROOTS)
    Phi, Gu, Gy = ref.observer_matrices(lam, dt, "zoh")
    ev = np.sort(np.real(np.linalg.eigvals(np.array(Phi))))
    assert np.allclose(ev, np.sort(np.exp(dt * np.array(ROOTS))), rtol=1e-9, atol=1e-12)
    # A_L = S - L c^T; it is invertible (lam_0 != 0): Gamma = A^-1 (Phi - I) [b L]
    m = len(lam)
    A = np.diag(np.ones(m - 1), 1)
    A[:, 0] -= np.array(lam)
    assert np.allclose(np.poly(A)[1:], lam, rtol=1e-9)
    assert np.allclose(np.array(Phi), expm(A * dt), rtol=1e-12, atol=1e-14)
    B = np.column_stack([np.eye(m)[:, 1], np.array(lam)])
    Gam = np.linalg.solve(A, (np.array(Phi) - np.eye(m)) @ B)
    assert np.allclose(Gam[:, 0], Gu, rtol=1e-8, atol=1e-14)
    assert np.allclose(Gam[:, 1], Gy, rtol=1e-8, atol=1e-14)


# ---------------------------------------------------------------------------------------------
# closed loop
# ---------------------------------------------------------------------------------------------

PDP_PEND = {"kind": "pdplus", "kp": [20.0], "kv": [2.0]}


def test_pdplus_step_fault_pendulum():
    f, kp = 0.4, 20.0
    cfg = _pendulum_step_fault(4000, PDP_PEND, f, 0.5)
    out = ref.simulate_reference(cfg)
    assert len(out["t"]) == 4000
    # before the onset the plant sits exactly on the reference
    assert all(abs(e[0]) < 1e-12 for e in out["error"][:500])
    assert out["first_alarm_time"] is None and not any(out["alarm"])
    assert all(v == [0.0] for v in out["tau_ftc"]) and all(v == [0.0] for v in out["zhat1"])
    # no fault in the nominal model
    assert all(abs(qn[0] - 0.5) < 1e-12 for qn in out["q_n"])
    e_final = out["error"][-1][0]
    assert abs(e_final - f / kp) < 0.01 * f / kp


def test_pdplus_step_fault_arm_with_coulomb_friction_off():
    f = [3.0, -1.0]
    kp = [200.0, 50.0]
    nominal = {"kind": "pdplus", "kp": kp, "kv": [30.0, 3.0]}
    cfg = _cfg(
        "arm",
        ARM_SMOOTH,
        2,
        1e-3,
        3000,
        [0.6, -0.3],
        nominal,
        actuator_fault={"shape": "step", "magnitude": f, "onset": 0.2, "frequency": 0.0},
    )
    out = ref.simulate_reference(cfg)
    for j in range(2):
        assert abs(out["error"][-1][j] - f[j] / kp[j]) < 0.01 * abs(f[j] / kp[j])


def test_sensor_bias_shifts_true_position():
    b = 0.05
    cfg = _cfg(
        "pendulum", PEND, 1, 1e-3, 3000, [0.5], PDP_PEND, sensor_fault={"bias": [b], "drift": [0.0], "onset": 0.3}
    )
    out = ref.simulate_reference(cfg)
    assert abs(out["error"][299][0]) < 1e-12
    # PD+ compensates gravity at the measured q_m = q + b, the plant feels g(q):
    # steady state Kp (r - q - b) + G (sin(q + b) - sin q) = 0
    from scipy.optimize import brentq

    G = (1.0 / PEND["N"]) * (PEND["M"] / 2.0 + PEND["m"]) * PEND["g"] * PEND["L"]
    q_ss = brentq(lambda x: 20.0 * (0.5 - x - b) + G * (math.sin(x + b) - math.sin(x)), -1.0, 1.0)
    assert abs(out["q"][-1][0] - q_ss) < 1e-3 * b
    assert abs(out["q"][-1][0] - q_ss) < abs(q_ss - (0.5 - b))  # gravity mismatch is visible


def test_parameter_fault_only_true_plant():
    cfg = _cfg(
        "pendulum", PEND, 1, 1e-3, 1000, [0.5], PDP_PEND, parameter_fault={"name": "m", "delta": 0.1, "onset": 0.4}
    )
    out = ref.simulate_reference(cfg)
    # tick 400 is the first tick whose step uses the faulted plant -> q differs from tick 401 on
    assert all(out["q"][k] == out["q_n"][k] for k in range(401))
    assert abs(out["q"][402][0] - out["q_n"][402][0]) > 0.0
    assert all(abs(qn[0] - 0.5) < 1e-12 for qn in out["q_n"])


PEND_GAINS = {"zeta": [1.0], "omega_n": [10.0], "lambdas": [_poly_from_roots([-40.0] * 4)]}  # GPI and FTC
GPI_PEND = {"kind": "gpi", **PEND_GAINS, "discretization": "euler", "observer_input": "commanded"}
FTC_PEND_TORQUE = {**PEND_GAINS, "discretization": "zoh", "injection": "torque", "observer_input": "ftc_output"}


@pytest.mark.parametrize("disc,obs_in", [("euler", "commanded"), ("zoh", "applied")])
def test_gpi_rejects_step_fault(disc, obs_in):
    nominal = dict(GPI_PEND, discretization=disc, observer_input=obs_in)
    cfg = _pendulum_step_fault(3000, nominal, 0.4, 1.0)
    out = ref.simulate_reference(cfg)
    assert all(math.isfinite(x[0]) for x in out["q"])
    assert max(abs(e[0]) for e in out["error"][1000:]) > 1e-3  # the fault does kick the loop
    assert abs(out["error"][-1][0]) < 1e-5  # ... and is rejected
    # the nominal model (same controller, no fault) reaches the reference too
    assert abs(out["q_n"][-1][0] - 0.5) < 1e-5


# Reference injection feeds tau_FTC through Kp, so the literal eq. (13) loop is only stable for a
# small Kp (with Kp = 20 it diverges); the torque injection works with the stiff PD+.
@pytest.mark.parametrize(
    "injection,obs_in,kp,kv",
    [
        ("torque", "ftc_output", 20.0, 2.0),
        ("torque", "applied_torque", 20.0, 2.0),
        ("reference", "ftc_output", 1.0, 0.2),
        ("reference", "applied_torque", 1.0, 0.2),
    ],
)
def test_ftc_detects_and_compensates_step_fault(injection, obs_in, kp, kv):
    f, onset = 0.4, 1.0
    ftc = {**PEND_GAINS, "discretization": "euler", "injection": injection, "observer_input": obs_in, "threshold": 0.5}
    pdp = {"kind": "pdplus", "kp": [kp], "kv": [kv]}
    cfg = _pendulum_step_fault(3000, pdp, f, onset, ftc=ftc)
    out = ref.simulate_reference(cfg)
    k0 = int(round(onset / 1e-3))
    # before the fault q == q_n exactly, so the outer loop is silent
    assert all(out["q"][k] == out["q_n"][k] for k in range(k0 + 1))
    assert all(z == [0.0] for z in out["zhat1"][: k0 + 2])
    assert not any(out["alarm"][: k0 + 2])
    t_a = out["first_alarm_time"]
    assert t_a is not None and onset < t_a < onset + 0.2
    assert out["alarm"][int(round(t_a / 1e-3))]
    # the FTC removes the f/Kp offset left by PD+ alone
    assert abs(out["error"][-1][0]) < 0.01 * f / kp
    # the injection itself, recomputed from the records at a tick after the fault
    k = k0 + 50
    q, qd, tf = out["q"][k][0], out["qd"][k][0], out["tau_ftc"][k][0]
    G = (1.0 / PEND["N"]) * (PEND["M"] / 2.0 + PEND["m"]) * PEND["g"] * PEND["L"] * math.sin(q)
    if injection == "reference":
        expected = kp * (0.5 + tf - q) - kv * qd + G
    else:
        expected = kp * (0.5 - q) - kv * qd + G + tf
    assert tf != 0.0 and out["tau_cmd"][k][0] == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_saturation_and_non_finite_input():
    n = 1
    cfg = _cfg(
        "pendulum",
        PEND,
        n,
        1e-3,
        200,
        [0.5],
        PDP_PEND,
        tau_max=[0.3],
        q0=[0.0],
        sensor_fault={"bias": [float("nan")], "drift": [0.0], "onset": 0.1},
    )
    out = ref.simulate_reference(cfg)
    assert all(abs(t[0]) <= 0.3 for t in out["tau_applied"])
    assert out["tau_cmd"][0][0] == pytest.approx(20.0 * 0.5)  # Kp r (g(0) = 0)
    assert out["tau_applied"][0][0] == 0.3
    assert out["status"][99] == "ok" and out["status"][100] == "non_finite_input"
    assert all(t == out["tau_applied"][99] for t in out["tau_applied"][100:])
    assert all(math.isfinite(x[0]) for x in out["q"])


def test_outer_observer_is_predictor_form():
    """Rebuild the FTC observer from the records: zhat1 at tick k+1 = row 3 of Phi x_k + G_u u_k + G_y y_k."""
    dt = 1e-3
    lam = PEND_GAINS["lambdas"][0]
    ftc = dict(FTC_PEND_TORQUE, threshold=INF)
    cfg = _cfg(
        "pendulum",
        PEND,
        1,
        dt,
        400,
        [0.5],
        PDP_PEND,
        ftc=ftc,
        actuator_fault={"shape": "ramp", "magnitude": [2.0], "onset": 0.1, "frequency": 0.0},
    )
    out = ref.simulate_reference(cfg)
    assert out["first_alarm_time"] is None
    Phi, Gu, Gy = (np.array(M) for M in ref.observer_matrices(lam, dt, "zoh"))
    x = np.zeros(4)
    for k in range(400):
        assert out["zhat1"][k][0] == pytest.approx(x[2], rel=1e-9, abs=1e-12)
        y = out["q"][k][0] - out["q_n"][k][0]
        u = out["tau_ftc"][k][0] / PEND_H
        x = Phi @ x + Gu * u + Gy * y
    assert abs(out["zhat1"][-1][0]) > 1.0


def test_nominal_model_params_differ_from_the_plant():
    """cfg['model'] is what the controllers and the nominal loop use; only the plant has friction."""
    plant = dict(PEND, B=0.05, Fc=0.0)
    model = dict(PEND, B=0.0, Fc=0.0, m=0.25)
    cfg = _cfg("pendulum", plant, 1, 1e-3, 1500, [0.5], PDP_PEND, model={"params": model})
    out = ref.simulate_reference(cfg)
    # the nominal model (no friction, its own m) sits on the reference: PD+ compensates its gravity
    assert all(abs(qn[0] - 0.5) < 1e-12 for qn in out["q_n"])
    # the true plant (m = 0.2) feels the model's gravity compensation: a static offset
    G = lambda p: (1.0 / p["N"]) * (p["M"] / 2.0 + p["m"]) * p["g"] * p["L"]
    from scipy.optimize import brentq

    q_ss = brentq(lambda x: 20.0 * (0.5 - x) + G(model) * math.sin(x) - G(plant) * math.sin(x), -1.0, 1.5)
    assert abs(out["q"][-1][0] - q_ss) < 1e-4
    # the same cfg without 'model' uses the plant's params for everything
    cfg_same = _cfg("pendulum", plant, 1, 1e-3, 1500, [0.5], PDP_PEND)
    cfg_explicit = _cfg("pendulum", plant, 1, 1e-3, 1500, [0.5], PDP_PEND, model={"params": plant})
    assert ref.simulate_reference(cfg_same)["q"] == ref.simulate_reference(cfg_explicit)["q"]
    # a parameter fault changes the plant's value, not the model's
    cfg_pf = _cfg(
        "pendulum",
        plant,
        1,
        1e-3,
        600,
        [0.5],
        PDP_PEND,
        model={"params": model},
        parameter_fault={"name": "m", "delta": 0.05, "onset": 0.3},
    )
    out_pf = ref.simulate_reference(cfg_pf)
    cfg_ref = _cfg(
        "pendulum",
        dict(plant, m=0.25),
        1,
        1e-3,
        600,
        [0.5],
        PDP_PEND,
        model={"params": model},
        q0=out_pf["q"][300],
        qd0=out_pf["qd"][300],
    )
    cfg_ref["q_d"] = cfg_ref["q_d"][:300]
    cfg_ref["steps"] = 300
    assert abs(ref.simulate_reference(cfg_ref)["q"][-1][0] - out_pf["q"][-1][0]) < 1e-12


def test_per_joint_threshold():
    ftc = dict(FTC_PEND_TORQUE, threshold=[0.5])
    cfg = _pendulum_step_fault(2000, PDP_PEND, 0.4, 1.0, ftc=ftc)
    a = ref.simulate_reference(cfg)
    b = ref.simulate_reference(dict(cfg, ftc=dict(ftc, threshold=0.5)))
    assert a["alarm"] == b["alarm"] and a["first_alarm_time"] == b["first_alarm_time"] is not None
