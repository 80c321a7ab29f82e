"""The distributions of a sweep's random parameters: Uniform, LogUniform, Normal, and a
``[sweep.random]`` table (``uniform = [low, high]``…) read as one of them."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from ..config import _finite, _is_number, _positive


@dataclass(frozen=True)
class _Interval:
    """A distribution on [low, high]: finite bounds, low < high."""

    low: float
    high: float

    def __post_init__(self) -> None:
        _check_interval(type(self).__name__, self.low, self.high)


@dataclass(frozen=True)
class Uniform(_Interval):
    """Uniform on [low, high]."""

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return rng.uniform(self.low, self.high, n)


@dataclass(frozen=True)
class LogUniform(_Interval):
    """log-uniform on [low, high], 0 < low < high."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.low > 0:
            raise ValueError(f"LogUniform: low must be positive, got {self.low!r}")

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return np.exp(rng.uniform(math.log(self.low), math.log(self.high), n))


@dataclass(frozen=True)
class Normal:
    """Normal(mean, std), truncated to [low, high] by redrawing (default: not truncated)."""

    mean: float
    std: float
    low: float = -math.inf
    high: float = math.inf

    def __post_init__(self) -> None:
        _finite("Normal: mean", self.mean)
        _positive("Normal: std", self.std)
        for name in ("low", "high"):
            v = getattr(self, name)
            if not _is_number(v) or math.isnan(v):
                raise ValueError(f"Normal: {name} must be a number, got {v!r}")
        if not self.low < self.high:
            raise ValueError(f"Normal: low ({self.low!r}) must be below high ({self.high!r})")

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        out = rng.normal(self.mean, self.std, n)
        for _ in range(1000):
            bad = (out < self.low) | (out > self.high)
            if not bad.any():
                return out
            out[bad] = rng.normal(self.mean, self.std, int(bad.sum()))
        raise ValueError(f"Normal({self.mean}, {self.std}) has almost no mass in [{self.low}, {self.high}]")


DISTRIBUTIONS = {"uniform": Uniform, "normal": Normal, "loguniform": LogUniform}


def _check_interval(name: str, low: float, high: float) -> None:
    for label, v in (("low", low), ("high", high)):
        _finite(f"{name}: {label}", v)
    if not low < high:
        raise ValueError(f"{name}: low ({low!r}) must be below high ({high!r}) (an empty range)")
    if not math.isfinite(high - low):
        raise ValueError(f"{name}: the range [{low!r}, {high!r}] is wider than the largest float")


def _distribution(path: str, d: Any) -> Any:
    if isinstance(d, (Uniform, Normal, LogUniform)):
        return d
    if isinstance(d, Mapping):
        kinds = [k for k in d if k in DISTRIBUTIONS]
        unknown = sorted(set(d) - set(DISTRIBUTIONS) - {"low", "high"})
        if unknown or len(kinds) != 1:
            bad = unknown[0] if unknown else None
            raise ValueError(
                f"random {path!r}: "
                + (f"unknown key {bad!r}; " if bad else "")
                + "give one of uniform = [low, high], loguniform = [low, high], "
                "normal = [mean, std] (with optional low, high)"
            )
        kind = kinds[0]
        args = d[kind]
        if not isinstance(args, (list, tuple)) or len(args) != 2:
            raise ValueError(f"random {path!r}: {kind} takes two numbers, got {args!r}")
        extra = {k: d[k] for k in ("low", "high") if k in d}
        if extra and kind != "normal":
            raise ValueError(f"random {path!r}: low/high truncate a normal distribution only")
        try:
            return DISTRIBUTIONS[kind](*args, **extra)
        except (ValueError, TypeError) as e:
            raise ValueError(f"random {path!r}: {e}") from None
    raise ValueError(f"random {path!r}: expected Uniform, Normal, LogUniform or a table, got {d!r}")
