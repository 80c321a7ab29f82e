"""What a run is held to: Definition 1's limits, and the plausibility bounds on a measurement."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Optional


from .. import _core
from ._checks import Vector, VectorLike, _checked, _default


@dataclass(frozen=True)
class Limits:
    """Definition 1: max |q − q_d| ≤ error_deg [°] and max |τ| ≤ torque [N m] per joint (§4.4).
    None: the plant's default (``Pendulum.defaults()``, ``PlanarArm.defaults()``), filled in by
    the Scenario."""

    error_deg: Optional[float] = None
    torque: Optional[Vector] = None
    if TYPE_CHECKING:  # the constructor takes each field's input form (the defaults are the fields')

        def __init__(self, error_deg: Optional[float] = ..., torque: Optional[VectorLike] = ...) -> None: ...

    def __post_init__(self) -> None:
        attrs = {"error_limit_deg": "error_deg", "torque_limit": "torque"}
        _checked(self, _core.MonitorConfig, "limits", attrs=attrs, names=_core.MonitorConfig.python_names)


@dataclass(frozen=True)
class Plausibility:
    """Bounds on a finite measurement (a glitching encoder): a sample with |q − q_n| > max_error
    [rad] or |q̇| > max_velocity [rad/s] on some joint is held like a NaN sample (last torque,
    observers untouched) and counted in ``Summary.implausible_ticks``. The defaults (the kernel's)
    are far beyond any sane run; ``math.inf`` disables a bound."""

    max_error: Vector = _default(_core.PlausibilityConfig, "max_error")
    max_velocity: Vector = _default(_core.PlausibilityConfig, "max_velocity")
    if TYPE_CHECKING:  # the constructor takes each field's input form (the defaults are the fields')

        def __init__(self, max_error: VectorLike = ..., max_velocity: VectorLike = ...) -> None: ...

    def __post_init__(self) -> None:
        _checked(self, _core.PlausibilityConfig, "plausibility")
