"""The closed loop computed by the C++ kernel (gpiftc.simulate) equals the independent plain-Python
oracle tests/reference_impl.py tick for tick (docs/discrete-equations.md is the contract)."""

import os
import sys

import numpy as np
import pytest

import gpiftc
from core_calls import parameter_names

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference_impl as ref  # noqa: E402


def _vec(v, n):
    return [float(x) for x in np.broadcast_to(np.asarray(v, dtype=float), (n,))]


def scenario_to_cfg(sc: gpiftc.Scenario) -> dict:
    """The oracle configuration of a gpiftc.Scenario."""
    n = sc.plant.dof
    kind = sc.plant.kind
    names = parameter_names(kind)
    spec = sc.to_spec()
    q_d, qd_d, qdd_d = sc.reference()
    cfg = {
        "plant": {"kind": kind, "params": dict(zip(names, sc.plant.values()))},
        "model": {"params": dict(zip(names, sc.design_model.values()))},
        "integrator": sc.integrator,
        "dt": sc.dt,
        "steps": sc.steps,
        "q_d": q_d.tolist(),
        "qd_d": qd_d.tolist(),
        "qdd_d": qdd_d.tolist(),
        "q0": _vec(spec.nominal.q0, n),
        "qd0": _vec(spec.nominal.dq0, n),
        "tau_max": _vec(sc.tau_max, n),
        "noise_std": _vec(sc.noise_std, n),
        "seed": int(sc.seed),
    }
    nom = sc.nominal
    if isinstance(nom, gpiftc.PdPlus):
        cfg["nominal"] = {"kind": "pdplus", "kp": _vec(nom.kp, n), "kv": _vec(nom.kv, n)}
    elif isinstance(nom, gpiftc.ComputedTorque):
        cfg["nominal"] = {
            "kind": "computed_torque",
            "kp": _vec(nom.kp, n),
            "kv": _vec(nom.kv, n),
            "compensate_friction": nom.compensate_friction,
        }
    else:
        cfg["nominal"] = {
            "kind": "gpi",
            "zeta": _vec(nom.zeta, n),
            "omega_n": _vec(nom.omega_n, n),
            "lambdas": _channels(nom.observer, n),
            "discretization": nom.discretization,
            "observer_input": nom.observer_input,
        }
    if sc.ftc is None:
        cfg["ftc"] = None
    else:
        f = sc.ftc
        cfg["ftc"] = {
            "zeta": _vec(f.zeta, n),
            "omega_n": _vec(f.omega_n, n),
            "lambdas": _channels(f.observer, n),
            "discretization": f.discretization,
            "injection": f.injection,
            "observer_input": f.observer_input,
            "threshold": _vec(f.threshold, n),
            "detection": f.detection,
        }
    a = sc.actuator_fault
    cfg["actuator_fault"] = (
        None
        if a is None
        else {"shape": a.shape, "magnitude": _vec(a.magnitude, n), "onset": a.onset, "frequency": a.frequency}
    )
    s = sc.sensor_fault
    cfg["sensor_fault"] = None if s is None else {"bias": _vec(s.bias, n), "drift": _vec(s.drift, n), "onset": s.onset}
    p = sc.parameter_fault
    cfg["parameter_fault"] = None if p is None else {"name": p.name, "delta": p.delta, "onset": p.onset}
    d = sc.disturbance
    cfg["disturbance"] = (
        None
        if d is None
        else {
            "offset": _vec(d.offset, n),
            "amplitude": _vec(d.amplitude, n),
            "frequency": d.frequency,
            "phase": d.phase,
        }
    )
    return cfg


def _channels(obs, n):
    lam = [list(c) for c in obs.lambdas]
    return lam * n if len(lam) == 1 else lam


# ----------------------------------------------------------------------------- the comparison
ABS = 1e-9  # q, q_n, tau_cmd, tau_applied, tau_ftc
REL = 1e-9  # zhat1, relative to its scale over the run


