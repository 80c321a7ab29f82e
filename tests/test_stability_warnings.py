"""Controller(...), simulate() and sweep() warn when the loop sampled at the chosen dt is unstable
by the linear analysis, and a Scenario with a reading of eqs. (12)–(13) that the analysis predicts
unstable warns when it is built. Each warning is checked against what the kernel then does."""

import math
import warnings

import pytest

import gpiftc
from gpiftc import (
    ActuatorFault,
    Controller,
    Ftc,
    GpiController,
    LoopInstabilityWarning,
    PdPlus,
    Scenario,
    SampledInstabilityWarning,
    UnstableReadingWarning,
    analysis,
    simulate,
)
from gpiftc.analysis import stability
from gpiftc.sweep import sweep

GRID = {"plant.B": [0.0, 0.01]}


def _caught(call):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = call()
    return out, [w for w in caught if issubclass(w.category, LoopInstabilityWarning)]


def _three_call_sites(sc):
    """The loop-instability warnings of Controller(sc), simulate(sc) and sweep(sc, …)."""
    return {
        "Controller": _caught(lambda: Controller(sc))[1],
        "simulate": _caught(lambda: simulate(sc, record=False))[1],
        "sweep": _caught(lambda: sweep(sc, grid=GRID, progress=False, as_frame=False))[1],
    }


def test_paper_default_at_1e_4_does_not_warn():
    sc = Scenario(duration=0.05)
    assert analysis.sampled_stability(sc).radius < 1.0
    for site, caught in _three_call_sites(sc).items():
        assert not caught, (site, [str(w.message) for w in caught])


@pytest.mark.parametrize("ftc", [None, Ftc()], ids=["PD+", "FTC(PD+)"])
def test_pd_plus_100_50_at_1e_3_warns_at_every_call_site(ftc):
    sc = Scenario(dt=1e-3, duration=0.5, nominal=PdPlus(100.0, 50.0), ftc=ftc)
    for site, caught in _three_call_sites(sc).items():
        assert len(caught) >= 1 and all(w.category is SampledInstabilityWarning for w in caught), site
        w = caught[0].message
        assert w.dt == 1e-3 and w.radius > 5.0, site
        assert w.stable_dt == pytest.approx(2 * sc.plant.inertia / 50.0, rel=1e-3), site  # 2H/K_v
        assert "dt=0.001 s" in str(w) and f"radius {w.radius:.6g} > 1" in str(w) and "about 0.000316 s" in str(w), site
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert not simulate(sc.replace(tau_max=math.inf), record=False).summary.bounded  # the kernel diverges
        saturated = simulate(sc, record=False).summary  # saturation bounds it, in a torque limit cycle
        assert not saturated.tolerant and saturated.max_tau_commanded > 4 * max(sc.tau_max)


def test_warnings_point_at_the_callers_line():
    sc = Scenario(dt=1e-3, duration=0.01)
    for call in (lambda: Controller(sc), lambda: simulate(sc, record=False)):
        _, caught = _caught(call)
        assert caught[0].filename == __file__


def test_sampled_check_is_cached_per_configuration():
    sc = Scenario(dt=7e-4, duration=0.01)
    analysis.sampled_stability(sc)
    before = stability._stability.cache_info()
    analysis.sampled_stability(sc.replace(actuator_fault=ActuatorFault(2.0, onset=0.005), seed=3))
    after = stability._stability.cache_info()
    assert after.hits == before.hits + 1 and after.misses == before.misses


def test_euler_observer_named_when_it_is_the_cause():
    sc = Scenario(
        dt=3e-3,
        duration=3e-3,
        nominal=PdPlus(20.0, 2.0),
        ftc=Ftc(
            zeta=1.0,
            omega_n=10.0,
            observer=gpiftc.ObserverDesign.bandwidth(800.0, 1),
            discretization="euler",
            injection="torque",
            observer_input="applied_torque",
        ),
    )
    _, caught = _caught(lambda: simulate(sc, record=False))
    sampled = [w for w in caught if w.category is SampledInstabilityWarning]
    assert sampled and "forward-Euler observer is unstable" in str(sampled[0].message)


# ----------------------------------------------------------------------------- readings of eqs. (12)–(13)
def test_applied_torque_reading_warns_at_construction():
    """Reference injection with the observer fed H⁻¹(τ − τ_n): stable in continuous time,
    unstable sampled at 10 kHz (test_analysis checks the kernel diverges there)."""
    _, caught = _caught(lambda: Scenario(ftc=Ftc(observer_input="applied_torque")))
    assert [w.category for w in caught] == [UnstableReadingWarning]
    msg = str(caught[0].message)
    assert "ftc.observer_input='applied_torque'" in msg and "unstable sampled at dt=0.0001 s" in msg
    assert "stable in continuous time" in msg
    assert caught[0].filename == __file__


def test_torque_injection_reading_warns_at_construction():
    """τ_FTC added as a torque with the literal observer input: a slowly growing continuous-time
    mode (test_analysis checks the simulated growth rate)."""
    _, caught = _caught(lambda: Scenario(ftc=Ftc(injection="torque")))
    assert [w.category for w in caught] == [UnstableReadingWarning]
    msg = str(caught[0].message)
    assert "ftc.injection='torque'" in msg and "unstable in continuous time" in msg
    st = analysis.sampled_stability(Scenario(ftc=Ftc(injection="torque"), duration=1.0))
    assert 0.2 < st.abscissa < 0.3


@pytest.mark.parametrize(
    "ftc,dt",
    [
        (Ftc(), 1e-4),
        (Ftc(injection="torque", observer_input="applied_torque"), 1e-4),
        (Ftc(observer_input="applied_torque"), 1e-5),
        (None, 1e-4),
    ],
    ids=["default reading", "torque + applied torque", "applied torque at 1e-5", "no FTC"],
)
def test_stable_readings_do_not_warn_at_construction(ftc, dt):
    """The default reading, and the other readings where the analysis finds them stable."""
    sc, caught = _caught(lambda: Scenario(ftc=ftc, dt=dt, duration=0.5))
    assert not caught, [str(w.message) for w in caught]
    assert analysis.sampled_stability(sc).sampled_stable


def test_redundant_observers_are_a_neutral_mode_not_an_instability():
    """Torque injection around a GPI inner loop: both observers estimate the same perturbation, and
    the split between them is free (a mode at s = 0 to rounding). That is no growth: no warning,
    and the kernel run decays."""
    linear = dict(
        plant=gpiftc.Pendulum(Fc=0.0),
        trajectory=gpiftc.Constant(0.0),
        q0=0.01,
        disturbance=None,
        tau_max=math.inf,
        duration=20.0,
        decimation=1,
    )  # the linear regime
    sc, caught = _caught(lambda: Scenario(nominal=GpiController(), ftc=Ftc(injection="torque"), **linear))
    assert not caught, [str(w.message) for w in caught]
    st = analysis.sampled_stability(sc)
    assert st.neutral_modes == 1 and st.sampled_stable and st.continuous_stable
    r = simulate(sc)
    e = abs(r.q - r.q_d)[:, 0]
    assert r.summary.diverged_time is None and e[-1000:].max() < 1e-6 * e.max()
