"""The plant models and the fixed-step integrators (`_core.integrate_plant`) against scipy's solve_ivp
on the equations of docs/discrete-equations.md (eq. 19 and the Kelly-Santibanez arm)."""

import math
import os
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gpiftc
from gpiftc import _core
from core_calls import integrate_plant, parameter_names, plant_config

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference_impl as ref  # noqa: E402

TOL = 1e-6  # rad


# ----------------------------------------------------------------------------- right-hand sides
def pendulum_rhs(p: gpiftc.Pendulum, tau):
    """Eq. (19), written out independently of the library."""
    H = p.J + p.L**2 / p.N**2 * (p.M / 3.0 + p.m)
    G = (1.0 / p.N) * (p.M / 2.0 + p.m) * p.g * p.L

    def f(t, x):
        q, qd = x
        return [qd, (tau - G * math.sin(q) - p.B * qd - p.Fc * np.sign(qd)) / H]

    return f


def arm_rhs(a: gpiftc.PlanarArm, tau):
    def f(t, x):
        q1, q2, v1, v2 = x
        c2, s2 = math.cos(q2), math.sin(q2)
        H = np.array(
            [
                [
                    a.m1 * a.lc1**2 + a.m2 * (a.l1**2 + a.lc2**2 + 2 * a.l1 * a.lc2 * c2) + a.I1 + a.I2,
                    a.m2 * (a.lc2**2 + a.l1 * a.lc2 * c2) + a.I2,
                ],
                [a.m2 * (a.lc2**2 + a.l1 * a.lc2 * c2) + a.I2, a.m2 * a.lc2**2 + a.I2],
            ]
        )
        h = a.m2 * a.l1 * a.lc2 * s2
        C = np.array([[-h * v2, -h * (v1 + v2)], [h * v1, 0.0]])
        s12 = math.sin(q1 + q2)
        g = np.array(
            [(a.m1 * a.lc1 + a.m2 * a.l1) * a.g * math.sin(q1) + a.m2 * a.lc2 * a.g * s12, a.m2 * a.lc2 * a.g * s12]
        )
        fr = np.array([a.B1 * v1 + a.Fc1 * np.sign(v1), a.B2 * v2 + a.Fc2 * np.sign(v2)])
        v = np.array([v1, v2])
        acc = np.linalg.solve(H, np.asarray(tau) - C @ v - g - fr)
        return [v1, v2, acc[0], acc[1]]

    return f


def solve_piecewise(rhs_of, x0, dt, pieces):
    """pieces: [(steps, tau), ...], tau held over each piece. Returns the states at every tick."""
    xs = [np.asarray(x0, dtype=float)]
    t0 = 0.0
    for steps, tau in pieces:
        t_eval = t0 + dt * np.arange(1, steps + 1)
        sol = solve_ivp(rhs_of(tau), (t0, t_eval[-1]), xs[-1], t_eval=t_eval, method="DOP853", rtol=1e-10, atol=1e-12)
        assert sol.success
        xs.extend(sol.y.T)
        t0 = t_eval[-1]
    return np.array(xs)


def torque_table(pieces, n):
    return np.concatenate(
        [np.tile(np.atleast_1d(np.asarray(tau, dtype=float)), (steps, 1)) for steps, tau in pieces]
    ).reshape(-1, n)


def integrate(plant, pieces, q0, qd0, dt, integrator="rk4"):
    tau = torque_table(pieces, plant.dof)
    q, qd = integrate_plant(plant.kind, plant.values(), integrator, dt, list(q0), list(qd0), tau)
    assert q.shape == qd.shape == (len(tau) + 1, plant.dof)
    return q, qd


