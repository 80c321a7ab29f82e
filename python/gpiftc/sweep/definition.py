"""The definition of a sweep: grid axes × Monte Carlo samples, as the parameter columns of its
runs, checked value by value before anything runs."""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ..config import Scenario, _finite, _integer, _is_number, _positive
from .distributions import _distribution
from .paths import _validated, check_path
from .store import FORMAT

MAX_RUNS = 10**7  # the most runs one sweep may define (grid points × samples)


def _axis(path: str, values: Any) -> np.ndarray:
    where = f"grid {path!r}"
    if isinstance(values, Mapping):
        unknown = sorted(map(str, set(values) - {"start", "stop", "num", "step", "values"}))
        if unknown:
            raise ValueError(f"{where}: unknown key {unknown[0]!r} (known: num, start, step, stop, values)")
        if "values" in values:
            if len(values) > 1:
                raise ValueError(f"{where}: 'values' and {sorted(set(values) - {'values'})[0]!r} conflict; give one")
            values = values["values"]
        else:
            for key in ("start", "stop"):
                if key not in values:
                    raise ValueError(f"{where}: a range needs {key!r} (start, stop and num or step)")
            start, stop = _finite(f"{where}: start", values["start"]), _finite(f"{where}: stop", values["stop"])
            if ("num" in values) == ("step" in values):
                raise ValueError(f"{where}: a range needs one of num or step")
            if "num" in values:
                num = _integer(f"{where}: num", values["num"], 1, MAX_RUNS)
                values = np.linspace(start, stop, num)
            else:
                step = _positive(f"{where}: step", values["step"])
                if stop < start:
                    raise ValueError(f"{where}: an empty range (start={start}, stop={stop}, step={step})")
                count = math.floor((stop - start) / step + 1e-9) + 1
                if not count <= MAX_RUNS:
                    raise ValueError(
                        f"{where}: {start} to {stop} by {step} is {count:.3g} values; at most {MAX_RUNS:.0e}"
                    )
                values = start + step * np.arange(int(count))
    if isinstance(values, (str, bytes)) or np.ndim(values) == 0:
        values = [values]
    if not isinstance(values, (list, tuple, np.ndarray)):
        raise ValueError(f"{where}: give a list of values or a range table, got {values!r}")
    values = list(values)
    if not values:
        raise ValueError(f"{where} is empty")
    if len(values) > MAX_RUNS:
        raise ValueError(f"{where}: {len(values)} values; at most {MAX_RUNS:.0e}")
    numbers = all(_is_number(v) for v in values)
    if not numbers and not all(isinstance(v, str) for v in values):
        raise ValueError(f"{where}: values must be numbers (not booleans) or strings, all of one kind, got {values!r}")
    if numbers:
        return np.array([_finite(f"{where}[{i}]", v) for i, v in enumerate(values)])
    return np.asarray(values, dtype=str)


