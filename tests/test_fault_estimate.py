"""The fault estimate f̂ [N m] (ControlOutput::fault_estimate) and detection in those units: closed
forms per nominal controller and injection, the trace and the summary, the per-plant defaults
(the pendulum keeps the paper's ±1 on ẑ₁; the arm detects on f̂), and bad input."""

import math

import numpy as np
import pytest

import gpiftc
from gpiftc import dynamics

PAPER_FAULT = 3.4


def _pendulum(ftc=None, **kw):
    kw.setdefault("decimation", 1)
    return gpiftc.Scenario(
        ftc=ftc if ftc is not None else gpiftc.Ftc(),
        actuator_fault=gpiftc.ActuatorFault(magnitude=PAPER_FAULT, onset=10.0),
        **kw,
    )


def test_pendulum_reference_injection_is_kp_h_zhat1():
    """Eq. (12) read literally: ẑ₁ settles on f / (K_p H) (3.4 N m → 4.3), so f̂ = K_p H ẑ₁."""
    sc = _pendulum()
    r = gpiftc.simulate(sc)
    h = sc.design_model.inertia
    kp = sc.nominal.kp[0]
    np.testing.assert_allclose(r.fault_estimate, kp * h * r.zhat1, rtol=1e-12, atol=1e-15)
    assert r.zhat1[-1, 0] == pytest.approx(PAPER_FAULT / (kp * h), rel=0.05)
    assert r.fault_estimate[-1, 0] == pytest.approx(PAPER_FAULT, rel=0.05)
    assert r.summary.fault_estimate == pytest.approx(tuple(r.fault_estimate[-1]))
    assert r.summary.max_fault_estimate_after_onset > PAPER_FAULT * 0.9
    # Before t_f only the default 0.02 N m disturbance acts.
    assert r.summary.max_fault_estimate_before_onset < 0.05


