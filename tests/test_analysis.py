"""The linear analysis of the cascade predicts what the nonlinear simulation does."""
import math
import warnings

import numpy as np

from gpiftc import ActuatorFault, Disturbance, Ftc, Scenario, simulate
from gpiftc.analysis import cascade_poles, sampled_spectral_radius, stable_kp_range

H = Scenario().plant.inertia


def test_literal_reading_slow_mode_matches_simulation():
    """Literal reading, PD+ K_p = 100: the slowest closed-loop pair sets the decaying oscillation
    that follows an actuator step (Fig. 10): compare its period with the zero crossings of e."""
    poles = cascade_poles(100.0, 50.0, H)
    slow = max(poles, key=lambda p: p.real)
    assert slow.real < 0 and abs(slow.imag) > 0
    period = 2 * math.pi / abs(slow.imag)
    r = simulate(Scenario(actuator_fault=ActuatorFault(1.0, onset=1.0), disturbance=None, tau_max=math.inf,
                          plant=Scenario().plant.without_friction(), duration=9.0, decimation=1))
    e = (r.q - r.q_n)[:, 0]
    t = r.t
    after = t > 1.5
    sign = np.sign(e[after])
    crossings = t[after][1:][np.diff(sign) != 0]
    measured = 2 * np.mean(np.diff(crossings))
    assert abs(measured - period) < 0.1 * period, (measured, period)


def test_sampled_analysis_predicts_applied_torque_instability():
    """Reference injection with the observer fed the applied torque: stable in continuous time,
    unstable when sampled at 10 kHz, stable again at 100 kHz — and so is the simulation."""
    assert max(cascade_poles(100.0, 50.0, H, observer_input="applied_torque").real) < 0
    assert sampled_spectral_radius(1e-4, 100.0, 50.0, H, observer_input="applied_torque") > 1.0
    assert sampled_spectral_radius(1e-5, 100.0, 50.0, H, observer_input="applied_torque") < 1.0
    base = Scenario(ftc=Ftc(observer_input="applied_torque"), duration=1.0, tau_max=math.inf,
                    disturbance=Disturbance(amplitude=0.02))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fast = simulate(base.replace(dt=1e-5), record=False).summary
        slow = simulate(base.replace(dt=1e-4), record=False).summary
    assert fast.bounded and fast.max_tau_commanded < 0.1
    assert not slow.bounded or slow.max_tau_commanded > 1e3


def test_torque_injection_unstable_mode_growth_rate():
    """τ_FTC as a torque with the literal observer input has one slowly unstable real-part pair;
    the simulated error grows at that rate."""
    rate = max(cascade_poles(100.0, 50.0, H, injection="torque").real)
    assert 0 < rate < 1
    r = simulate(Scenario(ftc=Ftc(injection="torque"), tau_max=math.inf, duration=50.0, decimation=100))
    e = np.abs(r.q - r.q_n)[:, 0]
    peaks = [e[(r.t > a) & (r.t < a + 5)].max() for a in (30.0, 40.0)]
    measured = math.log(peaks[1] / peaks[0]) / 10.0
    assert abs(measured - rate) < 0.15 * rate, (measured, rate)


def test_literal_reading_admissible_gain_range():
    """The literal reading tolerates the K_p-fold input-gain mismatch over a wide range of K_p
    (K_v = K_p/2) in continuous time; it needs K_p above a small minimum."""
    rng = stable_kp_range(inertia=H)
    assert rng["kp_min_stable"] is not None and rng["kp_min_stable"] < 1.0
    assert rng["kp_max_stable"] is None  # stable up to the grid's end (1e5)
    assert max(cascade_poles(0.01, 0.005, H).real) > 0  # too little inner gain: unstable