def compare(sc: gpiftc.Scenario):
    """Run both; compare every tick while both are finite. Returns (result, oracle output)."""
    sc = sc.replace(decimation=1)
    res = gpiftc.simulate(sc)
    out = ref.simulate_reference(scenario_to_cfg(sc))
    rows = len(res.t)
    assert rows == res.summary.steps_run
    assert rows == sc.steps, "the scenario was meant to stay finite"
    o = {
        k: np.asarray(out[k][:rows], dtype=float)
        for k in ("t", "q", "qd", "q_d", "q_n", "error", "tau_cmd", "tau_applied", "tau_ftc", "zhat1", "fault_estimate")
    }
    finite = np.ones(rows, dtype=bool)
    for k in ("q", "q_n", "tau_cmd", "tau_applied", "tau_ftc", "zhat1", "fault_estimate"):
        finite &= np.isfinite(getattr(res, k)).all(axis=1) & np.isfinite(o[k]).all(axis=1)
    last = rows if finite.all() else int(np.argmin(finite))
    assert last == rows, f"non-finite values from tick {last}"
    np.testing.assert_array_equal(res.t, o["t"])
    np.testing.assert_array_equal(res.q_d, o["q_d"])
    for k in ("q", "q_n", "tau_cmd", "tau_applied", "tau_ftc"):
        np.testing.assert_allclose(getattr(res, k), o[k], rtol=0, atol=ABS, err_msg=k)
    np.testing.assert_allclose(res.dq, o["qd"], rtol=0, atol=1e3 * ABS, err_msg="qd")
    np.testing.assert_allclose(res.tracking_error, o["error"], rtol=0, atol=ABS, err_msg="error")
    zscale = max(1.0, float(np.max(np.abs(o["zhat1"]))))
    np.testing.assert_allclose(res.zhat1, o["zhat1"], rtol=0, atol=REL * zscale, err_msg="zhat1")
    fscale = max(1.0, float(np.max(np.abs(o["fault_estimate"]))))
    np.testing.assert_allclose(
        res.fault_estimate, o["fault_estimate"], rtol=0, atol=REL * fscale, err_msg="fault_estimate"
    )
    np.testing.assert_array_equal(res.alarm, np.asarray(out["alarm"][:rows], dtype=bool))
    # the summary from the records
    s = res.summary
    assert s.first_alarm_time == out["first_alarm_time"]
    assert s.max_error_deg == pytest.approx(np.degrees(np.max(np.abs(o["q"] - o["q_d"]))), rel=1e-9)
    assert s.max_nominal_error_deg == pytest.approx(np.degrees(np.max(np.abs(o["q"] - o["q_n"]))), rel=1e-6, abs=1e-9)
    assert s.max_tau_commanded == pytest.approx(np.max(np.abs(o["tau_cmd"])), rel=1e-9)
    assert s.max_tau_applied == pytest.approx(np.max(np.abs(o["tau_applied"])), rel=1e-9)
    assert s.bounded and s.non_finite_ticks == 0
    return res, out


PD_1K = gpiftc.PdPlus(100.0, 5.0)  # the paper's K_v = 50 needs dt <= 1e-4 on the pendulum (H = 0.0079)
FAULT = gpiftc.ActuatorFault(0.5, onset=5.0)
ARM = dict(
    plant=gpiftc.PlanarArm(),
    dt=1e-3,
    trajectory=gpiftc.Sinusoid(amplitude=[0.5, 0.8], frequency=0.3),
    tau_max=[50.0, 10.0],
    limits=gpiftc.Limits(torque=[50.0, 10.0]),
    disturbance=gpiftc.Disturbance(offset=[0.1, 0.0], amplitude=[0.2, 0.1], frequency=0.7, phase=0.3),
)

