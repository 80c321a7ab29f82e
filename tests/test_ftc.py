"""What the cascade FTC is for (the paper's §4 experiments), on the default Scenario: the pendulum,
PD+ inner loop, default FTC and the sinusoidal disturbance, 20 s at 10 kHz."""

import math
import warnings

import numpy as np
import pytest

import gpiftc
from gpiftc import (
    ActuatorFault,
    Constant,
    Ftc,
    Limits,
    ObserverDesign,
    ParameterFault,
    PdPlus,
    PlanarArm,
    Scenario,
    Sinusoid,
    _core,
)

T_F = 10.0


def _run(sc):
    with warnings.catch_warnings():
        warnings.simplefilter("error", gpiftc.DivergenceWarning)
        r = gpiftc.simulate(sc)
    assert r.summary.bounded
    return r


def _max_err(r, t0=-np.inf, t1=np.inf):
    sel = (r.t >= t0) & (r.t < t1)
    return float(np.max(np.abs(r.tracking_error[sel])))


@pytest.fixture(scope="module")
def default_runs():
    base = Scenario()
    af = base.replace(actuator_fault=ActuatorFault(3.4, onset=T_F))
    pf = base.replace(parameter_fault=ParameterFault("m", 26.0, onset=T_F))
    return {
        name: (_run(sc), _run(sc.replace(ftc=None)))
        for name, sc in (("nominal", base), ("actuator", af), ("parameter", pf))
    }


def test_default_scenario_is_the_papers_setup():
    sc = Scenario()
    paper = Ftc(
        observer=gpiftc.ObserverDesign.paper(),
        injection="reference",
        observer_input="ftc_output",
        detection="zhat1",
        threshold=1.0,
    )  # §4.3, eqs. (12)–(13) read literally, §4.4's ±1 on ẑ₁
    assert isinstance(sc.plant, gpiftc.Pendulum) and isinstance(sc.nominal, PdPlus) and sc.ftc == paper
    assert sc.disturbance is not None and sc.dt == 1e-4 and sc.duration == 20.0
    assert sc.design_model == sc.plant.without_friction()


def test_nominal_case_ftc_reduces_error_and_raises_no_alarm(default_runs):
    ftc, pd = default_runs["nominal"]
    assert _max_err(ftc) < _max_err(pd)
    assert ftc.summary.max_error_deg < pd.summary.max_error_deg
    assert ftc.summary.first_alarm_time is None and not ftc.summary.false_alarm and not ftc.alarm.any()
    assert ftc.summary.fault_onset is None and ftc.summary.alarm_latency is None
    assert ftc.summary.tolerant


def test_actuator_fault_ftc_reduces_error_and_alarms_after_onset(default_runs):
    ftc, pd = default_runs["actuator"]
    assert _max_err(ftc, T_F) < _max_err(pd, T_F)
    assert _max_err(ftc, T_F + 5.0) < 0.1 * _max_err(pd, T_F + 5.0)  # the offset f/K_p is removed
    # PD+ alone keeps the offset f/K_p (here with gravity and friction around it)
    assert _max_err(pd, T_F + 5.0) == pytest.approx(3.4 / 100.0, rel=0.25)
    s = ftc.summary
    assert s.fault_onset == T_F
    assert s.first_alarm_time is not None and s.first_alarm_time > T_F
    assert 0.0 < s.alarm_latency < 1.0
    assert s.alarm_latency == pytest.approx(s.first_alarm_time - T_F)
    assert not s.false_alarm
    assert not ftc.alarm[ftc.t < T_F].any() and ftc.alarm[ftc.t >= T_F].any()
    assert pd.summary.first_alarm_time is None  # no outer loop, no detector


def test_parameter_fault_ftc_error_smaller_than_pd(default_runs):
    ftc, pd = default_runs["parameter"]
    assert _max_err(ftc, T_F) < _max_err(pd, T_F)
    assert ftc.summary.max_error_deg < pd.summary.max_error_deg
    assert ftc.summary.first_alarm_time is not None and ftc.summary.first_alarm_time >= T_F


