"""Whole closed-loop simulations in one C++ call, and their results."""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, fields
from typing import Optional, Tuple

import numpy as np

from . import _core
from .analysis import check_sampled_stability
from .config import Scenario


@dataclass(frozen=True)
class Summary:
    """The Definition 1 verdict of one run, plus fault-detection figures."""

    max_tau_commanded: float  # max |τ| before saturation [N m] (the one Definition 1 checks)
    max_tau_applied: float  # max |τ| after saturation [N m]
    max_error_deg: float  # max |q − q_d| [°]
    max_nominal_error_deg: float  # max |q − q_n| [°]
    stable: bool
    diverged_time: Optional[float]
    error_ok: bool
    torque_ok: bool
    tolerant: bool  # Definition 1: stable, |e| within the margin, |τ| within the limit
    first_violation: Optional[str]  # 'error' | 'torque' | 'stability' | None: which limit broke first
    first_violation_time: Optional[float]
    first_alarm_time: Optional[float]
    fault_onset: Optional[float]
    alarm_latency: Optional[float]
    false_alarm: bool
    steps_run: int
    stopped_early: bool
    non_finite_ticks: int

    @classmethod
    def from_core(cls, d: dict) -> "Summary":
        def opt(x):
            return None if x is None or (isinstance(x, float) and math.isnan(x)) else x

        return cls(**{f.name: opt(d[f.name]) if f.type.startswith("Optional") else d[f.name] for f in fields(cls)})


_TRACE = ("t", "q", "qd", "q_d", "q_n", "error", "tau_cmd", "tau_applied", "tau_ftc", "zhat1", "alarm")


class Result:
    """Recorded signals (numpy arrays, one row per recorded tick) and the summary.

    Arrays: t (k,), and (k, n) for q, qd, q_d, q_n, error (q − q_d), tau_cmd, tau_applied,
    tau_ftc, zhat1; alarm (k,) bool.
    """

    def __init__(self, scenario: Scenario, raw: dict):
        self.scenario = scenario
        self.summary = Summary.from_core(raw["summary"])
        trace = raw.get("trace", {})
        for name in _TRACE:
            setattr(self, name, trace.get(name, np.empty((0,))))

    @property
    def error_deg(self) -> np.ndarray:
        return np.degrees(self.error)

    def plot(self, path: Optional[str] = None, title: Optional[str] = None):
        """Tracking error, torque and ẑ₁ with the detection threshold and the alarm."""
        from .plots import plot_result

        return plot_result(self, path=path, title=title)

    def __repr__(self) -> str:
        s = self.summary
        return (f"Result(max_error_deg={s.max_error_deg:.4g}, max_tau={s.max_tau_commanded:.4g}, "
                f"stable={s.stable}, tolerant={s.tolerant}, first_alarm_time={s.first_alarm_time})")


class DivergenceWarning(RuntimeWarning):
    """A simulation left the divergence bound or produced NaN."""


def nominal_trajectory(scenario: Scenario, reference=None) -> Tuple[np.ndarray, np.ndarray]:
    """The nominal closed loop alone: (q_n, τ_n), each (steps, n). It does not depend on any fault,
    so a tolerance search computes it once and passes it to every run."""
    q_d, qd_d, qdd_d = reference if reference is not None else scenario.reference()
    return _core.nominal_trajectory(scenario.to_spec(), q_d, qd_d, qdd_d)


def simulate(scenario: Scenario, nominal=None, reference=None, stop_on_violation: bool = False,
             record: bool = True) -> Result:
    """Run one scenario in one C++ call.

    nominal: optional (q_n, τ_n) from :func:`nominal_trajectory` (reused instead of recomputed).
    stop_on_violation: stop as soon as a Definition 1 limit breaks (the summary says which).
    record: False skips the trace (summary only).
    """
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a gpiftc.Scenario, got {type(scenario).__name__}")
    check_sampled_stability(scenario, stacklevel=2)
    spec = scenario.to_spec()
    spec.stop_on_violation = bool(stop_on_violation)
    if not record:
        spec.decimation = 0
    q_d, qd_d, qdd_d = reference if reference is not None else scenario.reference()
    nq, ntau = nominal if nominal is not None else (None, None)
    raw = _core.simulate(spec, q_d, qd_d, qdd_d, nq, ntau)
    result = Result(scenario, raw)
    if not result.summary.stable:
        s = result.summary
        when = s.diverged_time if s.diverged_time is not None else s.first_violation_time
        where = f" at t = {when:.6g} s" if when is not None else ""
        warnings.warn(f"the simulation diverged{where} (state beyond divergence_bound={scenario.divergence_bound:g} "
                      f"or a non-finite torque)", DivergenceWarning, stacklevel=2)
    return result
