"""The faults (actuator, sensor, parameter) and the external disturbance."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any


from .. import _core
from ._checks import FaultShape, Vector, VectorLike, _checked


@dataclass(frozen=True)
class ActuatorFault:
    """f_a: the actuator delivers τ + f_a(t). shape: step (a), ramp (a (t − t_f)), sinusoid."""

    magnitude: Vector = 3.4  # type: ignore[assignment]  # the input form; kept as a tuple
    onset: float = 10.0
    shape: FaultShape = "step"
    frequency: float = 1.0
    if TYPE_CHECKING:  # the constructor takes each field's input form (the defaults are the fields')

        def __init__(
            self, magnitude: VectorLike = ..., onset: float = ..., shape: FaultShape = ..., frequency: float = ...
        ) -> None: ...

    def __post_init__(self) -> None:  # its shapes: the kernel's but 'none' (no fault is None here)
        shapes = tuple(s for s in _core.FaultShape.__members__ if s != "none")
        _checked(self, _core.ActuatorFaultConfig, "actuator_fault", choices={"shape": shapes})


@dataclass(frozen=True)
class SensorFault:
    """f_s: from t_f the measured position is q + bias + drift (t − t_f)."""

    bias: Vector = 0.0  # type: ignore[assignment]  # the input form; kept as a tuple
    drift: Vector = 0.0  # type: ignore[assignment]  # the input form; kept as a tuple
    onset: float = 10.0
    if TYPE_CHECKING:  # the constructor takes each field's input form (the defaults are the fields')

        def __init__(self, bias: VectorLike = ..., drift: VectorLike = ..., onset: float = ...) -> None: ...

    def __post_init__(self) -> None:
        _checked(self, _core.SensorFaultConfig, "sensor_fault")


@dataclass(frozen=True)
class ParameterFault:
    """α = α₀ + Δα on a plant parameter from t_f (eq. 10); the paper's f₂ is Δm = 26 kg."""

    name: str = "m"
    delta: float = 26.0
    onset: float = 10.0

    def __post_init__(self) -> None:
        _checked(self, _core.ParameterFaultConfig, "parameter_fault")

    def faulty(self, plant: Any) -> Any:
        """The plant after the fault: its parameter `name` moved by `delta` (ValueError if that
        is not a valid plant)."""
        return plant.with_parameter(self.name, plant.parameter(self.name) + self.delta)


@dataclass(frozen=True)
class Disturbance:
    """Δd(t) = offset + amplitude sin(2π f t + φ), an external torque on the true plant."""

    offset: Vector = 0.0  # type: ignore[assignment]  # the input form; kept as a tuple
    amplitude: Vector = 0.0  # type: ignore[assignment]  # the input form; kept as a tuple
    frequency: float = 1.0
    phase: float = 0.0
    if TYPE_CHECKING:  # the constructor takes each field's input form (the defaults are the fields')

        def __init__(
            self, offset: VectorLike = ..., amplitude: VectorLike = ..., frequency: float = ..., phase: float = ...
        ) -> None: ...

    def __post_init__(self) -> None:
        _checked(self, _core.DisturbanceConfig, "disturbance")
