"""Tolerance limits: the largest fault magnitude for which the loop is still fault tolerant
(Definition 1: bounded, max |q − q_d| ≤ e_max, max |τ| ≤ τ_max), found by bracketing and bisection.

Every run of a search shares one nominal trajectory (it does not depend on the fault) and stops
at the first broken limit.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Callable, List, Optional, Union

from . import _core
from .config import ActuatorFault, ParameterFault, Scenario, SensorFault
from .simulate import Summary, nominal_trajectory, simulate

FAMILIES = ("actuator", "mass", "sensor_bias", "parameter:<name>")


class NotToleratedError(ValueError):
    """The fault-free loop already breaks a Definition 1 limit."""

    def __init__(self, message: str, summary: Summary):
        super().__init__(message)
        self.summary = summary


@dataclass(frozen=True)
class ToleranceResult:
    family: str
    magnitude: float  # largest tolerated magnitude (within tol), in the fault's unit
    limited_by: Optional[str]  # 'error' | 'torque' | 'divergence' | None (never broken up to max_magnitude)
    tolerance: float
    runs: int
    at_limit: Summary  # the run at `magnitude`, full horizon
    first_failing: Optional[float]  # smallest magnitude found not tolerated

    def as_dict(self) -> dict:
        return {"family": self.family, "magnitude": self.magnitude, "limited_by": self.limited_by,
                "tolerance": self.tolerance, "runs": self.runs, "first_failing": self.first_failing}


def fault_family(scenario: Scenario, family: str, onset: float = 10.0, joint: int = 0) -> Callable[[float], Scenario]:
    """magnitude → scenario with that fault. Families: 'actuator' (f₁: step of the given N m on
    `joint`), 'mass' (f₂: Δm on the pendulum's extra mass m, kg), 'sensor_bias' (rad on `joint`),
    'parameter:NAME' (Δ on any plant parameter)."""
    n = scenario.plant.dof
    if not isinstance(family, str):
        raise ValueError(f"family must be a string, got {family!r}")
    if int(joint) != joint or not 0 <= joint < n:
        raise ValueError(f"joint must be in 0..{n - 1} for the {scenario.plant.kind}, got {joint!r}")

    def on_joint(value: float):
        v = [0.0] * n
        v[joint] = value
        return v

    if family == "actuator":
        return lambda f: scenario.replace(actuator_fault=ActuatorFault(magnitude=on_joint(f), onset=onset))
    if family == "sensor_bias":
        return lambda f: scenario.replace(sensor_fault=SensorFault(bias=on_joint(f), onset=onset))
    if family == "mass" or family.startswith("parameter:"):
        name = "m" if family == "mass" else family.split(":", 1)[1]
        names = _core.parameter_names(scenario.plant.kind)
        if name not in names:
            raise ValueError(f"fault family {family!r}: the {scenario.plant.kind} has no parameter {name!r} "
                             f"(it has {', '.join(names)})")
        return lambda f: scenario.replace(parameter_fault=ParameterFault(name=name, delta=f, onset=onset))
    raise ValueError(f"unknown fault family {family!r} (known: {', '.join(FAMILIES)})")


def tolerance_limit(scenario: Scenario, family: Union[str, Callable[[float], Scenario]], tol: float = 1e-3,
                    initial: float = 1.0, max_magnitude: float = 1e4, onset: float = 10.0, joint: int = 0,
                    progress: Optional[Callable[[str], None]] = None) -> ToleranceResult:
    """Largest magnitude f ≥ 0 with the loop fault tolerant, to within `tol` (bisection).

    The tolerated set is assumed to be an interval [0, f*] (true for the families here: a larger
    fault only makes the error and torque larger). The magnitude 0 must be tolerated.
    """
    for name, v in (("tol", tol), ("initial", initial), ("max_magnitude", max_magnitude)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be positive and finite, got {v!r}")
    make = family if callable(family) else fault_family(scenario, family, onset=onset, joint=joint)
    label = family if isinstance(family, str) else getattr(family, "__name__", "custom")
    base = scenario.replace(decimation=0)
    nominal = nominal_trajectory(base)
    reference = base.reference()
    runs = 0

    def verdict(f: float) -> Summary:
        nonlocal runs
        runs += 1
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # divergence is an answer here, not a surprise
            return simulate(make(f), nominal=nominal, reference=reference, stop_on_violation=True,
                            record=False).summary

    s0 = verdict(0.0)
    if not s0.tolerant:
        raise NotToleratedError(f"the fault-free loop is not fault tolerant already (limit '{s0.first_violation}' broken "
                         f"at t = {s0.first_violation_time}); no tolerance limit to search", s0)
    lo, hi, hi_summary = 0.0, float(initial), None
    while hi <= max_magnitude:  # bracket
        s = verdict(hi)
        if not s.tolerant:
            hi_summary = s
            break
        lo, hi = hi, hi * 2
    if hi_summary is None:
        at = simulate(make(lo), nominal=nominal, reference=reference, record=False).summary
        return ToleranceResult(label, lo, None, tol, runs + 1, at, None)
    while hi - lo > tol:  # bisect
        mid = 0.5 * (lo + hi)
        s = verdict(mid)
        if s.tolerant:
            lo = mid
        else:
            hi, hi_summary = mid, s
        if progress:
            progress(f"{label}: [{lo:.6g}, {hi:.6g}]")
    at = simulate(make(lo), nominal=nominal, reference=reference, record=False).summary
    return ToleranceResult(label, lo, hi_summary.first_violation, tol, runs + 1, at, hi)
