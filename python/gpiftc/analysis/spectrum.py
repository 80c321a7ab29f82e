"""Stability read from a loop's matrices: the spectral radius, the growth rate of the tick map
M = I + dt D from the eigenvalues of D (exact for any dt), the neutral modes, and the search for
the largest stable dt."""

from __future__ import annotations

import math
from typing import Any, Callable, Optional, Tuple

import numpy as np


def spectral_radius(M: np.ndarray) -> float:
    """max |eigenvalue| of a matrix (inf if it has non-finite entries: the map overflows)."""
    if not np.all(np.isfinite(M)):
        return math.inf
    return float(np.max(np.abs(np.linalg.eigvals(M))))


def sampled_growth_rate(D: np.ndarray, dt: float) -> float:
    """log ρ(I + dt D) / dt [1/s]: < 0 iff the tick map M = I + dt D is stable. From the
    eigenvalues μ of D, |1 + dt μ|² = 1 + dt (2 Re μ + dt |μ|²), which stays exact for a small dt.
    inf when D has non-finite entries (the step overflows)."""
    if not np.all(np.isfinite(D)):
        return math.inf
    return _growth(np.linalg.eigvals(D), dt)


def _growth(mu: np.ndarray, dt: float) -> float:
    if len(mu) == 0:
        return -math.inf
    s = float(np.max(2 * mu.real + dt * np.abs(mu) ** 2))
    return math.log1p(dt * s) / (2 * dt) if dt * s > -1.0 else -math.inf


def neutral_tolerance(X: np.ndarray) -> float:
    """|λ| below which an eigenvalue of X cannot be told from 0 in double precision: rounding of
    size ε·n·max|X| moves a zero eigenvalue of a Jordan block of up to 3 by (ε n max|X|)^(1/3)."""
    return float((np.finfo(float).eps * len(X) * np.abs(X).max()) ** (1.0 / 3.0))


def _split_neutral(X: np.ndarray) -> Tuple[np.ndarray, int]:
    """The eigenvalues of X that are not at 0 (to neutral_tolerance), and how many are."""
    ev = np.linalg.eigvals(X)
    neutral = np.abs(ev) < neutral_tolerance(X)
    return ev[~neutral], int(neutral.sum())


def _positive_dt(dt: Any) -> float:
    try:
        v = float(dt)
    except (TypeError, ValueError):
        raise ValueError(f"dt must be a number, got {dt!r}") from None
    if not (v > 0 and math.isfinite(v)):
        raise ValueError(f"dt must be positive and finite, got {dt!r}")
    return v


def largest_stable_dt(
    is_stable: Callable[[float], bool], dt: float, lowest: Optional[float] = None, rtol: float = 1e-4
) -> Optional[float]:
    """The largest step ≤ dt at which is_stable(step): steps down from dt by factors of 0.8 to the
    first stable step (not below ``lowest``, default dt/10⁴), then bisects to relative precision
    rtol. None when no step tried in [lowest, dt] is stable."""
    dt = _positive_dt(dt)
    lowest = dt * 1e-4 if lowest is None else _positive_dt(lowest)
    if is_stable(dt):
        return dt
    hi, lo = dt, dt * 0.8
    while not is_stable(lo):
        hi, lo = lo, lo * 0.8
        if lo < lowest:
            return None
    while hi - lo > rtol * lo:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if is_stable(mid) else (lo, mid)
    return lo