@dataclass(frozen=True)
class SweepDefinition:
    """The list of runs: grid axes × Monte Carlo samples, as parameter columns."""

    base: Scenario
    axes: Tuple[Tuple[str, np.ndarray], ...]
    random: Tuple[Tuple[str, Any], ...]
    samples: int
    seed: int
    draws: Tuple[Tuple[str, np.ndarray], ...]  # (path, (samples,) values)

    @classmethod
    def build(
        cls,
        base: Scenario,
        grid: Optional[Mapping] = None,
        random: Optional[Mapping] = None,
        samples: Optional[int] = None,
        seed: int = 0,
        validate: bool = True,
    ) -> "SweepDefinition":
        """The definition; validate=False leaves the values unchecked (call .validate())."""
        if not isinstance(base, Scenario):
            raise ValueError(f"base must be a gpiftc.Scenario, got {type(base).__name__}")
        for name, table in (("grid", grid), ("random", random)):
            if table is not None and not isinstance(table, Mapping):
                raise ValueError(f"{name} must be a table of parameter paths, got {table!r}")
        grid = dict(grid or {})
        random = dict(random or {})
        seed = _integer("seed", seed, 0, 2**128)
        if random and samples is None:
            raise ValueError("random parameters need samples = the number of Monte Carlo draws")
        if samples is not None:
            samples = _integer("samples", samples, 1, MAX_RUNS)
        if not grid and not random and samples is None:
            raise ValueError("nothing to sweep: give grid and/or random parameters")
        both = sorted(set(grid) & set(random))
        if both:
            raise ValueError(f"sweep parameter {both[0]!r} is both in grid and in random")
        for path in list(grid) + list(random):
            check_path(base, path)
        axes = tuple((p, _axis(p, v)) for p, v in grid.items())
        points = math.prod(len(a) for _, a in axes) * max(samples or 1, 1)
        if points > MAX_RUNS:
            raise ValueError(f"the sweep defines {points:.3g} runs (grid points × samples); at most {MAX_RUNS:.0e}")
        dists = tuple((p, _distribution(p, d)) for p, d in random.items())
        samples = int(samples) if samples is not None else 0
        children = np.random.SeedSequence(int(seed)).spawn(len(dists))
        draws = tuple((p, d.draw(np.random.default_rng(c), samples)) for (p, d), c in zip(dists, children))
        defn = cls(base, axes, dists, samples, int(seed), draws)
        if validate:
            defn.validate()
        return defn

    def values_to_check(self) -> List[Tuple[str, Any]]:
        """(path, value) pairs that validate() checks: each distinct grid value once, and the
        extremes of every drawn column. Their number is the sum of the axis lengths, not the
        number of runs."""
        out = [(p, v) for p, arr in self.axes for v in np.unique(arr)]
        out += [(p, v) for p, arr in self.draws if arr.size for v in np.unique([arr.min(), arr.max()])]
        return out

    def validate(
        self, values: Optional[Sequence[Tuple[str, Any]]] = None, on_value: Optional[Callable[[], None]] = None
    ) -> None:
        """Each of `values` (default values_to_check()) on the base scenario with the other grid
        axes at their first value (a magnitude axis beside an onset axis is checked at that onset),
        so that a bad value fails before anything runs, by name. (The paths were checked in build;
        every run's scenario is validated again when its chunk builds it.)"""
        firsts = {p: arr[0] for p, arr in self.axes}
        for p, v in self.values_to_check() if values is None else values:
            _validated(self.base, {**firsts, p: v}, check=False)
            if on_value is not None:
                on_value()

    @property
    def grid_shape(self) -> Tuple[int, ...]:
        return tuple(len(a) for _, a in self.axes)

    @property
    def runs(self) -> int:
        return int(np.prod(self.grid_shape, dtype=np.int64)) * max(self.samples, 1)

    @property
    def parameters(self) -> List[str]:
        return [p for p, _ in self.axes] + [p for p, _ in self.draws]

    def columns(self, start: int, stop: int) -> Dict[str, np.ndarray]:
        """Parameter values of runs start … stop−1 (plus 'sample' when there are draws)."""
        idx = np.arange(start, stop, dtype=np.int64)
        m = max(self.samples, 1)
        cell, sample = np.divmod(idx, m)
        out: Dict[str, np.ndarray] = {}
        if self.axes:
            multi = np.unravel_index(cell, self.grid_shape)
            for (p, arr), k in zip(self.axes, multi):
                out[p] = arr[k]
        for p, arr in self.draws:
            out[p] = arr[sample]
        if self.samples:
            out["sample"] = sample
        return out

    def digest(self, chunk_size: int, stop_on_violation: bool) -> str:
        h = hashlib.sha256()
        h.update(FORMAT.encode())
        h.update(repr(self.base).encode())
        h.update(repr((chunk_size, bool(stop_on_violation), self.samples, self.seed, self.random)).encode())
        for p, arr in self.axes + self.draws:
            h.update(p.encode())
            h.update(str(arr.dtype).encode())
            h.update(np.ascontiguousarray(arr).tobytes())
        return h.hexdigest()
