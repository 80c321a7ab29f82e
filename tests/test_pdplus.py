"""PD+ (eqs. 20-21) under a constant actuator fault: the steady state of
H q̈ + g(q) + B q̇ = K_p (q_d - q) - K_v q̇ + g(q) + f is q - q_d = K_p⁻¹ f (the plant's g equals the
nominal model's, which only lacks the friction, and q̇ -> 0 so viscous friction vanishes)."""

import numpy as np
import pytest

import gpiftc
from gpiftc import ActuatorFault, Constant, Limits, PdPlus, Pendulum, PlanarArm, Scenario


def _run(plant, nominal, value, f, onset, duration, dt=1e-4):
    sc = Scenario(
        plant=plant,
        nominal=nominal,
        ftc=None,
        trajectory=Constant(value),
        disturbance=None,
        actuator_fault=ActuatorFault(magnitude=f, onset=onset),
        tau_max=np.inf,
        limits=Limits(error_deg=180.0, torque=np.inf),
        dt=dt,
        duration=duration,
        decimation=100,
    )
    r = gpiftc.simulate(sc)
    assert r.summary.bounded
    return sc, r


@pytest.mark.parametrize("f", [3.4, -1.0, 0.25])
@pytest.mark.parametrize("kp,kv", [(100.0, 50.0), (40.0, 10.0), (250.0, 50.0)])
def test_pendulum_steady_state_error_is_f_over_kp(f, kp, kv):
    plant = Pendulum(Fc=0.0)  # viscous B = 0.01 stays
    onset = 1.0
    sc, r = _run(plant, PdPlus(kp, kv), 0.4, f, onset, duration=onset + 8.0)
    e = r.q[:, 0] - 0.4
    assert np.all(np.abs(e[r.t < onset]) < 1e-12)  # on the reference before the fault
    assert e[-1] == pytest.approx(f / kp, rel=0.01)
    assert np.abs(r.dq[-1, 0]) < 1e-3 * abs(f / kp)
    # the nominal model knows nothing of the fault
    np.testing.assert_allclose(r.q_n[:, 0], 0.4, atol=1e-12)


def test_arm_steady_state_error_per_joint():
    arm = PlanarArm()  # Fc1 = Fc2 = 0 by default, viscous B1, B2
    assert arm.Fc1 == arm.Fc2 == 0.0
    kp, kv = np.array([120.0, 40.0]), np.array([30.0, 5.0])
    f = np.array([2.0, -0.6])
    value = [0.6, -0.3]
    sc, r = _run(arm, PdPlus(kp, kv), value, f, onset=0.5, duration=8.0)
    e = r.q[-1] - np.asarray(value)
    np.testing.assert_allclose(e, f / kp, rtol=0.01)
    # a fault on one joint only: the other joint returns to its reference
    sc, r = _run(arm, PdPlus(kp, kv), value, [0.0, 0.8], onset=0.5, duration=8.0)
    e = r.q[-1] - np.asarray(value)
    assert abs(e[0]) < 1e-3 * 0.8 / kp[1]
    assert e[1] == pytest.approx(0.8 / kp[1], rel=0.01)
