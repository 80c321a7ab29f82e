"""The closed loop computed by the C++ kernel (gpiftc.simulate) equals the independent plain-Python
oracle tests/reference_impl.py tick for tick (docs/discrete-equations.md is the contract)."""
import math
import os
import sys

import numpy as np
import pytest

import gpiftc
from gpiftc import _core

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference_impl as ref  # noqa: E402


def _vec(v, n):
    return [float(x) for x in np.broadcast_to(np.asarray(v, dtype=float), (n,))]


def scenario_to_cfg(sc: gpiftc.Scenario) -> dict:
    """The oracle configuration of a gpiftc.Scenario (no measurement noise: the oracle has none)."""
    if any(x != 0 for x in sc.noise_std):
        raise ValueError("the oracle has no measurement noise")
    n = sc.plant.dof
    kind = sc.plant.kind
    names = _core.parameter_names(kind)
    spec = sc.to_spec()
    q_d, qd_d, qdd_d = sc.reference()
    cfg = {
        "plant": {"kind": kind, "params": dict(zip(names, sc.plant.values()))},
        "model": {"params": dict(zip(names, sc.nominal_model.values()))},
        "integrator": sc.integrator,
        "dt": sc.dt,
        "steps": sc.steps,
        "q_d": q_d.tolist(),
        "qd_d": qd_d.tolist(),
        "qdd_d": qdd_d.tolist(),
        "q0": _vec(spec.q0, n),
        "qd0": _vec(spec.qd0, n),
        "tau_max": _vec(sc.tau_max, n),
    }
    nom = sc.nominal
    if isinstance(nom, gpiftc.PdPlus):
        cfg["nominal"] = {"kind": "pdplus", "kp": _vec(nom.kp, n), "kv": _vec(nom.kv, n)}
    else:
        cfg["nominal"] = {"kind": "gpi", "zeta": _vec(nom.zeta, n), "omega_n": _vec(nom.omega_n, n),
                          "lambdas": _channels(nom.observer, n), "discretization": nom.discretization,
                          "observer_input": nom.observer_input}
    if sc.ftc is None:
        cfg["ftc"] = None
    else:
        f = sc.ftc
        cfg["ftc"] = {"zeta": _vec(f.zeta, n), "omega_n": _vec(f.omega_n, n), "lambdas": _channels(f.observer, n),
                      "discretization": f.discretization, "injection": f.injection,
                      "observer_input": f.observer_input, "threshold": _vec(f.threshold, n)}
    a = sc.actuator_fault
    cfg["actuator_fault"] = None if a is None else {
        "shape": a.shape, "magnitude": _vec(a.magnitude, n), "onset": a.onset, "frequency": a.frequency}
    s = sc.sensor_fault
    cfg["sensor_fault"] = None if s is None else {
        "bias": _vec(s.bias, n), "drift": _vec(s.drift, n), "onset": s.onset}
    p = sc.parameter_fault
    cfg["parameter_fault"] = None if p is None else {"name": p.name, "delta": p.delta, "onset": p.onset}
    d = sc.disturbance
    cfg["disturbance"] = None if d is None else {
        "offset": _vec(d.offset, n), "amplitude": _vec(d.amplitude, n), "frequency": d.frequency, "phase": d.phase}
    return cfg


def _channels(obs, n):
    lam = [list(c) for c in obs.lambdas]
    return lam * n if len(lam) == 1 else lam
