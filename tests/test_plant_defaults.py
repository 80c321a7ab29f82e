"""Each plant brings its own defaults (saturation, Definition 1 limits, reference): the default
scenario of every plant is a meaningful run, and the pendulum's defaults are the paper's."""

import math
import warnings

import numpy as np
import pytest

import gpiftc
from gpiftc import ActuatorFault, Constant, Ftc, Limits, Pendulum, PlanarArm, RestToRest, Scenario, Sinusoid
from core_calls import integrate_plant


def test_pendulum_defaults_are_the_papers():
    """§4.4: 4.48 N m saturation and torque limit, 2° margin; π/2 rad at 0.2 Hz."""
    d = Pendulum.defaults()
    assert (d.tau_max, d.torque_limit, d.error_deg) == ((4.48,), (4.48,), 2.0)
    assert d.trajectory == Sinusoid(amplitude=math.pi / 2, frequency=0.2)
    explicit = Scenario(
        tau_max=4.48,
        limits=Limits(error_deg=2.0, torque=4.48),
        trajectory=Sinusoid(amplitude=math.pi / 2, frequency=0.2),
    )
    assert Scenario() == explicit and repr(Scenario()) == repr(explicit)


def test_arm_defaults_are_its_own():
    sc = Scenario(plant=PlanarArm())
    assert sc.tau_max == (150.0, 15.0) and sc.limits == Limits(error_deg=2.0, torque=(150.0, 15.0))
    assert sc.trajectory == Sinusoid(amplitude=(math.pi / 4, math.pi / 4), frequency=0.2)
    assert Scenario.from_dict({"plant": {"kind": "planar_arm"}}) == sc  # the TOML path too


def _arm_gravity(p: PlanarArm, q1, q2):
    """g(q) of the Pelican (Kelly & Santibáñez); the arm hangs down at q = 0."""
    g1 = (p.m1 * p.lc1 + p.m2 * p.l1) * p.g * np.sin(q1) + p.m2 * p.lc2 * p.g * np.sin(q1 + q2)
    return g1, p.m2 * p.lc2 * p.g * np.sin(q1 + q2)


def test_arm_reference_is_within_its_motors():
    """Along the default reference the gravity torque is far inside the 150 / 15 N m motors (the
    formula is checked against the kernel's plant: that torque holds the arm still)."""
    arm = PlanarArm(B1=0.0, B2=0.0)
    q = (math.pi / 4, math.pi / 4)
    tau = np.tile(_arm_gravity(arm, *q), (1000, 1))
    qs, _ = integrate_plant("planar_arm", arm.values(), "rk4", 1e-3, list(q), [0.0, 0.0], tau)
    np.testing.assert_allclose(qs[-1], q, atol=1e-9)
    q_d, _, _ = Scenario(plant=arm).reference()
    g1, g2 = _arm_gravity(arm, q_d[:, 0], q_d[:, 1])
    assert np.abs(g1).max() == pytest.approx(8.597, abs=1e-3) and np.abs(g2).max() == pytest.approx(0.4596, abs=1e-4)
    assert np.abs(g1).max() < 0.1 * 150.0 and np.abs(g2).max() < 0.1 * 15.0


@pytest.mark.parametrize("plant", [Pendulum(), PlanarArm()], ids=lambda p: p.kind)
@pytest.mark.parametrize("ftc", [None, Ftc()], ids=["nominal", "ftc"])
def test_default_scenario_of_every_plant_is_meaningful(plant, ftc):
    """With and without FTC: bounded, tolerant, each joint inside its torque limit, no alarm."""
    sc = Scenario(plant=plant, ftc=ftc)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no divergence, no design warning
        r = gpiftc.simulate(sc)
    s = r.summary
    assert s.bounded and s.tolerant and not s.false_alarm and s.first_alarm_time is None
    per_joint = np.abs(r.tau_cmd).max(axis=0)
    assert np.all(per_joint < 0.5 * np.asarray(sc.limits.torque))
    assert s.max_error_deg < 0.2 * sc.limits.error_deg


