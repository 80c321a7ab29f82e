"""The references q_d(t) (Sinusoid, RestToRest, Constant), sampled here, and the checks of their
range: a finite peak acceleration, and a URDF robot's position limits."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Tuple, Union

import numpy as np

from ._checks import Vector, VectorLike, _finite, _nonnegative, _positive, _vector

if TYPE_CHECKING:
    from .plants import Urdf


#: (q_d, q̇_d, q̈_d), each (steps, n).
Reference = Tuple[np.ndarray, np.ndarray, np.ndarray]


@dataclass(frozen=True)
class Sinusoid:
    """q_d,i(t) = offset_i + amplitude_i sin(2π f_i t + phase_i) [rad] on joint i. Each field is
    one value for every joint or one per joint (frequency [Hz] positive, phase [rad])."""

    amplitude: Vector = math.pi / 2  # type: ignore[assignment]  # the input form; kept as a tuple
    frequency: Vector = 0.2  # type: ignore[assignment]  # the input form; kept as a tuple
    offset: Vector = 0.0  # type: ignore[assignment]  # the input form; kept as a tuple
    phase: Vector = 0.0  # type: ignore[assignment]  # the input form; kept as a tuple
    if TYPE_CHECKING:  # the constructor takes each field's input form (the defaults are the fields')

        def __init__(
            self,
            amplitude: VectorLike = ...,
            frequency: VectorLike = ...,
            offset: VectorLike = ...,
            phase: VectorLike = ...,
        ) -> None: ...

    def __post_init__(self) -> None:
        object.__setattr__(self, "amplitude", _vector("trajectory.amplitude", self.amplitude, _finite))
        object.__setattr__(self, "offset", _vector("trajectory.offset", self.offset, _finite))
        object.__setattr__(self, "frequency", _vector("trajectory.frequency", self.frequency, _positive))
        object.__setattr__(self, "phase", _vector("trajectory.phase", self.phase, _finite))
        w = 2 * math.pi * max(self.frequency)  # the joint counts are checked by the Scenario
        _check_peak("trajectory.amplitude", self.amplitude, w * w, f"trajectory.frequency = {self.frequency!r}")

    def sample(self, t: np.ndarray, n: int) -> Reference:
        a, c = (np.broadcast_to(np.asarray(v), (n,)) for v in (self.amplitude, self.offset))
        w = 2 * math.pi * np.broadcast_to(np.asarray(self.frequency), (n,))
        phase = np.asarray(t)[:, None] * w + np.broadcast_to(np.asarray(self.phase), (n,))
        s, co = np.sin(phase), np.cos(phase)
        return c + a * s, a * w * co, -a * w * w * s


@dataclass(frozen=True)
class RestToRest:
    """Smooth rest-to-rest motion (quintic: zero velocity and acceleration at both ends),
    from `start` to `goal` over [t0, t0 + duration], holding before and after."""

    start: Vector = 0.0  # type: ignore[assignment]  # the input form; kept as a tuple
    goal: Vector = math.pi / 2  # type: ignore[assignment]  # the input form; kept as a tuple
    duration: float = 5.0
    t0: float = 0.0
    if TYPE_CHECKING:  # the constructor takes each field's input form (the defaults are the fields')

        def __init__(
            self, start: VectorLike = ..., goal: VectorLike = ..., duration: float = ..., t0: float = ...
        ) -> None: ...

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _vector("trajectory.start", self.start, _finite))
        object.__setattr__(self, "goal", _vector("trajectory.goal", self.goal, _finite))
        object.__setattr__(self, "duration", _positive("trajectory.duration", self.duration))
        object.__setattr__(self, "t0", _nonnegative("trajectory.t0", self.t0))
        if not math.isfinite(self.t0 + self.duration):
            raise ValueError(f"trajectory.t0 + trajectory.duration overflows ({self.t0!r} + {self.duration!r})")
        distance = max(map(abs, self.goal)) + max(map(abs, self.start))  # bounds |goal − start|
        peak_gain = 5.78 / self.duration / self.duration  # peak q̈_d per unit of distance
        over = f"trajectory.duration = {self.duration!r}"
        _check_peak("trajectory.goal - trajectory.start", (distance,), peak_gain, over)

    def sample(self, t: np.ndarray, n: int) -> Reference:
        q0 = np.broadcast_to(np.asarray(self.start), (n,))
        q1 = np.broadcast_to(np.asarray(self.goal), (n,))
        T = self.duration
        s = np.clip((t - self.t0) / T, 0.0, 1.0)[:, None]
        inside = ((t >= self.t0) & (t <= self.t0 + T))[:, None]
        d = q1 - q0
        pos = q0 + d * (10 * s**3 - 15 * s**4 + 6 * s**5)
        vel = np.where(inside, d * (30 * s**2 - 60 * s**3 + 30 * s**4) / T, 0.0)
        acc = np.where(inside, d * (60 * s - 180 * s**2 + 120 * s**3) / T**2, 0.0)
        return pos, vel, acc


@dataclass(frozen=True)
class Constant:
    """q_d(t) = value (regulation)."""

    value: Vector = 0.0  # type: ignore[assignment]  # the input form; kept as a tuple
    if TYPE_CHECKING:  # the constructor takes each field's input form (the defaults are the fields')

        def __init__(self, value: VectorLike = ...) -> None: ...

    def __post_init__(self) -> None:
        object.__setattr__(self, "value", _vector("trajectory.value", self.value, _finite))

    def sample(self, t: np.ndarray, n: int) -> Reference:
        q = np.broadcast_to(np.asarray(self.value, dtype=float), (len(t), n)).copy()
        z = np.zeros_like(q)
        return q, z, z.copy()


def _reference_range(trajectory: Union[Sinusoid, RestToRest, Constant], n: int) -> Tuple[np.ndarray, np.ndarray]:
    """The least and the greatest q_d(t) of each joint over all t (each trajectory stays within
    these: a sinusoid its offset ± amplitude, a quintic rest-to-rest motion its two ends)."""

    def per_joint(v: Any) -> np.ndarray:
        return np.broadcast_to(np.asarray(v, dtype=float), (n,))

    if isinstance(trajectory, Sinusoid):
        c, a = per_joint(trajectory.offset), np.abs(per_joint(trajectory.amplitude))
        return c - a, c + a
    if isinstance(trajectory, RestToRest):
        q0, q1 = per_joint(trajectory.start), per_joint(trajectory.goal)
        return np.minimum(q0, q1), np.maximum(q0, q1)
    v = per_joint(trajectory.value)
    return v, v


def _check_joint_limits(robot: "Urdf", trajectory: Union[Sinusoid, RestToRest, Constant]) -> None:
    """The reference must stay inside the URDF's position limits of every joint."""
    lo, hi = _reference_range(trajectory, robot.dof)
    info = robot.info
    for j, name in enumerate(robot.joint_names):
        lower, upper = info["lower"][j], info["upper"][j]
        if lo[j] < lower or hi[j] > upper:
            raise ValueError(
                f"trajectory: joint {name} (index {j}) goes over [{lo[j]:.6g}, {hi[j]:.6g}], outside its URDF "
                f"position limits [{lower:.6g}, {upper:.6g}]"
            )


def _check_peak(name: str, values: Tuple[float, ...], gain: float, over: str) -> None:
    """The reference's peak acceleration (gain · |value|) must be a finite number; `over` names the
    field that sets the gain (a sinusoid's frequency, a rest-to-rest move's duration)."""
    peak = max(abs(v) for v in values)
    if peak > 0 and not math.isfinite(peak * gain):
        raise ValueError(f"{name} = {values!r} with {over}: the reference's acceleration overflows")


TRAJECTORIES = {"sinusoid": Sinusoid, "rest_to_rest": RestToRest, "constant": Constant}

_TRAJECTORY_CLASSES = (Sinusoid, RestToRest, Constant)
