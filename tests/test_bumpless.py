"""Engaging and disengaging the FTC loop at run time: bumpless with a ramp."""

import numpy as np
import pytest

from gpiftc import Controller, Constant, Pendulum, Scenario
from core_calls import integrate_plant

DT = 1e-4


def run(engage_at, ramp, fault_at=0.5, duration=2.0):
    sc = Scenario(plant=Pendulum(B=0.0, Fc=0.0), trajectory=Constant(0.3), disturbance=None, dt=DT)
    c = Controller(sc)
    c.disengage()
    params = sc.plant.values()
    q, qd = np.array([0.3]), np.array([0.0])
    taus, blends, alarms = [], [], []
    for k in range(int(duration / DT)):
        t = k * DT
        if abs(t - engage_at) < DT / 2:
            c.engage(ramp)
        out = c.step(q, qd, [0.3], [0.0], [0.0])
        tau = out["tau"]
        taus.append(tau[0])
        blends.append(c.blend)
        alarms.append(out["alarm"])
        f = 2.0 if t >= fault_at else 0.0
        qs, qds = integrate_plant("pendulum", params, "rk4", DT, list(q), list(qd), np.array([[tau[0] + f]]))
        q, qd = qs[-1], qds[-1]
    return np.array(taus), np.array(blends), np.array(alarms)


def test_monitoring_while_disengaged_and_bumpless_engage():
    taus_ramp, blend, alarms = run(engage_at=1.0, ramp=0.2)
    k_engage = int(1.0 / DT)
    # disengaged: no τ_FTC injected; no alarm before the fault; once engaged, the fault is flagged
    assert np.all(blend[:k_engage] == 0.0)
    assert not alarms[: int(0.5 / DT)].any()
    assert alarms[k_engage:].any()
    # the ramp reaches 1 after 0.2 s
    assert blend[k_engage + int(0.2 / DT) + 2] == 1.0
    taus_step, _, _ = run(engage_at=1.0, ramp=0.0)
    jump_ramp = np.max(np.abs(np.diff(taus_ramp[k_engage - 5 : k_engage + 50])))
    jump_step = np.max(np.abs(np.diff(taus_step[k_engage - 5 : k_engage + 50])))
    assert jump_ramp < 0.2 * jump_step, (jump_ramp, jump_step)


def test_engage_rejects_bad_ramp():
    c = Controller(Scenario())
    with pytest.raises(ValueError, match="ramp_time must be >= 0"):
        c.engage(-1.0)