def test_arm_fault_is_detected_and_tolerated_with_ftc_only():
    """An elbow fault of a third of its motor: PD+ alone breaks the 2° margin (≈ f/K_p), the FTC
    keeps it, and the detector raises the alarm after the onset."""
    sc = Scenario(plant=PlanarArm(), actuator_fault=ActuatorFault(magnitude=[0.0, 5.0], onset=10.0))
    alone = gpiftc.simulate(sc.replace(ftc=None)).summary
    with_ftc = gpiftc.simulate(sc).summary
    assert not alone.tolerant and alone.first_violation == "error"
    assert alone.max_error_deg == pytest.approx(math.degrees(5.0 / 100.0), rel=0.05)
    assert with_ftc.tolerant and not with_ftc.false_alarm and 10.0 < with_ftc.first_alarm_time < 10.5


def test_replace_follows_a_new_plant_and_keeps_what_was_given():
    arm = Scenario().replace(plant=PlanarArm())
    assert arm.tau_max == (150.0, 15.0) and arm.limits.torque == (150.0, 15.0) and len(arm.trajectory.amplitude) == 2
    given = Scenario(tau_max=10.0, limits=Limits(error_deg=3.0), trajectory=Constant(0.1)).replace(plant=PlanarArm())
    assert given.tau_max == (10.0,) and given.trajectory == Constant(0.1)
    assert given.limits == Limits(error_deg=3.0, torque=(150.0, 15.0))  # the torque was left to the plant
    back = arm.replace(plant=Pendulum())
    assert back == Scenario()


def test_none_means_the_plants_default_everywhere():
    sc = Scenario(plant=PlanarArm(), trajectory=None, tau_max=None, limits=Limits(torque=None, error_deg=None))
    assert sc == Scenario(plant=PlanarArm())
    assert Scenario(trajectory=RestToRest()).limits == Limits(error_deg=2.0, torque=4.48)


def test_a_sinusoid_per_joint_frequency_and_phase_is_its_closed_form():
    """q_d,i = c_i + a_i sin(2π f_i t + φ_i) on each joint, with q̇_d, q̈_d its derivatives."""
    tr = gpiftc.Sinusoid(amplitude=(0.3, 0.2), frequency=(0.2, 0.5), offset=(0.1, -0.1), phase=(0.0, 1.0))
    t = np.linspace(0.0, 3.0, 301)
    q, dq, ddq = tr.sample(t, 2)
    for i, (a, f, c, ph) in enumerate(((0.3, 0.2, 0.1, 0.0), (0.2, 0.5, -0.1, 1.0))):
        w = 2 * np.pi * f
        np.testing.assert_allclose(q[:, i], c + a * np.sin(w * t + ph), rtol=0, atol=1e-15)
        np.testing.assert_allclose(dq[:, i], a * w * np.cos(w * t + ph), rtol=0, atol=1e-14)
        np.testing.assert_allclose(ddq[:, i], -a * w * w * np.sin(w * t + ph), rtol=0, atol=1e-13)
    # The scalar form is the same motion on every joint.
    one = gpiftc.Sinusoid(amplitude=0.3, frequency=0.2, phase=0.5).sample(t, 2)
    both = gpiftc.Sinusoid(amplitude=(0.3, 0.3), frequency=(0.2, 0.2), phase=(0.5, 0.5)).sample(t, 2)
    for x, y in zip(one, both):
        np.testing.assert_array_equal(x, y)
    sc = gpiftc.Scenario(plant=gpiftc.PlanarArm(), trajectory=tr, duration=0.5)
    assert gpiftc.simulate(sc, record=False).summary.bounded


def test_a_sinusoid_refuses_bad_per_joint_values_by_index():
    with pytest.raises(ValueError, match=r"trajectory\.frequency\[1\]"):
        gpiftc.Sinusoid(frequency=(0.2, -1.0))
    with pytest.raises(ValueError, match=r"trajectory\.phase\[0\]"):
        gpiftc.Sinusoid(phase=(math.nan, 0.0))
    with pytest.raises(ValueError, match="trajectory.frequency has 3 entries"):
        gpiftc.Scenario(plant=gpiftc.PlanarArm(), trajectory=gpiftc.Sinusoid(frequency=(0.1, 0.2, 0.3)))
