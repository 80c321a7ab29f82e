"""The summary's max |q − q_d| before and from the fault onset, checked against the recorded
trace (every tick), for a single run, the batch and a sweep, with and without a fault."""

import numpy as np
import pytest

import gpiftc
from gpiftc.simulate import simulate_batch


def _paper_f1(**kw):
    kw.setdefault("decimation", 1)
    return gpiftc.Scenario(actuator_fault=gpiftc.ActuatorFault(magnitude=3.4, onset=10.0), **kw)


def _trace_max_deg(r, mask):
    return float(np.degrees(np.abs(r.tracking_error[mask]).max()))


@pytest.mark.parametrize("ftc", [None, gpiftc.Ftc()], ids=["pd+ alone", "ftc"])
def test_the_split_matches_the_recorded_trace(ftc):
    sc = _paper_f1(ftc=ftc)
    r = gpiftc.simulate(sc)
    s = r.summary
    after = r.t >= 10.0
    assert s.max_error_deg_before_onset == _trace_max_deg(r, ~after)
    assert s.max_error_deg_after_onset == _trace_max_deg(r, after)
    assert s.max_error_deg == max(s.max_error_deg_before_onset, s.max_error_deg_after_onset)
    if ftc is not None:  # the fault-free stretch tracks to about 0.007°, f₁ brings it to about 0.33°
        assert s.max_error_deg_before_onset < 0.01 and 0.3 < s.max_error_deg_after_onset < 0.35


def test_without_a_fault_everything_is_before():
    r = gpiftc.simulate(gpiftc.Scenario(ftc=gpiftc.Ftc(), decimation=1, duration=2.0))
    s = r.summary
    assert s.max_error_deg_after_onset == 0.0
    assert s.max_error_deg_before_onset == s.max_error_deg == _trace_max_deg(r, np.ones(len(r.t), bool))


def test_the_batch_and_the_sweep_carry_the_split():
    sc = _paper_f1(ftc=gpiftc.Ftc(), decimation=0)
    single = gpiftc.simulate(sc, record=False).summary
    batch = simulate_batch([sc, sc.replace(actuator_fault=None)], threads=2)
    assert batch["max_error_deg_after_onset"][0] == single.max_error_deg_after_onset
    assert batch["max_error_deg_before_onset"][0] == single.max_error_deg_before_onset
    assert batch["max_error_deg_after_onset"][1] == 0.0
    table = gpiftc.sweep.sweep(sc.replace(duration=12.0), grid={"actuator_fault.magnitude": [1.0, 3.4]}, progress=False)
    after = np.asarray(table["max_error_deg_after_onset"])
    assert np.all(after > 0) and after[0] < after[1]