@pytest.mark.parametrize(
    "trajectory", [Constant([0.5, -0.4]), Sinusoid(amplitude=[0.6, 0.8], frequency=0.25)], ids=["constant", "sinusoid"]
)
def test_arm_recovers_from_actuator_fault_on_one_joint(trajectory):
    t_f = 5.0
    sc = Scenario(
        plant=PlanarArm(),
        nominal=PdPlus(),
        ftc=Ftc(),
        trajectory=trajectory,
        tau_max=math.inf,
        limits=Limits(torque=math.inf),
        actuator_fault=ActuatorFault([0.0, 3.0], onset=t_f),
        duration=15.0,
    )
    ftc, pd = _run(sc), _run(sc.replace(ftc=None))
    # PD+ alone: the fault leaves a lasting offset f/K_p = 0.03 rad on joint 2
    assert abs(pd.tracking_error[-1, 1]) == pytest.approx(3.0 / 100.0, rel=0.05)
    # FTC: much smaller after the fault, and it decays
    assert _max_err(ftc, t_f) < 0.25 * _max_err(pd, t_f)
    late = _max_err(ftc, t_f + 5.0)
    assert late < 0.1 * _max_err(ftc, t_f, t_f + 2.0)
    assert late < 0.05 * _max_err(pd, t_f + 5.0)
    assert ftc.summary.first_alarm_time is not None and t_f < ftc.summary.first_alarm_time < t_f + 1.0
    assert not ftc.summary.false_alarm


# ----------------------------------------------------------------------------- ZOH vs Euler
DT_SLOW = 3e-3  # 333 Hz
FAST = {1: ObserverDesign.bandwidth(800.0, 1), 3: ObserverDesign.bandwidth(800.0)}


@pytest.mark.parametrize("order", sorted(FAST))
def test_zoh_observer_is_stable_where_euler_is_not_spectral_radius(order):
    lam = list(FAST[order].lambdas[0])
    assert 800.0 * DT_SLOW > 2.0  # Euler's eigenvalues 1 - 800 dt leave the unit circle
    euler = _core.observer_matrices(lam, DT_SLOW, "euler")["spectral_radius"]
    zoh = _core.observer_matrices(lam, DT_SLOW, "zoh")["spectral_radius"]
    assert euler >= 1.0
    assert zoh < 1.0
    assert zoh == pytest.approx(math.exp(-800.0 * DT_SLOW), rel=0.05)


def _slow_scenario(discretization):
    # an FTC whose observer is fast compared with the 333 Hz sampling; torque injection with the
    # error-dynamics input (the consistent observer model) and a PD+ that is stable at this dt
    return Scenario(
        dt=DT_SLOW,
        nominal=PdPlus(20.0, 2.0),
        actuator_fault=ActuatorFault(0.05, onset=T_F),
        ftc=Ftc(
            zeta=1.0,
            omega_n=10.0,
            observer=FAST[1],
            discretization=discretization,
            injection="torque",
            observer_input="applied_torque",
        ),
    )


def test_zoh_observer_loop_stays_stable_at_slow_sampling():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # neither a RuntimeWarning nor a DivergenceWarning
        r = gpiftc.simulate(_slow_scenario("zoh"))
    assert r.summary.bounded and r.summary.max_error_deg < 0.5
    assert np.all(np.isfinite(r.zhat1))


def test_euler_observer_at_slow_sampling_warns_before_running():
    sc = _slow_scenario("euler").replace(duration=DT_SLOW, actuator_fault=None)  # one tick: only the design check
    with pytest.warns(RuntimeWarning, match="forward-Euler observer is unstable"):
        gpiftc.simulate(sc)


def test_euler_observer_loop_diverges_and_says_so():
    sc = _slow_scenario("euler")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = gpiftc.simulate(sc)
    kinds = [type(w.message) for w in caught]
    assert gpiftc.SampledInstabilityWarning in kinds  # the design check (a RuntimeWarning)
    assert gpiftc.DivergenceWarning in kinds  # and the outcome
    assert not r.summary.bounded and not r.summary.tolerant
    assert r.summary.first_violation is not None
    assert np.all(np.isfinite(r.tau_applied))  # the held torque, never NaN


def test_no_instability_warning_for_a_stable_euler_observer():
    """bandwidth(300) at dt = 1e-3: Euler eigenvalues 1 - 0.3 = 0.7, inside the unit circle, in a
    loop that is stable at this dt (the kernel run without saturation stays bounded)."""
    sc = Scenario(
        dt=1e-3,
        duration=5.0,
        nominal=PdPlus(100.0, 5.0),
        tau_max=math.inf,
        ftc=Ftc(
            observer=ObserverDesign.bandwidth(300.0),
            discretization="euler",
            injection="torque",
            observer_input="applied_torque",
        ),
    )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = gpiftc.simulate(sc)
    assert not [w for w in caught if "unstable" in str(w.message)], [str(w.message) for w in caught]
    assert r.summary.bounded
