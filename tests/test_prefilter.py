"""The optional prefilter on e: it lowers the torque noise and leaves noise-free tracking alone."""

import numpy as np
import pytest

from gpiftc import ActuatorFault, Ftc, Scenario, _core, simulate


def _ripple(ftc, sigma=1e-3):
    base = Scenario(ftc=ftc, actuator_fault=ActuatorFault(3.4, onset=2.0), duration=4.0, decimation=1)
    clean, noisy = simulate(base), simulate(base.replace(noise_std=sigma, seed=3))
    return clean, float(np.sqrt(np.mean((noisy.tau_cmd - clean.tau_cmd) ** 2)))


def test_prefilter_reduces_torque_noise():
    clean_raw, ripple_raw = _ripple(Ftc())
    clean_f1, ripple_f1 = _ripple(Ftc(prefilter_order=1, prefilter_cutoff=100.0))
    clean_f2, ripple_f2 = _ripple(Ftc(prefilter_order=2, prefilter_cutoff=100.0))
    assert ripple_f1 < 0.1 * ripple_raw and ripple_f2 < 0.1 * ripple_raw
    for c in (clean_f1, clean_f2):
        assert abs(c.summary.max_error_deg - clean_raw.summary.max_error_deg) < 0.1 * clean_raw.summary.max_error_deg


@pytest.mark.parametrize("order", [1, 2])
def test_prefilter_step_response_closed_form(order):
    """ZOH-discretized ω_c/(s + ω_c) and ω_c²/(s + ω_c)² (ζ = 1): the output at tick k already
    includes input k, so it equals the continuous step response at t = (k + 1) dt exactly."""
    wc, dt, b = 50.0, 1e-3, 0.7
    y = np.array(_core.prefilter_response(order, wc, 1.0, dt, [b] * 200))
    t = dt * (np.arange(200) + 1)
    exact = b * (1 - np.exp(-wc * t)) if order == 1 else b * (1 - (1 + wc * t) * np.exp(-wc * t))
    assert np.max(np.abs(y - exact)) < 1e-12


def test_prefilter_order_zero_is_identity():
    u = [0.1, -2.0, 3.5]
    assert _core.prefilter_response(0, 1.0, 1.0, 1e-3, u) == u


@pytest.mark.parametrize(
    "kw, msg",
    [
        ({"prefilter_order": 3}, "ftc.prefilter_order must be an integer in 0..2"),
        ({"prefilter_cutoff": -1.0}, "ftc.prefilter_cutoff must be positive"),
    ],
)
def test_prefilter_bad_input(kw, msg):
    with pytest.raises(ValueError, match=msg):
        Ftc(**kw)


def test_prefilter_bad_input_cpp():
    with pytest.raises(ValueError, match="prefilter.cutoff must be positive and finite, got nan"):
        _core.prefilter_response(1, float("nan"), 1.0, 1e-3, [1.0])