@pytest.mark.parametrize(
    "nominal, gain",
    [
        (gpiftc.PdPlus(), lambda h, n: n.kp[0]),
        (gpiftc.ComputedTorque(), lambda h, n: h * n.kp[0]),
        (gpiftc.GpiController(), lambda h, n: h * n.omega_n[0] ** 2),
    ],
    ids=["pd_plus", "computed_torque", "gpi"],
)
def test_reference_stiffness_per_nominal_controller(nominal, gain):
    """f̂ = ∂τ/∂q_d H ẑ₁: K_p (PD+), H K_p (computed torque), H ωₙ² (GPI), H constant here."""
    sc = _pendulum(nominal=nominal, ftc=gpiftc.Ftc(injection="reference", observer_input="ftc_output"), duration=11.0)
    r = gpiftc.simulate(sc)
    h = sc.design_model.inertia
    np.testing.assert_allclose(r.fault_estimate, gain(h, nominal) * h * r.zhat1, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize(
    "ftc, dt",
    [
        (gpiftc.Ftc(injection="torque", observer_input="applied_torque"), 1e-4),
        (gpiftc.Ftc(injection="reference", observer_input="applied_torque"), 1e-5),  # stable below 1.58e-5 s
    ],
    ids=["torque_injection", "reference_injection"],
)
def test_torque_input_is_h_zhat1(ftc, dt):
    """With the torque input in the observer's model, f̂ = H ẑ₁, and it settles on the fault."""
    sc = _pendulum(ftc=ftc, dt=dt, decimation=int(round(1e-4 / dt)))
    r = gpiftc.simulate(sc)
    np.testing.assert_allclose(r.fault_estimate, sc.design_model.inertia * r.zhat1, rtol=1e-12, atol=1e-15)
    assert r.fault_estimate[-1, 0] == pytest.approx(PAPER_FAULT, rel=0.05)


def test_arm_fault_estimate_uses_h_of_q():
    """On the arm H(q) varies: f̂ = K_p H(q) ẑ₁ at each tick's measured q (noise-free: the true q)."""
    sc = gpiftc.Scenario(
        plant=gpiftc.PlanarArm(),
        actuator_fault=gpiftc.ActuatorFault(magnitude=(5.0, 0.0), onset=1.0),
        duration=2.0,
        decimation=97,
    )
    r = gpiftc.simulate(sc)
    kp = np.array(sc.nominal.kp if len(sc.nominal.kp) == 2 else sc.nominal.kp * 2)
    for k in range(0, len(r.t), 3):
        h = dynamics.inertia(sc.design_model, r.q[k])
        np.testing.assert_allclose(r.fault_estimate[k], kp * (h @ r.zhat1[k]), rtol=1e-9, atol=1e-12)


def test_pendulum_default_detection_is_the_papers():
    sc = gpiftc.Scenario()
    assert sc.ftc.detection == "zhat1" and sc.ftc.threshold == (1.0,)


def test_arm_detects_a_fault_the_papers_threshold_misses():
    """9 N m on the arm's shoulder: ẑ₁ ≈ f / (K_p H) stays below ±1, f̂ crosses 5 % of 150 N m."""
    fault = gpiftc.ActuatorFault(magnitude=(9.0, 0.0), onset=5.0)
    sc = gpiftc.Scenario(plant=gpiftc.PlanarArm(), actuator_fault=fault, duration=10.0, decimation=10)
    assert sc.ftc.detection == "fault_estimate" and sc.ftc.threshold == pytest.approx((7.5, 0.75))
    s = gpiftc.simulate(sc).summary
    assert not s.false_alarm and s.first_alarm_time is not None and 5.0 <= s.first_alarm_time < 5.5
    assert s.max_fault_estimate_before_onset < 7.5
    on_zhat = gpiftc.simulate(sc.replace(ftc=gpiftc.Ftc(detection="zhat1"))).summary
    assert on_zhat.first_alarm_time is None
    healthy = gpiftc.simulate(sc.replace(actuator_fault=None), record=False).summary
    assert healthy.first_alarm_time is None and not healthy.false_alarm


def test_threshold_follows_the_plant_and_the_signal():
    arm = gpiftc.PlanarArm()
    assert gpiftc.Scenario(plant=arm, ftc=gpiftc.Ftc(threshold=3.0)).ftc.threshold == (3.0,)
    on_zhat = gpiftc.Scenario(plant=arm, ftc=gpiftc.Ftc(detection="zhat1"))
    assert on_zhat.ftc.threshold == (1.0,)
    on_f = gpiftc.Scenario(ftc=gpiftc.Ftc(detection="fault_estimate"))  # what ±1 on ẑ₁ stands for
    kp_h = 100.0 * gpiftc.Pendulum().inertia
    assert on_f.ftc.threshold == pytest.approx((kp_h,))
    # Under another reading ẑ₁ is not the paper's: the pendulum detects on f̂ there.
    adrc = gpiftc.Scenario(ftc=gpiftc.Ftc(injection="torque", observer_input="applied_torque"))
    assert adrc.ftc.detection == "fault_estimate" and adrc.ftc.threshold == pytest.approx((kp_h,))
    around_ct = gpiftc.Scenario(nominal=gpiftc.ComputedTorque())
    assert around_ct.ftc.injection == "torque" and around_ct.ftc.observer_input == "applied_torque"
    assert around_ct.ftc.observer == gpiftc.ObserverDesign.bandwidth(100.0, order=3)
    assert around_ct.ftc.detection == "fault_estimate"
    # replace() keeps following the plant.
    moved = gpiftc.Scenario().replace(plant=arm)
    assert moved.ftc.detection == "fault_estimate" and moved.ftc.threshold == pytest.approx((7.5, 0.75))


def test_no_ftc_no_estimate():
    r = gpiftc.simulate(_pendulum().replace(ftc=None, duration=11.0))
    assert not np.any(r.fault_estimate)
    assert r.summary.max_fault_estimate_after_onset == 0.0


def test_step_controller_reports_it():
    c = gpiftc.Controller(gpiftc.Scenario(plant=gpiftc.PlanarArm()))
    out = c.step([0.1, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0])
    assert out["fault_estimate"].shape == (2,) and np.all(np.isfinite(out["fault_estimate"]))


@pytest.mark.parametrize("bad", ["ZHAT1", "torque", "", 1, None.__class__])
def test_bad_detection_names_the_field(bad):
    with pytest.raises(ValueError, match="ftc.detection"):
        gpiftc.Ftc(detection=bad)


def test_bad_threshold_names_the_field():
    for bad in (0.0, -1.0, math.nan, (1.0, -2.0)):
        with pytest.raises(ValueError, match="ftc.threshold"):
            gpiftc.Ftc(threshold=bad)