# ----------------------------------------------------------------------------- pendulum
@pytest.mark.parametrize(
    "plant",
    [gpiftc.Pendulum(B=0.0, Fc=0.0), gpiftc.Pendulum(L=0.5, M=0.3, m=0.2, N=1.0, J=0.01, g=9.81, B=0.0, Fc=0.0)],
    ids=["paper-frictionless", "direct-drive"],
)
@pytest.mark.parametrize("q0,qd0", [(1.0, 0.0), (-2.5, 0.7)])
def test_pendulum_free_response(plant, q0, qd0):
    dt, T = 1e-3, 8.0
    pieces = [(int(round(T / dt)), 0.0)]
    q, qd = integrate(plant, pieces, [q0], [qd0], dt)
    x = solve_piecewise(lambda tau: pendulum_rhs(plant, tau), [q0, qd0], dt, pieces)
    assert np.max(np.abs(q[:, 0] - x[:, 0])) < TOL
    assert np.max(np.abs(qd[:, 0] - x[:, 1])) < 1e-5
    assert np.ptp(q[:, 0]) > 0.5  # it does swing


def test_pendulum_free_response_with_viscous_friction_decays():
    plant = gpiftc.Pendulum(B=0.01, Fc=0.0)
    dt, T = 1e-3, 10.0
    pieces = [(int(round(T / dt)), 0.0)]
    q, qd = integrate(plant, pieces, [1.2], [0.0], dt)
    x = solve_piecewise(lambda tau: pendulum_rhs(plant, tau), [1.2, 0.0], dt, pieces)
    assert np.max(np.abs(q[:, 0] - x[:, 0])) < TOL
    assert abs(q[-1, 0]) < 0.5 * 1.2


@pytest.mark.parametrize(
    "plant", [gpiftc.Pendulum(B=0.0, Fc=0.0), gpiftc.Pendulum(B=0.01, Fc=0.0)], ids=["frictionless", "viscous"]
)
def test_pendulum_forced_piecewise_constant_torque(plant):
    dt = 1e-3
    pieces = [(1500, 0.005), (1000, -0.012), (2000, 0.02), (1500, 0.0), (1000, -0.004)]
    q, qd = integrate(plant, pieces, [0.2], [0.0], dt)
    x = solve_piecewise(lambda tau: pendulum_rhs(plant, tau), [0.2, 0.0], dt, pieces)
    assert np.max(np.abs(q[:, 0] - x[:, 0])) < TOL
    assert np.max(np.abs(qd[:, 0] - x[:, 1])) < 1e-5


def test_pendulum_with_coulomb_and_viscous_friction_velocity_stays_positive():
    """The default plant (B = Fc = 0.01) driven over the top: q̇ > 0 throughout, so sign(q̇) is smooth."""
    plant = gpiftc.Pendulum()
    assert plant.B > 0 and plant.Fc > 0
    dt = 1e-3
    pieces = [(2000, 0.05), (2000, 0.035), (2000, 0.06)]
    q, qd = integrate(plant, pieces, [0.0], [1.0], dt)
    x = solve_piecewise(lambda tau: pendulum_rhs(plant, tau), [0.0, 1.0], dt, pieces)
    assert np.min(x[:, 1]) > 0.5 and np.min(qd[:, 0]) > 0.5
    assert np.max(np.abs(q[:, 0] - x[:, 0])) < TOL
    # friction really acts: the frictionless plant ends elsewhere
    q_nf, _ = integrate(plant.without_friction(), pieces, [0.0], [1.0], dt)
    assert abs(q_nf[-1, 0] - q[-1, 0]) > 1.0


# ----------------------------------------------------------------------------- arm
@pytest.mark.parametrize("arm", [gpiftc.PlanarArm(), gpiftc.PlanarArm(B1=0.0, B2=0.0)], ids=["viscous", "frictionless"])
def test_arm_forced_response(arm):
    dt = 1e-3
    pieces = [(800, [1.0, 0.3]), (700, [-2.0, 0.5]), (1000, [0.0, -0.2]), (500, [3.0, 0.0])]
    q0, qd0 = [0.5, -0.4], [0.0, 0.3]
    q, qd = integrate(arm, pieces, q0, qd0, dt)
    x = solve_piecewise(lambda tau: arm_rhs(arm, tau), q0 + qd0, dt, pieces)
    assert np.max(np.abs(q - x[:, :2])) < TOL
    assert np.max(np.abs(qd - x[:, 2:])) < 1e-5
    assert np.ptp(q[:, 1]) > 0.3


