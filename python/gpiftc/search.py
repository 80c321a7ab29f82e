"""Tolerance limits: the largest fault magnitude for which the loop is still fault tolerant
(Definition 1: bounded, max |q − q_d| ≤ e_max, max |τ| ≤ τ_max), found by bracketing and bisection.

Every run of a search shares one nominal trajectory (it does not depend on the fault) and stops
at the first broken limit.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass
from typing import Any, Callable, Optional, Sequence, Tuple, Union

from .config import ActuatorFault, ParameterFault, Scenario, SensorFault
from .simulate import Summary, nominal_trajectory, simulate

FAMILIES = ("actuator", "mass", "sensor_bias", "parameter:<name>")
SLOT = {
    "actuator": "actuator_fault",
    "sensor_bias": "sensor_fault",
    "mass": "parameter_fault",
    "parameter": "parameter_fault",
}  # the Scenario field each family sets


class NotToleratedError(ValueError):
    """The fault-free loop already breaks a Definition 1 limit."""

    def __init__(self, message: str, summary: Summary) -> None:
        super().__init__(message)
        self.summary = summary


# Units of the plant parameters (config.Pendulum, config.PlanarArm), for reporting a
# parameter-fault magnitude.
PARAMETER_UNITS = {
    "pendulum": {
        "L": "m",
        "M": "kg",
        "m": "kg",
        "N": "(ratio)",
        "J": "kg·m²",
        "g": "m/s²",
        "B": "N·m·s/rad",
        "Fc": "N·m",
    },
    "planar_arm": {
        "m1": "kg",
        "m2": "kg",
        "l1": "m",
        "lc1": "m",
        "lc2": "m",
        "I1": "kg·m²",
        "I2": "kg·m²",
        "g": "m/s²",
        "B1": "N·m·s/rad",
        "B2": "N·m·s/rad",
        "Fc1": "N·m",
        "Fc2": "N·m",
    },
}


@dataclass(frozen=True)
class ToleranceResult:
    family: str
    magnitude: Optional[float]  # largest tolerated magnitude (within tol), in `unit`; None: no limit found
    limited_by: Optional[str]  # 'error' | 'torque' | 'divergence' | None (no limit found up to searched_up_to)
    tolerance: float
    runs: int
    at_limit: Summary  # the run at `largest_tolerated`, full horizon
    first_failing: Optional[float]  # smallest magnitude found not tolerated
    limit_found: bool = True  # False: every magnitude tried up to searched_up_to was tolerated
    searched_up_to: Optional[float] = None  # the largest magnitude tried (max_magnitude when no limit was found)
    largest_tolerated: Optional[float] = None  # = magnitude, or searched_up_to when no limit was found
    onset: Optional[float] = None  # the fault onset t_f the search used [s] (None for a custom family)
    joint: Optional[int] = None  # the faulty joint (None for a parameter fault or a custom family)
    unit: Optional[str] = None  # the magnitude's unit: N·m, N·m/s (ramp), rad, kg, …

    def describe(self) -> str:
        """One line: 'limit 4.4287 N·m (limited by torque)' or 'no limit found up to 10000 N·m'."""
        unit = f" {self.unit}" if self.unit else ""
        where = "custom fault family"
        if self.onset is not None:
            where = f"fault from t = {self.onset:g} s" + ("" if self.joint is None else f" on joint {self.joint}")
        if not self.limit_found:
            return f"{self.family}: no limit found up to {self.searched_up_to:g}{unit} ({where})"
        return (
            f"{self.family}: largest tolerated magnitude {self.magnitude:.6g}{unit} (within {self.tolerance:g}; "
            f"limited by {self.limited_by} at {self.first_failing:.6g}{unit}; {where})"
        )

    def as_dict(self) -> dict:
        return {
            "family": self.family,
            "magnitude": self.magnitude,
            "unit": self.unit,
            "limit_found": self.limit_found,
            "limited_by": self.limited_by,
            "searched_up_to": self.searched_up_to,
            "largest_tolerated": self.largest_tolerated,
            "first_failing": self.first_failing,
            "onset": self.onset,
            "joint": self.joint,
            "tolerance": self.tolerance,
            "runs": self.runs,
        }


@dataclass(frozen=True)
class FaultFamily:
    """A one-parameter family of faults on a scenario: calling it with a magnitude gives the
    scenario with that fault. The fault keeps the scenario's own fault of that kind (shape,
    frequency, drift), with its magnitude replaced, at `onset` on `joint`."""

    name: str
    unit: str
    onset: float
    joint: Optional[int]
    make: Callable[[float], Scenario] = dataclasses.field(repr=False, compare=False)

    def __call__(self, magnitude: float) -> Scenario:
        return self.make(magnitude)


def _parameter_unit(kind: str, name: str) -> str:
    """The unit of a plant parameter (a URDF robot's by the suffix of its name)."""
    if kind == "urdf":
        suffix = name.rsplit(".", 1)[-1]
        return {"mass": "kg", "damping": "N m s/rad", "friction": "N m"}.get(suffix, "(parameter units)")
    return PARAMETER_UNITS.get(kind, {}).get(name, "(parameter units)")


def _field_default(cls: type, name: str) -> Any:
    return next(f.default for f in dataclasses.fields(cls) if f.name == name)


def check_onset_within_run(onset: float, duration: float, where: str = "fault onset") -> None:
    """A fault whose onset is at or after the end of the run never acts: a search over its
    magnitude would report the fault-free loop. Refuse it, naming both values."""
    if not onset < duration:
        raise ValueError(
            f"{where} = {onset:g} s is at or after the end of the run (duration = {duration:g} s): "
            f"the fault would never act; give an onset below the duration"
        )


def _joint_of(own: Optional[Sequence[float]], n: int, joint: Optional[int], where: str) -> int:
    """The faulty joint: `joint` if given, else the one joint on which the scenario's own fault
    vector is non-zero (joint 0 when it has none)."""
    if joint is not None:
        if isinstance(joint, bool) or not isinstance(joint, numbers.Integral) or not 0 <= joint < n:
            raise ValueError(f"joint must be an integer in 0..{n - 1}, got {joint!r}")
        return int(joint)
    if own is None or not any(own):
        return 0
    if n == 1:
        return 0
    nonzero = [i for i, v in enumerate(own) if v] if len(own) == n else list(range(n))
    if len(nonzero) != 1:
        raise ValueError(
            f"the scenario's {where} = {list(own)} acts on joints {nonzero}: give joint= "
            f"(gpiftc tolerance --joint) to search one of them"
        )
    return nonzero[0]


def fault_family(
    scenario: Scenario, family: str, onset: Optional[float] = None, joint: Optional[int] = None
) -> FaultFamily:
    """magnitude → scenario with that fault. Families: 'actuator' (f₁: the scenario's actuator
    fault, default a step, of the given N m on `joint`), 'mass' (f₂: Δm on the pendulum's extra
    mass m, kg), 'sensor_bias' (rad on `joint`), 'parameter:NAME' (Δ on any plant parameter).

    onset (t_f) and joint default to the scenario's own fault of that family (its onset, and the
    one joint it acts on); without one, to the fault's default onset and joint 0. An onset at or
    after the end of the run is refused.
    """
    n = scenario.plant.dof
    if not isinstance(family, str):
        raise ValueError(f"family must be a string, got {family!r}")

    def on_joint(j: int, value: float) -> Tuple[float, ...]:
        v = [0.0] * n
        v[j] = value
        return tuple(v)

    j: Optional[int]
    if family == "actuator":
        own_actuator = scenario.actuator_fault
        has_own = own_actuator is not None
        j = ja = _joint_of(own_actuator.magnitude if own_actuator else None, n, joint, "actuator_fault.magnitude")
        actuator = own_actuator or ActuatorFault(magnitude=0.0)
        unit = "N·m/s" if actuator.shape == "ramp" else "N·m"
        at = actuator.onset if onset is None else onset
        make: Callable[[float], Scenario] = lambda f: scenario.replace(
            actuator_fault=dataclasses.replace(actuator, magnitude=on_joint(ja, f), onset=at)
        )
    elif family == "sensor_bias":
        own_sensor = scenario.sensor_fault
        has_own = own_sensor is not None
        j = js = _joint_of(own_sensor.bias if own_sensor else None, n, joint, "sensor_fault.bias")
        sensor = own_sensor or SensorFault()
        unit, at = "rad", sensor.onset if onset is None else onset
        make = lambda f: scenario.replace(sensor_fault=dataclasses.replace(sensor, bias=on_joint(js, f), onset=at))
    elif family == "mass" or family.startswith("parameter:"):
        name = "m" if family == "mass" else family.split(":", 1)[1]
        names = scenario.plant.parameter_names()
        if name not in names:
            raise ValueError(
                f"fault family {family!r}: the {scenario.plant.kind} has no parameter {name!r} "
                f"(it has {', '.join(names)})"
            )
        own = scenario.parameter_fault
        has_own = own is not None
        if own is not None and own.name != name:
            raise ValueError(
                f"fault family {family!r}: the scenario's parameter_fault is on {own.name!r}, which "
                f"the search would replace; search 'parameter:{own.name}' or remove that fault"
            )
        if joint is not None:
            raise ValueError(
                f"fault family {family!r} is a plant parameter fault: it has no joint (got joint={joint!r})"
            )
        j, unit = None, _parameter_unit(scenario.plant.kind, name)
        at = (own.onset if own is not None else _field_default(ParameterFault, "onset")) if onset is None else onset
        make = lambda f: scenario.replace(parameter_fault=ParameterFault(name=name, delta=f, onset=at))
    else:
        raise ValueError(f"unknown fault family {family!r} (known: {', '.join(FAMILIES)})")
    make(0.0)  # validates the onset like the fault itself (finite, >= 0)
    slot = SLOT[family.split(":")[0]]
    source = (
        "onset" if onset is not None else f"the scenario's {slot}.onset" if has_own else f"the default {slot}.onset"
    )
    check_onset_within_run(at, scenario.duration, source)
    return FaultFamily(family, unit, at, j, make)


def tolerance_limit(
    scenario: Scenario,
    family: Union[str, Callable[[float], Scenario]],
    tol: float = 1e-3,
    initial: float = 1.0,
    max_magnitude: float = 1e4,
    onset: Optional[float] = None,
    joint: Optional[int] = None,
    progress: Optional[Callable[[str], None]] = None,
) -> ToleranceResult:
    """Largest magnitude f ≥ 0 with the loop fault tolerant, to within `tol` (bisection).

    The fault acts from `onset` on `joint`, by default those of the scenario's own fault of that
    family (see fault_family). Brackets initial, 2·initial, … up to max_magnitude; when every
    one is tolerated the result says so (limit_found False, magnitude None, searched_up_to).
    The tolerated set is assumed to be an interval [0, f*] (true for the families here: a larger
    fault only makes the error and torque larger). The magnitude 0 must be tolerated.
    """
    for name, v in (("tol", tol), ("initial", initial), ("max_magnitude", max_magnitude)):
        if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be positive and finite, got {v!r}")
    if callable(family):
        if onset is not None or joint is not None:
            raise ValueError("onset and joint apply to a named fault family; a custom family sets its own")
        make, label, at, j, unit = family, getattr(family, "__name__", "custom"), None, None, None
    else:
        make = fault_family(scenario, family, onset=onset, joint=joint)
        label, at, j, unit = family, make.onset, make.joint, make.unit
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
            return simulate(make(f), nominal=nominal, reference=reference, stop_on_violation=True, record=False).summary

    s0 = verdict(0.0)
    if not s0.tolerant:
        raise NotToleratedError(
            f"the fault-free loop is not fault tolerant already (limit '{s0.first_violation}' broken "
            f"at t = {s0.first_violation_time}); no tolerance limit to search",
            s0,
        )
    lo, hi, hi_summary = 0.0, min(float(initial), float(max_magnitude)), None
    while True:  # bracket: initial, 2 initial, …, max_magnitude
        s = verdict(hi)
        if not s.tolerant:
            hi_summary = s
            break
        lo = hi
        if hi >= max_magnitude:
            break
        hi = min(2 * hi, float(max_magnitude))
    searched = hi  # no limit found: lo = hi = max_magnitude, tolerated
    while hi_summary is not None and hi - lo > tol:  # bisect
        mid = 0.5 * (lo + hi)
        s = verdict(mid)
        if s.tolerant:
            lo = mid
        else:
            hi, hi_summary = mid, s
        if progress:
            progress(f"{label}: [{lo:.6g}, {hi:.6g}]")
    at_lo = simulate(make(lo), nominal=nominal, reference=reference, record=False).summary
    found = hi_summary is not None
    return ToleranceResult(
        label,
        lo if found else None,
        hi_summary.first_violation if hi_summary is not None else None,
        tol,
        runs + 1,
        at_lo,
        hi if found else None,
        limit_found=found,
        searched_up_to=searched,
        largest_tolerated=lo,
        onset=at,
        joint=j,
        unit=unit,
    )