CASES = {
    # PD+ inner, the default FTC (reference injection, ftc_output), every fault kind at once.
    "pendulum-pd-reference-all-faults": gpiftc.Scenario(
        dt=1e-3,
        nominal=PD_1K,
        actuator_fault=gpiftc.ActuatorFault(0.5, onset=4.0),
        sensor_fault=gpiftc.SensorFault(bias=0.01, drift=0.001, onset=8.0),
        parameter_fault=gpiftc.ParameterFault("m", 0.2, onset=12.0),
    ),
    # the same at the default 10 kHz with the paper's gains and fault sizes (shorter: the oracle is slow)
    "pendulum-pd-reference-all-faults-dt1e-4": gpiftc.Scenario(
        dt=1e-4,
        duration=4.0,
        actuator_fault=gpiftc.ActuatorFault(3.4, onset=0.5),
        sensor_fault=gpiftc.SensorFault(bias=0.01, drift=0.002, onset=1.5),
        parameter_fault=gpiftc.ParameterFault("m", 0.5, onset=2.5),
    ),
    # GPI inner (ZOH, commanded input), sinusoidal disturbance and a step fault
    "pendulum-gpi-zoh": gpiftc.Scenario(dt=1e-3, nominal=gpiftc.GpiController(), actuator_fault=FAULT),
    # both observers forward Euler
    "pendulum-gpi-euler-ftc-euler": gpiftc.Scenario(
        dt=1e-3,
        nominal=gpiftc.GpiController(discretization="euler"),
        ftc=gpiftc.Ftc(discretization="euler"),
        actuator_fault=FAULT,
    ),
    # torque injection with the error-dynamics observer input
    "pendulum-pd-torque-applied": gpiftc.Scenario(
        dt=1e-3,
        nominal=PD_1K,
        ftc=gpiftc.Ftc(injection="torque", observer_input="applied_torque"),
        actuator_fault=FAULT,
    ),
    # torque injection with eq. (13) read literally: tau_FTC and zhat1 grow slowly; 12 s
    "pendulum-pd-torque-ftc-output": gpiftc.Scenario(
        dt=1e-3, duration=12.0, nominal=PD_1K, ftc=gpiftc.Ftc(injection="torque"), actuator_fault=FAULT
    ),
    # reference injection + applied_torque: the loop gain is multiplied by K_p, stable for K_p = 1.
    # (With K_p = 100 the loop chatters against the saturation from t = 0 and round-off differences
    # pass 1e-9 after ~0.03 s; that combination is not compared.)
    "pendulum-pd-reference-applied": gpiftc.Scenario(
        dt=1e-3, nominal=gpiftc.PdPlus(1.0, 0.2), ftc=gpiftc.Ftc(observer_input="applied_torque"), actuator_fault=FAULT
    ),
    # saturation active (~3% of the ticks, in the nominal model too), GPI observer fed the applied torque
    "pendulum-gpi-applied-saturated": gpiftc.Scenario(
        dt=1e-3,
        nominal=gpiftc.GpiController(observer_input="applied"),
        tau_max=0.06,
        actuator_fault=gpiftc.ActuatorFault(0.01, onset=5.0),
    ),
    # saturation with PD+, and a designer's model that differs from the plant (Scenario.model)
    "pendulum-pd-saturated-model-mismatch": gpiftc.Scenario(
        dt=1e-3,
        nominal=PD_1K,
        tau_max=0.06,
        model=gpiftc.Pendulum(M=0.09, m=0.045, B=0.005, Fc=0.0),
        actuator_fault=gpiftc.ActuatorFault(0.01, onset=5.0),
    ),
    # semi-implicit Euler plant integrator, rest-to-rest motion, ramp fault
    "pendulum-pd-semi-implicit-euler-ramp": gpiftc.Scenario(
        dt=1e-3,
        nominal=PD_1K,
        integrator="semi_implicit_euler",
        trajectory=gpiftc.RestToRest(start=0.0, goal=1.0, duration=4.0, t0=1.0),
        actuator_fault=gpiftc.ActuatorFault(0.02, onset=3.0, shape="ramp"),
    ),
    # the arm: PD+ inner, default FTC with per-joint thresholds, every fault kind
    "arm-pd-reference-all-faults": gpiftc.Scenario(
        nominal=gpiftc.PdPlus([100.0, 50.0], [10.0, 2.0]),
        ftc=gpiftc.Ftc(threshold=[0.5, 2.0]),
        actuator_fault=gpiftc.ActuatorFault([2.0, -1.0], onset=5.0),
        sensor_fault=gpiftc.SensorFault(bias=[0.005, -0.003], drift=[0.0, 0.001], onset=9.0),
        parameter_fault=gpiftc.ParameterFault("m2", 0.5, onset=13.0),
        **ARM,
    ),
    # measurement noise (the specified generator of random.hpp) with the prefilter-free default FTC
    "pendulum-pd-reference-noise": gpiftc.Scenario(
        dt=1e-3, nominal=PD_1K, noise_std=1e-5, seed=12345, actuator_fault=FAULT
    ),
    # the arm: GPI inner, torque injection, sinusoidal fault
    "arm-gpi-torque-sinusoid-fault": gpiftc.Scenario(
        nominal=gpiftc.GpiController(zeta=2.0, omega_n=20.0),
        ftc=gpiftc.Ftc(injection="torque", zeta=2.0, omega_n=20.0),
        actuator_fault=gpiftc.ActuatorFault([2.0, -1.0], onset=5.0, shape="sinusoid", frequency=0.5),
        noise_std=[1e-5, 2e-5],
        seed=7,
        **ARM,
    ),
    # computed-torque inner loop, the default FTC, the default model (no friction: none compensated)
    "pendulum-ct-reference": gpiftc.Scenario(
        dt=1e-3, duration=8.0, nominal=gpiftc.ComputedTorque(), actuator_fault=FAULT
    ),
    # computed torque on the exact model with its friction compensated, torque injection
    "pendulum-ct-friction-torque-applied": gpiftc.Scenario(
        dt=1e-3,
        duration=8.0,
        model=gpiftc.Pendulum(),
        nominal=gpiftc.ComputedTorque(compensate_friction=True),
        ftc=gpiftc.Ftc(injection="torque", observer_input="applied_torque"),
        actuator_fault=FAULT,
    ),
    # the arm: computed torque with per-joint gains and friction compensated, every fault kind
    "arm-ct-reference-all-faults": gpiftc.Scenario(
        duration=12.0,
        model=gpiftc.PlanarArm(),
        nominal=gpiftc.ComputedTorque([400.0, 100.0], [40.0, 20.0], compensate_friction=True),
        actuator_fault=gpiftc.ActuatorFault([2.0, -1.0], onset=3.0),
        sensor_fault=gpiftc.SensorFault(bias=[0.005, -0.003], drift=[0.0, 0.001], onset=6.0),
        parameter_fault=gpiftc.ParameterFault("m2", 0.5, onset=9.0),
        **ARM,
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_kernel_equals_oracle(name):
    sc = CASES[name]
    assert sc.duration >= 4.0
    res, out = compare(sc)
    # the scenario does exercise what its name says
    if sc.actuator_fault is not None or sc.parameter_fault is not None or sc.sensor_fault is not None:
        assert np.max(np.abs(res.tau_ftc)) > 0.0
    if "saturated" in name:
        assert np.any(np.abs(res.tau_cmd) > np.asarray(sc.tau_max))
        assert np.max(np.abs(res.tau_applied)) == pytest.approx(np.max(sc.tau_max))


def test_nominal_loop_without_ftc_equals_oracle():
    sc = gpiftc.Scenario(dt=1e-3, duration=6.0, nominal=PD_1K, ftc=None, actuator_fault=FAULT)
    res, out = compare(sc)
    assert np.all(res.tau_ftc == 0.0) and np.all(res.zhat1 == 0.0) and not res.alarm.any()
    assert out["first_alarm_time"] is None


def test_scenario_to_cfg_uses_the_nominal_model():
    sc = gpiftc.Scenario(duration=0.5)
    cfg = scenario_to_cfg(sc)
    assert cfg["plant"]["params"]["B"] == sc.plant.B > 0 and cfg["plant"]["params"]["Fc"] == sc.plant.Fc > 0
    assert cfg["model"]["params"]["B"] == 0.0 and cfg["model"]["params"]["Fc"] == 0.0
    assert cfg["model"]["params"]["m"] == sc.plant.m
    assert cfg["steps"] == 5000 and len(cfg["q_d"]) == 5000
    model = gpiftc.Pendulum(m=0.07)
    assert scenario_to_cfg(sc.replace(model=model))["model"]["params"] == dict(
        zip(parameter_names("pendulum"), model.values())
    )