def test_arm_free_response():
    arm = gpiftc.PlanarArm(B1=0.0, B2=0.0)
    dt = 1e-3
    pieces = [(4000, [0.0, 0.0])]
    q, qd = integrate(arm, pieces, [1.0, 0.5], [0.0, 0.0], dt)
    x = solve_piecewise(lambda tau: arm_rhs(arm, tau), [1.0, 0.5, 0.0, 0.0], dt, pieces)
    assert np.max(np.abs(q - x[:, :2])) < TOL


# ----------------------------------------------------------------------------- one step, exactly
@pytest.mark.parametrize("integrator", ["rk4", "semi_implicit_euler"])
@pytest.mark.parametrize("plant", [gpiftc.Pendulum(), gpiftc.PlanarArm(Fc1=0.3, Fc2=0.1)], ids=["pendulum", "arm"])
def test_integrators_equal_the_oracle_step(plant, integrator):
    """The documented RK4 / semi-implicit Euler formulas (the plain-Python oracle) step by step."""
    n, dt = plant.dof, 2e-3
    rng = np.random.default_rng(1)
    tau = rng.normal(0.0, 0.05 if n == 1 else 1.0, size=(300, n))
    q0, qd0 = [0.3] * n, [-0.2] * n
    q, qd = integrate_plant(plant.kind, plant.values(), integrator, dt, q0, qd0, tau)
    params = dict(zip(parameter_names(plant.kind), plant.values()))
    qs, qds = ref.simulate_plant(plant.kind, params, integrator, dt, q0, qd0, tau.tolist())
    np.testing.assert_allclose(q, qs, rtol=0, atol=1e-12)
    np.testing.assert_allclose(qd, qds, rtol=0, atol=1e-11)


def test_semi_implicit_euler_formula():
    plant = gpiftc.Pendulum()
    dt, q0, qd0, tau = 1e-2, 0.3, 0.2, 0.02
    q, qd = integrate_plant("pendulum", plant.values(), "semi_implicit_euler", dt, [q0], [qd0], [[tau]])
    a = pendulum_rhs(plant, tau)(0.0, [q0, qd0])[1]
    assert qd[1, 0] == pytest.approx(qd0 + dt * a, rel=1e-14)
    assert q[1, 0] == pytest.approx(q0 + dt * qd[1, 0], rel=1e-14)


def test_sign_of_zero_velocity_is_zero():
    """At rest with q = 0 and no torque the Coulomb term vanishes: the plant stays put."""
    q, qd = integrate_plant("pendulum", gpiftc.Pendulum(Fc=0.5).values(), "rk4", 1e-3, [0.0], [0.0], np.zeros((10, 1)))
    assert np.all(q == 0.0) and np.all(qd == 0.0)


def test_integrate_plant_rejects_bad_input():
    p = gpiftc.Pendulum().values()
    assert "rk5" not in _core.Integrator.__members__
    with pytest.raises(TypeError):  # the typed binding takes an Integrator, not its name
        _core.integrate_plant(plant_config("pendulum", p), "rk4", 1e-3, [0.0], [0.0], np.zeros((3, 1)))
    with pytest.raises(ValueError, match="dt"):
        integrate_plant("pendulum", p, "rk4", 0.0, [0.0], [0.0], np.zeros((3, 1)))
    with pytest.raises(ValueError, match="tau"):
        integrate_plant("pendulum", p, "rk4", 1e-3, [0.0], [0.0], np.zeros((3, 2)))
    with pytest.raises(ValueError, match="pendulum.J"):
        integrate_plant(
            "pendulum", [0.24, 0.0883, 0.05, 26.0, -1.0, 9.8, 0.0, 0.0], "rk4", 1e-3, [0.0], [0.0], np.zeros((3, 1))
        )
