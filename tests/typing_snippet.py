"""A user's code against the public API, type-checked by mypy with the package (pyproject's
[tool.mypy] files, run by .ci/lint) and run by tests/test_typing.py: the constructors take each
field's input form (a number, a list or an array for a per-joint field), the attributes give
the stored form (a tuple of floats), and the Scenario's filled-in fields are not Optional."""

from __future__ import annotations

from typing import Optional, Tuple

import numpy as np

import gpiftc


def arm_scenario() -> gpiftc.Scenario:
    ftc = gpiftc.Ftc(
        zeta=[1.0, 0.9],
        omega_n=2.0,
        observer=gpiftc.ObserverDesign.bandwidth(50.0, order=2),
        detection="fault_estimate",
        threshold=np.array([7.5, 0.75]),
    )
    return gpiftc.Scenario(
        plant=gpiftc.PlanarArm(),
        nominal=gpiftc.PdPlus(kp=[100, 100], kv=20),
        ftc=ftc,
        trajectory=gpiftc.Sinusoid(amplitude=(0.5, 0.25), frequency=0.2),
        actuator_fault=gpiftc.ActuatorFault(magnitude=[0, 5.0], onset=1.0),
        tau_max=[150.0, 15.0],
        limits=gpiftc.Limits(torque=[150, 15]),
        q0=0.0,
        duration=2.0,
    )


def stored(sc: gpiftc.Scenario) -> Tuple[Tuple[float, ...], Optional[Tuple[float, ...]], int]:
    """What the fields hold: tuples of floats; the observer's order."""
    tau_max: Tuple[float, ...] = sc.tau_max  # the plant's default when left at None
    torque: Optional[Tuple[float, ...]] = sc.limits.torque  # a Limits of its own may leave it at None
    amplitude: Tuple[float, ...] = gpiftc.Sinusoid(amplitude=0.5).amplitude
    assert sc.ftc is not None and sc.ftc.observer is not None
    return tau_max + amplitude, torque, sc.ftc.observer.order


def paper() -> gpiftc.Scenario:
    """The paper's pendulum with its observer given as coefficients."""
    design = gpiftc.ObserverDesign([[20.0, 150.0, 500.0, 625.0]])
    return gpiftc.Scenario(ftc=gpiftc.Ftc(observer=design), sensor_fault=gpiftc.SensorFault(bias=0.01, onset=5.0))


def run(sc: gpiftc.Scenario) -> float:
    """Not run by the test (a simulation): type-checked only."""
    result: gpiftc.Result = gpiftc.simulate(sc)
    limit = gpiftc.tolerance_limit(sc, "actuator")
    return result.summary.max_error_deg + (limit.magnitude or 0.0)
