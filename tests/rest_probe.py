"""The linear-regime runs that check the linear analysis against the kernel (test_analysis.py,
test_linearize.py): a loop at rest at q* on a constant reference but for a small initial offset,
and the growth rate of a recorded signal's envelope."""

import math
import warnings

import numpy as np

from gpiftc import Constant, LoopInstabilityWarning, Scenario


def rest_probe(dt, plant, at, offset, **fields):
    """At rest at q* = `at` (a constant reference) but for q(0) = q* + offset (one number, or one
    per joint); no disturbance, no saturation; every tick recorded for 1 s. The other Scenario
    fields are `fields`; a loop the analysis predicts unstable is built without its warning."""
    at = np.broadcast_to(np.asarray(at, dtype=float), (plant.dof,))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LoopInstabilityWarning)
        return Scenario(
            plant=plant,
            trajectory=Constant(tuple(at)),
            disturbance=None,
            tau_max=math.inf,
            q0=tuple(at + offset),
            dt=dt,
            duration=1.0,
            decimation=1,
            **fields,
        )


def envelope_rate(x):
    """Per-tick growth rate of max|x| from the third to the last quarter of the run."""
    k = len(x)
    return math.log(np.abs(x[3 * k // 4 :]).max() / np.abs(x[k // 2 : 3 * k // 4]).max()) / (k / 4)
