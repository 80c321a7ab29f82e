"""Parameter paths: a swept parameter is named by its path in :class:`gpiftc.Scenario`
(``plant.B``, ``actuator_fault.onset``, ``ftc.observer.bandwidth``, ``q0[1]``…); the paths a base
scenario has, their check, and a scenario with some of them set."""

from __future__ import annotations

import dataclasses
from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np

from ..config import ActuatorFault, Disturbance, ObserverDesign, ParameterFault, Scenario, SensorFault

_SECTIONS = (
    "plant",
    "model",
    "nominal",
    "ftc",
    "trajectory",
    "actuator_fault",
    "sensor_fault",
    "parameter_fault",
    "disturbance",
    "limits",
)
_TOP = ("dt", "duration", "integrator", "tau_max", "noise_std", "seed", "divergence_bound", "q0", "dq0")
_DEFAULTS = {
    "actuator_fault": ActuatorFault,
    "sensor_fault": SensorFault,
    "parameter_fault": ParameterFault,
    "disturbance": Disturbance,
}
_OBSERVER_KEYS = ("order", "bandwidth")


def _section(base: Scenario, name: str) -> Any:
    obj = getattr(base, name)
    if obj is None and name in _DEFAULTS:
        return _DEFAULTS[name]()
    if obj is None and name == "model":
        return base.design_model
    return obj


def valid_paths(base: Scenario) -> List[str]:
    """Every parameter path that can be swept on this base scenario."""
    paths = list(_TOP)
    for sec in _SECTIONS:
        obj = _section(base, sec)
        if obj is None:  # ftc = None
            continue
        for f in dataclasses.fields(obj):
            if f.name == "observer":
                paths += [f"{sec}.observer.{k}" for k in _OBSERVER_KEYS]
            else:
                paths.append(f"{sec}.{f.name}")
    return sorted(paths)


def _split(path: str) -> Tuple[str, Optional[int]]:
    """'a.b[1]' → ('a.b', 1)."""
    if path.endswith("]") and "[" in path:
        head, idx = path[:-1].split("[", 1)
        try:
            i = int(idx)
        except ValueError:
            raise ValueError(f"sweep parameter {path!r}: the index must be an integer") from None
        if i < 0:
            raise ValueError(f"sweep parameter {path!r}: the index must be >= 0")
        return head, i
    return path, None


def check_path(base: Scenario, path: str) -> None:
    """Raise ValueError naming `path` and listing the valid ones when it is not a sweepable parameter."""
    if not isinstance(path, str):
        raise ValueError(f"sweep parameter names must be strings, got {path!r}")
    head, idx = _split(path)
    valid = valid_paths(base)
    if head not in valid:
        hint = ""
        if head.startswith("ftc.") and base.ftc is None:
            hint = " (the base scenario has ftc = None)"
        raise ValueError(f"unknown sweep parameter {path!r}{hint}; valid parameters: {', '.join(valid)}")
    if idx is not None:
        current = _current(base, head)
        if not isinstance(current, tuple) and not head.endswith(("q0", "dq0")):
            raise ValueError(f"sweep parameter {path!r}: {head} is not a per-joint vector")
        if idx >= base.plant.dof:
            raise ValueError(f"sweep parameter {path!r}: the {base.plant.kind} has joints 0..{base.plant.dof - 1}")


def _current(base: Scenario, head: str) -> Any:
    parts = head.split(".")
    if len(parts) == 1:
        return getattr(base, head)
    return getattr(_section(base, parts[0]), parts[1], None)


def _vector_with(current: Any, n: int, i: int, value: Any) -> list:
    v = list(np.broadcast_to(np.asarray(current, dtype=object), (n,)))
    v[i] = value
    return v


def _observer_from(obs: ObserverDesign, order: Any = None, bandwidth: Any = None) -> ObserverDesign:
    p = obs.order if order is None else order
    if bandwidth is None:
        lam0 = abs(obs.lambdas[0][-1])
        bandwidth = lam0 ** (1.0 / (obs.order + 2))
    if isinstance(p, float) and p.is_integer():
        p = int(p)
    return ObserverDesign.bandwidth(bandwidth, p)


def apply_point(base: Scenario, values: Mapping[str, Any], check: bool = True) -> Scenario:
    """The base scenario with each path set to its value (validated like any Scenario).
    check=False skips the path check (the sweep checks its paths once, up front)."""
    top: Dict[str, Any] = {}
    sections: Dict[str, Dict[str, Any]] = {}
    observers: Dict[str, Dict[str, Any]] = {}
    n = base.plant.dof
    for path, value in values.items():
        if check:
            check_path(base, path)
        head, idx = _split(path)
        if isinstance(value, np.generic):
            value = value.item()
        parts = head.split(".")
        if len(parts) == 1:
            top[head] = (
                _vector_with(top.get(head, _current_vector(base, head)), n, idx, value) if idx is not None else value
            )
        elif len(parts) == 3:  # <section>.observer.<order|bandwidth>
            observers.setdefault(parts[0], {})[parts[2]] = value
        else:
            sec, name = parts
            changes = sections.setdefault(sec, {})
            if idx is not None:
                changes[name] = _vector_with(changes.get(name, getattr(_section(base, sec), name)), n, idx, value)
            else:
                changes[name] = value
    for sec, obs in observers.items():
        current = _section(base, sec).observer
        sections.setdefault(sec, {})["observer"] = _observer_from(current, obs.get("order"), obs.get("bandwidth"))
    kw = dict(top)
    for sec, changes in sections.items():
        kw[sec] = dataclasses.replace(_section(base, sec), **changes)
    return base.replace(**kw)


def _current_vector(base: Scenario, name: str) -> Any:
    """A top-level vector field as the run uses it: q0 / dq0 left at None are q_d(0) / q̇_d(0)."""
    if name in ("q0", "dq0") and getattr(base, name) is None:
        return base.initial_state()[0 if name == "q0" else 1]
    return getattr(base, name)


def _validated(base: Scenario, point: Mapping[str, Any], where: str = "", check: bool = True) -> Scenario:
    try:
        return apply_point(base, point, check)
    except ValueError as e:
        desc = ", ".join(f"{p} = {_plain(v)!r}" for p, v in point.items())
        raise ValueError(f"sweep{where}: {desc}: {e}") from None


def _plain(v: Any) -> Any:
    return v.item() if isinstance(v, np.generic) else v
