"""Scenario.nominal_integrator: the integrator of the nominal model that gives q_n (the FTC's
internal nominal closed loop), apart from the plant's. The default (same_as_plant) is the plant's
integrator, bit for bit; semi_implicit_euler is checked against an independent semi-implicit Euler
loop over the model's public dynamics (gpiftc.dynamics), and the checks name the field."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import gpiftc
from gpiftc import dynamics
from gpiftc.simulate import simulate_batch


def _sie_nominal_loop(sc: gpiftc.Scenario, torque) -> tuple:
    """q_n, τ_n of the nominal closed loop by semi-implicit Euler, written here: τ_n,k = sat(torque(q_n,k,
    q̇_n,k, k)), q̇_n,k+1 = q̇_n,k + dt q̈(q_n,k, q̇_n,k, τ_n,k), q_n,k+1 = q_n,k + dt q̇_n,k+1, on the design model."""
    model, dt = sc.design_model, sc.dt
    q, dq = (np.array(v, dtype=float) for v in sc.initial_state())
    tau_max = np.asarray(sc.tau_max, dtype=float)
    qs, taus = [], []
    for k in range(sc.steps):
        tau = np.clip(torque(model, q, dq, k), -tau_max, tau_max)
        qs.append(q.copy())
        taus.append(tau)
        dq = dq + dt * dynamics.forward_dynamics(model, q, dq, tau)
        q = q + dt * dq
    return np.array(qs), np.array(taus)


def test_default_is_the_plants_integrator():
    sc = gpiftc.Scenario()
    assert sc.nominal_integrator == "same_as_plant"
    assert sc.nominal_model_integrator == "rk4"
    assert sc.replace(integrator="semi_implicit_euler").nominal_model_integrator == "semi_implicit_euler"
    assert sc.replace(nominal_integrator="semi_implicit_euler").nominal_model_integrator == "semi_implicit_euler"
    assert sc.to_spec().nominal.nominal_integrator.name == "same_as_plant"


@pytest.mark.parametrize("plant_integrator", ["rk4", "semi_implicit_euler"])
def test_same_as_plant_is_bit_identical_to_naming_the_plants_integrator(plant_integrator):
    sc = gpiftc.Scenario(
        duration=12.0, integrator=plant_integrator, actuator_fault=gpiftc.ActuatorFault(magnitude=3.4, onset=10.0)
    )
    a = gpiftc.simulate(sc)
    b = gpiftc.simulate(sc.replace(nominal_integrator=plant_integrator))
    for name in ("q", "q_n", "tau_applied", "zhat1"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.summary.first_alarm_time == b.summary.first_alarm_time


def test_unknown_nominal_integrator_is_refused_by_name():
    with pytest.raises(ValueError, match="nominal_integrator.*'euler'"):
        gpiftc.Scenario(nominal_integrator="euler")
    with pytest.raises(ValueError, match="nominal_integrator"):
        gpiftc.Scenario(nominal_integrator=1)
    with pytest.raises(ValueError, match="nominal_integrator.*'heun'"):
        gpiftc.Scenario.from_dict({"nominal_integrator": "heun"})


def test_from_dict_takes_the_field():
    sc = gpiftc.Scenario.from_dict({"nominal_integrator": "semi_implicit_euler", "duration": 1.0})
    assert sc.nominal_integrator == "semi_implicit_euler" and sc.integrator == "rk4"


def test_pendulum_nominal_model_on_semi_implicit_euler_matches_an_independent_loop():
    # PD+ on one joint has no Coriolis term: τ = K_p (q_d − q) + K_v (q̇_d − q̇) + H q̈_d + g(q)
    sc = gpiftc.Scenario(duration=2.0, nominal_integrator="semi_implicit_euler")
    q_d, qd_d, qdd_d = sc.reference()
    kp, kv = sc.nominal.kp, sc.nominal.kv

    def pd_plus(model, q, dq, k):
        feedforward = dynamics.inertia(model, q) @ qdd_d[k] + dynamics.gravity(model, q)
        return kp * (q_d[k] - q) + kv * (qd_d[k] - dq) + feedforward

    q_ref, tau_ref = _sie_nominal_loop(sc, pd_plus)
    q_n, tau_n = gpiftc.nominal_trajectory(sc)
    assert np.max(np.abs(q_n - q_ref)) < 1e-12
    assert np.max(np.abs(tau_n - tau_ref)) < 1e-9
    # and it is not RK4: the two nominal trajectories differ, by O(dt)
    q_rk4, _ = gpiftc.nominal_trajectory(sc.replace(nominal_integrator="same_as_plant"))
    gap = np.max(np.abs(q_n - q_rk4))
    assert 0 < gap < 1e-3


def test_the_run_uses_the_nominal_models_integrator_and_the_plant_its_own():
    sc = gpiftc.Scenario(duration=2.0, decimation=1, nominal_integrator="semi_implicit_euler")
    r = gpiftc.simulate(sc)
    q_n, _ = gpiftc.nominal_trajectory(sc)
    assert np.array_equal(r.q_n, q_n)  # the controller's q_n is the semi-implicit Euler nominal loop
    plant_sie = gpiftc.simulate(sc.replace(integrator="semi_implicit_euler", nominal_integrator="semi_implicit_euler"))
    assert not np.array_equal(r.q, plant_sie.q)  # the plant stayed on RK4


def test_batch_does_not_share_a_nominal_trajectory_across_nominal_integrators():
    base = gpiftc.Scenario(duration=12.0, actuator_fault=gpiftc.ActuatorFault(magnitude=3.4, onset=10.0))
    runs = [base, base.replace(nominal_integrator="semi_implicit_euler"), base.replace(nominal_integrator="rk4")]
    batch = simulate_batch(runs, threads=1)
    for i, sc in enumerate(runs):
        assert batch["max_error_deg"][i] == gpiftc.simulate(sc).summary.max_error_deg
    assert batch["max_error_deg"][0] == batch["max_error_deg"][2]
    assert batch["max_error_deg"][0] != batch["max_error_deg"][1]


def _panda():
    robots = pytest.importorskip("gpiftc.robots")
    try:
        robots.robots_module()
        return gpiftc.Urdf(robots.example_robot_urdf("panda"), joints=robots.EXAMPLE_ROBOTS["panda"][1])
    except (robots.RobotsExtraMissing, ImportError) as e:
        pytest.skip(str(e))


def test_panda_nominal_model_on_semi_implicit_euler_matches_an_independent_loop():
    # computed torque: τ = H(q)(q̈_d + K_v (q̇_d − q̇) + K_p (q_d − q)) + C(q, q̇) q̇ + g(q), on the
    # design model (the Panda without friction), Pinocchio behind gpiftc.dynamics
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = gpiftc.Scenario(
            plant=_panda(), nominal=gpiftc.ComputedTorque(), duration=0.03, nominal_integrator="semi_implicit_euler"
        )
    q_d, qd_d, qdd_d = sc.reference()
    kp, kv = sc.nominal.kp, sc.nominal.kv

    def computed_torque(model, q, dq, k):
        v = qdd_d[k] + kv * (qd_d[k] - dq) + kp * (q_d[k] - q)
        return dynamics.inertia(model, q) @ v + dynamics.bias(model, q, dq)

    q_ref, tau_ref = _sie_nominal_loop(sc, computed_torque)
    q_n, tau_n = gpiftc.nominal_trajectory(sc)
    assert q_n.shape == q_ref.shape == (300, 7)
    assert np.max(np.abs(q_n - q_ref)) < 1e-12
    assert np.max(np.abs(tau_n - tau_ref)) < 1e-9
    assert np.max(np.abs(q_n - q_n[0])) > 1e-5  # the nominal model moved
