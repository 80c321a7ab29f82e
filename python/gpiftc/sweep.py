"""Parameter sweeps: grids and seeded Monte Carlo draws over any scenario parameter, run in batches
by the C++ kernel (``_core.simulate_batch``: a thread pool, GIL released, summaries only).

    from gpiftc.sweep import Normal, Uniform, sweep
    res = sweep(Scenario(duration=5.0),
                grid={"actuator_fault.magnitude": np.linspace(0, 4, 41),
                      "actuator_fault.onset": [1.0, 2.0, 3.0]},
                random={"plant.B": Uniform(0.0, 0.05), "plant.Fc": Normal(0.01, 0.003, low=0.0)},
                samples=20, seed=1, out="sweep-out")

A parameter is named by its path in :class:`gpiftc.Scenario` (``valid_paths(base)`` lists them):
``plant.B``, ``actuator_fault.onset``, ``nominal.kp``, ``ftc.omega_n``, ``limits.error_deg``,
``dt``… A vector field takes a scalar (every joint) or ``path[i]`` (joint i only; ``q0[i]`` and
``qd0[i]`` left at None keep the other joints at q_d(0), q̇_d(0)). A fault table that is ``None``
in the base scenario is created with its defaults when one of its fields is swept (its onset,
10 s, must then fall inside the run: sweep or set the onset for shorter runs).
``ftc.observer.order`` and ``ftc.observer.bandwidth`` (and ``nominal.observer.*`` for a GPI
nominal controller) replace the observer by ``ObserverDesign.bandwidth(ω_o, order)``: all p+2
roots at −ω_o. ω_o is the swept bandwidth, or else the geometric mean of the base observer's root
magnitudes (λ₀^(1/(p+2)); 10 rad/s for the paper's design), so only the order changes.

Every value is checked before anything runs: each grid value with the other axes at their first
value, and at most MAX_RUNS runs in all. The grid is the Cartesian product of its axes (the first
axis varies slowest); Monte Carlo ``samples`` draws are repeated at every grid point (common
random numbers: draw s is the same plant at every grid point). Results are one row per run, a
pandas DataFrame when pandas is installed (``as_frame``), else a numpy structured array.

With ``out=DIR`` every finished chunk is written atomically (tmp file + ``os.replace``) under
``DIR/chunks`` next to a manifest keyed by a hash of the sweep definition; rerunning the same
sweep after an interruption skips the finished chunks and writes byte-identical
``DIR/results.npz`` and ``DIR/results.csv``. ``executor=`` takes any
``concurrent.futures.Executor`` or a Dask ``distributed.Client``; docs/sweeps.md has the details.
"""
from __future__ import annotations

import concurrent.futures
import csv
import dataclasses
import hashlib
import inspect
import json
import math
import os
import warnings
import zipfile
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from . import _core
from .analysis import check_sampled_stability
from .config import (ActuatorFault, Disturbance, ObserverDesign, ParameterFault, Scenario, SensorFault, _bool, _finite,
                     _integer, _is_number, _positive, _string)
from .search import check_onset_within_run as _check_onset
from .simulate import simulate_batch

__all__ = ["Uniform", "Normal", "LogUniform", "SweepDefinition", "sweep", "tolerance_limits", "valid_paths",
           "apply_point", "check_path", "load",
           "save_csv", "save_npz", "tolerated_magnitudes", "plot_tolerance_map", "plot_tolerated_histogram",
           "from_config", "run_config"]

FORMAT = "gpiftc-sweep/1"
MAX_RUNS = 10**7  # the most runs one sweep may define (grid points × samples)

# ----------------------------------------------------------------------------- distributions
@dataclass(frozen=True)
class Uniform:
    """Uniform on [low, high]."""

    low: float
    high: float

    def __post_init__(self):
        _check_interval("Uniform", self.low, self.high)

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return rng.uniform(self.low, self.high, n)


@dataclass(frozen=True)
class LogUniform:
    """log-uniform on [low, high], 0 < low < high."""

    low: float
    high: float

    def __post_init__(self):
        _check_interval("LogUniform", self.low, self.high)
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

    def __post_init__(self):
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


def _check_interval(name, low, high):
    for label, v in (("low", low), ("high", high)):
        _finite(f"{name}: {label}", v)
    if not low < high:
        raise ValueError(f"{name}: low ({low!r}) must be below high ({high!r}) (an empty range)")
    if not math.isfinite(high - low):
        raise ValueError(f"{name}: the range [{low!r}, {high!r}] is wider than the largest float")


# ----------------------------------------------------------------------------- parameter paths
_SECTIONS = ("plant", "model", "nominal", "ftc", "trajectory", "actuator_fault", "sensor_fault", "parameter_fault",
             "disturbance", "limits")
_TOP = ("dt", "duration", "integrator", "tau_max", "noise_std", "seed", "divergence_bound", "q0", "qd0")
_DEFAULTS = {"actuator_fault": ActuatorFault, "sensor_fault": SensorFault, "parameter_fault": ParameterFault,
             "disturbance": Disturbance}
_OBSERVER_KEYS = ("order", "bandwidth")


def _section(base: Scenario, name: str):
    obj = getattr(base, name)
    if obj is None and name in _DEFAULTS:
        return _DEFAULTS[name]()
    if obj is None and name == "model":
        return base.nominal_model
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
        if not isinstance(current, tuple) and not head.endswith(("q0", "qd0")):
            raise ValueError(f"sweep parameter {path!r}: {head} is not a per-joint vector")
        if idx >= base.plant.dof:
            raise ValueError(f"sweep parameter {path!r}: the {base.plant.kind} has joints 0..{base.plant.dof - 1}")


def _current(base: Scenario, head: str):
    parts = head.split(".")
    if len(parts) == 1:
        return getattr(base, head)
    return getattr(_section(base, parts[0]), parts[1], None)


def _vector_with(current, n: int, i: int, value):
    v = list(np.broadcast_to(np.asarray(current, dtype=object), (n,)))
    v[i] = value
    return v


def _observer_from(obs: ObserverDesign, order=None, bandwidth=None) -> ObserverDesign:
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
            top[head] = _vector_with(top.get(head, _current_vector(base, head)), n, idx, value) if idx is not None else value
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


def _current_vector(base: Scenario, name: str):
    """A top-level vector field as the run uses it: q0 / qd0 left at None are q_d(0) / q̇_d(0)."""
    if name in ("q0", "qd0") and getattr(base, name) is None:
        return base.initial_state()[0 if name == "q0" else 1]
    return getattr(base, name)


# ----------------------------------------------------------------------------- the definition
def _axis(path: str, values) -> np.ndarray:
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
                    raise ValueError(f"{where}: {start} to {stop} by {step} is {count:.3g} values; at most {MAX_RUNS:.0e}")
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


def _distribution(path: str, d) -> Any:
    if isinstance(d, (Uniform, Normal, LogUniform)):
        return d
    if isinstance(d, Mapping):
        kinds = [k for k in d if k in DISTRIBUTIONS]
        unknown = sorted(set(d) - set(DISTRIBUTIONS) - {"low", "high"})
        if unknown or len(kinds) != 1:
            bad = unknown[0] if unknown else None
            raise ValueError(f"random {path!r}: " + (f"unknown key {bad!r}; " if bad else "") +
                             "give one of uniform = [low, high], loguniform = [low, high], "
                             "normal = [mean, std] (with optional low, high)")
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
    def build(cls, base: Scenario, grid: Optional[Mapping] = None, random: Optional[Mapping] = None,
              samples: Optional[int] = None, seed: int = 0, validate: bool = True) -> "SweepDefinition":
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

    def validate(self, values: Optional[Sequence[Tuple[str, Any]]] = None,
                 on_value: Optional[Callable[[], None]] = None) -> None:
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


def _validated(base: Scenario, point: Mapping[str, Any], where: str = "", check: bool = True) -> Scenario:
    try:
        return apply_point(base, point, check)
    except ValueError as e:
        desc = ", ".join(f"{p} = {_plain(v)!r}" for p, v in point.items())
        raise ValueError(f"sweep{where}: {desc}: {e}") from None


def _plain(v):
    return v.item() if isinstance(v, np.generic) else v


# ----------------------------------------------------------------------------- running one chunk
_SUMMARY_FIELDS = [
    ("max_error_deg", "f8"), ("error_limit_deg", "f8"), ("error_margin_deg", "f8"),
    ("max_tau_commanded", "f8"), ("torque_limit", "f8"), ("torque_margin", "f8"), ("max_tau_applied", "f8"),
    ("max_nominal_error_deg", "f8"), ("bounded", "?"), ("error_ok", "?"), ("torque_ok", "?"), ("tolerant", "?"),
    ("first_violation", "U10"), ("first_violation_time", "f8"), ("first_alarm_time", "f8"), ("fault_onset", "f8"),
    ("alarm_latency", "f8"), ("false_alarm", "?"), ("diverged_time", "f8"), ("steps_run", "i8"),
    ("stopped_early", "?"), ("non_finite_ticks", "i8"), ("implausible_ticks", "i8"),
]
_VIOLATIONS = np.array(["", "error", "torque", "divergence"])


def _dtype(defn: SweepDefinition) -> np.dtype:
    fields: List[Tuple[str, Any]] = [("index", "i8")]
    for p, arr in defn.axes + defn.draws:
        fields.append((p, arr.dtype.str if arr.dtype.kind == "U" else "f8"))
    if defn.samples:
        fields.append(("sample", "i8"))
    return np.dtype(fields + _SUMMARY_FIELDS)


def _run_chunk(base: Scenario, start: int, cols: Dict[str, np.ndarray], params: List[str], dtype: np.dtype,
               threads: int, stop_on_violation: bool, share_nominal: bool = True) -> np.ndarray:
    """Runs start, start+1, … (parameter values in `cols`) in one simulate_batch call; one
    structured row per run. Module-level and given only picklable values, for any executor."""
    count = len(next(iter(cols.values()))) if cols else 0
    stop = start + count
    scenarios = []
    err_limit = np.empty(count)
    tq_limit = np.empty(count)
    for j in range(count):
        point = {p: cols[p][j] for p in params}
        sc = _validated(base, point, f" run {start + j}", check=j == 0)
        check_sampled_stability(sc)  # cached per configuration
        scenarios.append(sc)
        err_limit[j] = sc.limits.error_deg
        tq_limit[j] = min(sc.limits.torque)
    s = simulate_batch(scenarios, threads=threads, stop_on_violation=stop_on_violation, share_nominal=share_nominal)
    out = np.zeros(count, dtype=dtype)
    out["index"] = np.arange(start, stop)
    for p in params:
        out[p] = cols[p]
    if "sample" in cols:
        out["sample"] = cols["sample"]
    for name, _ in _SUMMARY_FIELDS:
        if name in s and name != "first_violation":
            out[name] = s[name]
    out["first_violation"] = _VIOLATIONS[np.asarray(s["first_violation"], dtype=int)]
    out["error_limit_deg"] = err_limit
    out["error_margin_deg"] = err_limit - s["max_error_deg"]
    out["torque_limit"] = tq_limit
    out["torque_margin"] = tq_limit - s["max_tau_commanded"]
    return out


# ----------------------------------------------------------------------------- files
_TMP = ".tmp-"  # a file being written is PATH.tmp-PID until os.replace moves it to PATH


def _write_atomic(path: str, write: Callable[[Any], None], mode: str = "wb") -> None:
    tmp = f"{path}{_TMP}{os.getpid()}"
    try:
        with open(tmp, mode, **({} if "b" in mode else {"newline": "", "encoding": "utf-8"})) as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True  # exists, owned by someone else
    return True


def _remove_stale_tmp(directory: str) -> List[str]:
    """Remove the PATH.tmp-PID files of writers that are no longer running (a killed sweep)."""
    removed = []
    for name in os.listdir(directory):
        head, sep, pid = name.rpartition(_TMP)
        if not sep or not head or not pid.isdigit() or _pid_alive(int(pid)):
            continue
        os.remove(os.path.join(directory, name))
        removed.append(name)
    return removed


def save_npz(path: str, results) -> None:
    """Atomic, byte-reproducible .npz (fixed zip timestamps) holding the array 'results'."""
    arr = _as_array(results)

    def write(f):
        with zipfile.ZipFile(f, "w", compression=zipfile.ZIP_STORED) as z:
            info = zipfile.ZipInfo("results.npy", date_time=(1980, 1, 1, 0, 0, 0))
            with z.open(info, "w", force_zip64=True) as g:
                np.lib.format.write_array(g, arr, allow_pickle=False)

    _write_atomic(path, write)


def _fmt(v) -> str:
    if isinstance(v, (bool, np.bool_)):
        return "True" if v else "False"
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return str(v)


def save_csv(path: str, results) -> None:
    """Atomic CSV, one row per run, floats written with round-trip precision."""
    arr = _as_array(results)

    def write(f):
        w = csv.writer(f, lineterminator="\n")
        w.writerow(arr.dtype.names)
        for row in arr.tolist():
            w.writerow([_fmt(v) for v in row])

    _write_atomic(path, write, "w")


def _load_npz(path: str) -> np.ndarray:
    with np.load(path, allow_pickle=False) as z:
        return z["results"]


def load(path: str, as_frame: Optional[bool] = None):
    """Read results back: a sweep directory, its results.npz, or a results CSV."""
    if os.path.isdir(path):
        path = os.path.join(path, "results.npz")
    if path.endswith(".csv"):
        try:
            import pandas as pd
        except ImportError:
            raise ValueError("reading a results CSV needs pandas; load the .npz instead") from None
        df = pd.read_csv(path, keep_default_na=False, na_values=["nan"])
        return df if as_frame is not False else df.to_records(index=False)
    return _finish(_load_npz(path), as_frame)


def _as_array(results) -> np.ndarray:
    if isinstance(results, np.ndarray):
        return results
    if hasattr(results, "to_records"):  # a DataFrame
        return _from_frame(results)
    raise ValueError(f"results must be a structured array or a DataFrame, got {type(results).__name__}")


def _from_frame(df) -> np.ndarray:
    cols = []
    for name in df.columns:
        v = df[name].to_numpy()
        if v.dtype == object:
            v = v.astype(str)
        cols.append((name, v))
    out = np.zeros(len(df), dtype=[(n, v.dtype) for n, v in cols])
    for n, v in cols:
        out[n] = v
    return out


def _finish(arr: np.ndarray, as_frame: Optional[bool]):
    if as_frame is False:
        return arr
    try:
        import pandas as pd
    except ImportError:
        if as_frame:
            raise ValueError("as_frame=True needs pandas (pip install pandas)") from None
        return arr
    return pd.DataFrame({n: arr[n] for n in arr.dtype.names})


# ----------------------------------------------------------------------------- the sweep
def _default_chunk(runs: int) -> int:
    return max(1, min(256, -(-runs // 8)))


def _executor_of(executor):
    if executor is None:
        return None
    if hasattr(executor, "get_executor") and not isinstance(executor, concurrent.futures.Executor):
        return executor.get_executor()  # a dask distributed.Client
    if not hasattr(executor, "submit"):
        raise ValueError(f"executor must be a concurrent.futures.Executor or a dask Client, got {executor!r}")
    return executor


def sweep(base: Scenario, grid: Optional[Mapping[str, Any]] = None, random: Optional[Mapping[str, Any]] = None,
          samples: Optional[int] = None, seed: int = 0, *, out: Optional[str] = None,
          chunk_size: Optional[int] = None, executor=None, threads: Optional[int] = None, progress: bool = True,
          as_frame: Optional[bool] = None, stop_on_violation: bool = False, share_nominal: bool = True,
          on_chunk: Optional[Callable[[int, np.ndarray], None]] = None, overwrite: bool = False):
    """Run every point of a grid × Monte Carlo sweep; one row per run (see the module docstring).

    grid: path → values (a sequence, or {start, stop, num} / {start, stop, step} / {values}).
    random: path → Uniform / Normal / LogUniform (or {uniform = [lo, hi]}...), `samples` draws
    from `seed`. out: a directory for resumable chunk files and results.npz / results.csv.
    executor: None (in-process, `threads` C++ threads per chunk, default all cores), any
    concurrent.futures.Executor, or a dask distributed.Client (one task per chunk; `threads`
    defaults to 1 there, the executor's workers supply the parallelism).
    stop_on_violation: stop each run at its first broken Definition 1 limit (faster; the maxima
    then cover the run up to that point only). on_chunk(i, rows): called after chunk i is saved.
    """
    stop_on_violation = _bool("stop_on_violation", stop_on_violation)
    if out is not None:
        out = _directory("out", out)
    defn = SweepDefinition.build(base, grid, random, samples, seed, validate=False)
    _validate_with_progress(defn, progress)
    n = defn.runs
    if chunk_size is None:
        chunk_size = _default_chunk(n)
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) or chunk_size < 1:
        raise ValueError(f"chunk_size must be an integer >= 1, got {chunk_size!r}")
    chunk_size = int(chunk_size)
    pool = _executor_of(executor)
    if threads is None:
        threads = 0 if pool is None else 1
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 0:
        raise ValueError(f"threads must be an integer >= 0 (0: all cores), got {threads!r}")
    bounds = [(s, min(n, s + chunk_size)) for s in range(0, n, chunk_size)]
    digest = defn.digest(chunk_size, stop_on_violation)

    done: Dict[int, np.ndarray] = {}
    chunk_dir = None
    if out is not None:
        chunk_dir = _prepare_dir(out, defn, digest, n, chunk_size, len(bounds), overwrite)
        dtype = _dtype(defn)
        for i in range(len(bounds)):
            arr = _load_chunk(os.path.join(chunk_dir, f"{digest[:16]}-{i:06d}.npz"), dtype, *bounds[i],
                              defn.columns(*bounds[i]))
            if arr is not None:
                done[i] = arr

    bar = _progress_bar(progress, n, sum(len(a) for a in done.values()))

    def finished(i: int, arr: np.ndarray):
        if chunk_dir is not None:
            save_npz(os.path.join(chunk_dir, f"{digest[:16]}-{i:06d}.npz"), arr)
        done[i] = arr
        if bar is not None:
            bar.update(len(arr))
        if on_chunk is not None:
            on_chunk(i, arr)

    todo = [i for i in range(len(bounds)) if i not in done]
    dtype, params = _dtype(defn), defn.parameters

    def args(i):
        start, stop = bounds[i]
        return (defn.base, start, defn.columns(start, stop), params, dtype, threads, stop_on_violation, share_nominal)

    try:
        if pool is None:
            for i in todo:
                finished(i, _run_chunk(*args(i)))
        else:
            futures = {pool.submit(_run_chunk, *args(i)): i for i in todo}
            try:
                for fut in concurrent.futures.as_completed(futures):
                    finished(futures[fut], fut.result())
            finally:
                for fut in futures:
                    fut.cancel()
    finally:
        if bar is not None:
            bar.close()
    results = np.concatenate([done[i] for i in range(len(bounds))]) if bounds else np.zeros(0, _dtype(defn))
    if out is not None:
        save_npz(os.path.join(out, "results.npz"), results)
        save_csv(os.path.join(out, "results.csv"), results)
    return _finish(results, as_frame)


def _directory(name: str, value) -> str:
    """An output directory: a non-empty path (str or os.PathLike)."""
    if isinstance(value, os.PathLike):
        value = os.fspath(value)
    return _string(name, value)


def _prepare_dir(out: str, defn: SweepDefinition, digest: str, n: int, chunk_size: int, chunks: int,
                 overwrite: bool) -> str:
    chunk_dir = os.path.join(out, "chunks")
    os.makedirs(chunk_dir, exist_ok=True)
    manifest_path = os.path.join(out, "manifest.json")
    manifest = {"format": FORMAT, "hash": digest, "runs": n, "chunk_size": chunk_size, "chunks": chunks,
                "parameters": defn.parameters, "grid_shape": list(defn.grid_shape), "samples": defn.samples,
                "seed": defn.seed}
    for d in (out, chunk_dir):
        _remove_stale_tmp(d)
    if os.path.exists(manifest_path):
        old = _read_manifest(manifest_path, overwrite)
        if old is None or old["hash"] != digest:
            if not overwrite:
                raise ValueError(f"{out!r} holds a different sweep (manifest hash {str(old['hash'])[:12]}…, this "
                                 f"sweep {digest[:12]}…); use another directory or overwrite=True (gpiftc sweep "
                                 f"--overwrite)")
            for name in os.listdir(chunk_dir):
                os.remove(os.path.join(chunk_dir, name))
    if not os.path.exists(manifest_path) or overwrite:
        _write_atomic(manifest_path, lambda f: f.write(json.dumps(manifest, indent=2, sort_keys=True) + "\n"), "w")
    return chunk_dir


def _read_manifest(path: str, overwrite: bool) -> Optional[dict]:
    """The manifest of a sweep directory; None when it is corrupt and overwrite is set (it is
    rewritten then); a corrupt one without overwrite raises ValueError naming the file."""
    try:
        with open(path, encoding="utf-8") as f:
            old = json.load(f)
        if not isinstance(old, dict) or old.get("format") != FORMAT or not isinstance(old.get("hash"), str):
            raise ValueError(f"not a {FORMAT} manifest")
        return old
    except (UnicodeDecodeError, ValueError) as e:  # json.JSONDecodeError is a ValueError
        if overwrite:
            return None
        raise ValueError(f"{path} is corrupt ({e}); delete it, or overwrite=True (gpiftc sweep --overwrite) "
                         f"to start this sweep afresh in that directory") from None
    except OSError as e:
        raise ValueError(f"cannot read {path}: {e.strerror or e}") from None


def _load_chunk(path: str, dtype: np.dtype, start: int, stop: int,
                columns: Mapping[str, np.ndarray]) -> Optional[np.ndarray]:
    """Chunk rows start … stop−1 from `path`, or None (the chunk is redone) when the file is
    missing, unreadable, or holds other rows: another dtype or length, or other run indices or
    parameter values than `columns` (a chunk file copied over another one, with a warning)."""
    if not os.path.exists(path):
        return None
    try:
        arr = _load_npz(path)
    except Exception:  # noqa: BLE001 - an unreadable chunk is simply redone
        return None
    if arr.dtype != dtype or len(arr) != stop - start:
        return None
    expected = {"index": np.arange(start, stop), **columns}
    wrong = [name for name, col in expected.items() if not np.array_equal(arr[name], col)]
    if wrong:
        warnings.warn(f"{path} does not hold runs {start}…{stop - 1} of this sweep (its {wrong[0]!r} column "
                      f"differs): the chunk is run again", RuntimeWarning, stacklevel=3)
        return None
    return arr


def _progress_bar(progress: bool, total: int, initial: int, desc: str = "sweep", unit: str = "run", **kw):
    if not progress:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    return tqdm(total=total, initial=initial, unit=unit, desc=desc, smoothing=0.1, **kw)


def _validate_with_progress(defn: SweepDefinition, progress: bool) -> None:
    """defn.validate(), with a bar of its own that shows when checking takes more than a
    second (a grid axis of 10⁶ values)."""
    values = defn.values_to_check()
    bar = _progress_bar(progress, len(values), 0, desc="checking values", unit="value", delay=1.0, leave=False)
    try:
        defn.validate(values, None if bar is None else lambda: bar.update(1))
    finally:
        if bar is not None:
            bar.close()


# ----------------------------------------------------------------------------- tolerance limits per draw
def _batch(scenarios: Sequence[Scenario], threads: int, stop_on_violation: bool) -> Dict[str, np.ndarray]:
    return simulate_batch(scenarios, threads=threads, stop_on_violation=stop_on_violation)


_TOLERANCE_BATCH = 4096  # points per simulate_batch call of tolerance_limits (bounds the memory of the specs)


def tolerance_limits(base: Scenario, magnitude: str = "actuator_fault.magnitude", random: Optional[Mapping] = None,
                     samples: Optional[int] = None, seed: int = 0, grid: Optional[Mapping] = None, low: float = 0.0,
                     high: float = 10.0, tol: float = 1e-3, threads: int = 0, as_frame: Optional[bool] = None,
                     progress: bool = False):
    """The largest tolerated `magnitude` (Definition 1) for every point of a grid × Monte Carlo
    definition, by bisection on [low, high] to `tol`, all points in lockstep: each bisection step
    is one simulate_batch call per 4096 points (runs stop at their first broken limit).

    The fault acts from its onset in each point's scenario (the base's fault table, or a swept
    onset); an onset at or after the end of a run is refused, naming the point.
    Columns: the parameters, 'sample', 'tolerated' (NaN when `low` already is not tolerated;
    `high` when every magnitude up to `high` is, then only a lower bound), 'limit_found' (False
    when `high` is tolerated: no limit up to `high`), 'limited_by' (the limit broken just above,
    '' when no limit was found), 'first_failing'.
    Assumes, like search.tolerance_limit, that the tolerated magnitudes form an interval from low.
    """
    check_path(base, magnitude)
    if grid and magnitude in grid or random and magnitude in random:
        raise ValueError(f"{magnitude!r} is the bisected parameter; do not also put it in grid or random")
    low, high, tol = _finite("low", low), _finite("high", high), _finite("tol", tol)
    threads = _integer("threads", threads, 0, 4096)
    if not low < high:
        raise ValueError(f"low ({low}) must be below high ({high}) (an empty range)")
    if not tol > 0:
        raise ValueError(f"tol must be positive, got {tol}")
    if not grid and not random:
        defn = SweepDefinition(base, (), (), 0, int(seed), ())
    else:
        defn = SweepDefinition.build(base, grid, random, samples, seed, validate=False)
        _validate_with_progress(defn, progress)
    _validated(base, {magnitude: low})
    _validated(base, {magnitude: high})
    n = defn.runs
    cols = defn.columns(0, n)
    params = defn.parameters
    fault = magnitude.split(".")[0]  # the fault table that holds the bisected field

    def scenario(j: int, m: float, first: bool) -> Scenario:
        sc = _validated(base, {**{p: cols[p][j] for p in params}, magnitude: m}, f" point {j}", check=False)
        onset = getattr(getattr(sc, fault, None), "onset", None)
        if first and onset is not None:
            _check_onset(onset, sc.duration, f"tolerance_limits point {j}: {fault}.onset")
        return sc

    def run(mags: np.ndarray, which: np.ndarray, first: bool = False) -> Dict[str, np.ndarray]:
        parts = []
        for k in range(0, len(which), _TOLERANCE_BATCH):  # the points' scenarios are built per batch
            scs = [scenario(j, float(m), first) for j, m in zip(which[k:k + _TOLERANCE_BATCH],
                                                                  mags[k:k + _TOLERANCE_BATCH])]
            parts.append(_batch(scs, threads, True))
        return {key: np.concatenate([p[key] for p in parts]) for key in ("tolerant", "first_violation")}

    everyone = np.arange(n)
    lo = np.full(n, float(low))
    hi = np.full(n, float(high))
    steps = max(0, int(math.ceil(math.log2((high - low) / tol))))
    bar = _progress_bar(progress, steps + 2, 0, desc="bisection", unit="step")
    s_lo = run(lo, everyone, first=True)
    s_hi = run(hi, everyone)
    if bar is not None:
        bar.update(2)
    ok_lo = np.asarray(s_lo["tolerant"], bool)
    ok_hi = np.asarray(s_hi["tolerant"], bool)
    limited = _VIOLATIONS[np.asarray(s_hi["first_violation"], int)].astype("U10")
    limited[ok_hi] = ""
    active = ok_lo & ~ok_hi
    for _ in range(steps):
        idx = np.flatnonzero(active & (hi - lo > tol))
        if idx.size == 0:
            break
        mid = 0.5 * (lo[idx] + hi[idx])
        s = run(mid, idx)
        good = np.asarray(s["tolerant"], bool)
        lo[idx[good]] = mid[good]
        hi[idx[~good]] = mid[~good]
        limited[idx[~good]] = _VIOLATIONS[np.asarray(s["first_violation"], int)[~good]]
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    fields = [("index", "i8")] + [(p, a.dtype.str if a.dtype.kind == "U" else "f8") for p, a in defn.axes + defn.draws]
    if defn.samples:
        fields.append(("sample", "i8"))
    fields += [("tolerated", "f8"), ("limit_found", "?"), ("limited_by", "U10"), ("first_failing", "f8")]
    out = np.zeros(n, dtype=fields)
    out["index"] = everyone
    for p in params:
        out[p] = cols[p]
    if defn.samples:
        out["sample"] = cols["sample"]
    out["tolerated"] = np.where(ok_lo, np.where(ok_hi, high, lo), np.nan)
    out["limit_found"] = ~(ok_lo & ok_hi)
    out["limited_by"] = np.where(ok_lo, limited, _VIOLATIONS[np.asarray(s_lo["first_violation"], int)])
    out["first_failing"] = np.where(ok_lo, np.where(ok_hi, np.nan, hi), low)
    return _finish(out, as_frame)


# ----------------------------------------------------------------------------- analysis and plots
def _cols(results) -> Dict[str, np.ndarray]:
    arr = _as_array(results)
    return {n: arr[n] for n in arr.dtype.names}


def tolerated_magnitudes(results, magnitude: str = "actuator_fault.magnitude", by: Optional[Sequence[str]] = None):
    """For every group of runs equal in the `by` columns (default: every parameter column but
    `magnitude`, i.e. each Monte Carlo sample / other grid point), the largest grid magnitude m
    such that every run with magnitude ≤ m is tolerant (NaN when the smallest already is not).
    Returns (groups: structured array of the `by` values, tolerated: float array)."""
    c = _cols(results)
    if magnitude not in c:
        raise ValueError(f"results have no column {magnitude!r}")
    if by is None:
        summary = {n for n, _ in _SUMMARY_FIELDS} | {"index", magnitude}
        by = [n for n in c if n not in summary]
    for b in by:
        if b not in c:
            raise ValueError(f"results have no column {b!r}")
    keys = list(zip(*[c[b] for b in by])) if by else [()] * len(c[magnitude])
    groups: Dict[tuple, List[Tuple[float, bool]]] = {}
    for k, m, ok in zip(keys, c[magnitude], c["tolerant"]):
        groups.setdefault(k, []).append((float(m), bool(ok)))
    gkeys = list(groups)
    tol = np.empty(len(gkeys))
    for j, k in enumerate(gkeys):
        best = math.nan
        for m, ok in sorted(groups[k]):
            if not ok:
                break
            best = m
        tol[j] = best
    gdt = np.dtype([(b, c[b].dtype) for b in by])
    garr = np.array([tuple(k) for k in gkeys], dtype=gdt) if by else np.zeros(len(gkeys), dtype=gdt)
    return garr, tol


def plot_tolerance_map(results, x: str = "actuator_fault.onset", y: str = "actuator_fault.magnitude",
                       value: str = "max_error_deg", limit: Optional[float] = None, path: Optional[str] = None,
                       ax=None, title: Optional[str] = None):
    """max |e| (or `value`) over the x × y grid, worst case over every other column, with the
    Definition 1 boundary (value = limit, default the error limit: 2°) drawn as a contour."""
    import matplotlib
    if path is not None and ax is None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from .plots import quantity, quantity_label

    c = _cols(results)
    for name in (x, y, value):
        if name not in c:
            raise ValueError(f"results have no column {name!r} (columns: {', '.join(c)})")
    xs, ys = np.unique(c[x]), np.unique(c[y])
    if len(xs) < 2 or len(ys) < 2:
        raise ValueError(f"a tolerance map needs at least 2 values of {x!r} and of {y!r}")
    z = np.full((len(ys), len(xs)), -np.inf)
    ix, iy = np.searchsorted(xs, c[x]), np.searchsorted(ys, c[y])
    v = np.where(np.isfinite(c[value]), c[value], np.inf)
    np.maximum.at(z, (iy, ix), v)
    if limit is None:
        limit = float(np.max(c["error_limit_deg"])) if value == "max_error_deg" and "error_limit_deg" in c else None
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
    else:
        fig = ax.figure
    finite = z[np.isfinite(z)]
    vmax = 3 * limit if limit is not None else (float(finite.max()) if finite.size else 1.0)
    zc = np.minimum(np.where(np.isfinite(z), z, vmax), vmax)  # diverged runs (inf/NaN) shown at the top colour
    mesh = ax.pcolormesh(xs, ys, zc, shading="nearest", vmin=0.0, vmax=vmax, cmap="viridis")
    fig.colorbar(mesh, ax=ax, label=f"worst-case {quantity_label(value)}" + (f", clipped at {vmax:g}" if limit is not None else ""),
                 extend="max")
    if "tolerant" in c:  # cells where some run breaks Definition 1 (error, torque or divergence)
        bad = np.zeros_like(z, dtype=bool)
        np.logical_or.at(bad, (iy, ix), ~c["tolerant"].astype(bool))
        gx, gy = np.meshgrid(xs, ys)
        ax.scatter(gx[bad], gy[bad], marker="x", color="r", s=18, label="not tolerant (Definition 1)")
    if limit is not None and zc.min() < limit < zc.max():
        ax.contour(xs, ys, zc, levels=[limit], colors="m", linewidths=2)
        name, unit = quantity(value)
        ax.plot([], [], color="m", lw=2, label=f"{name} = {limit:g}{' ' + unit if unit not in ('', '°') else unit}")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=8, frameon=False)
    ax.set_xlabel(quantity_label(x))
    ax.set_ylabel(quantity_label(y))
    ax.set_title(title or f"worst-case {quantity(value)[0]} per cell")
    if path is not None:
        fig.savefig(path, dpi=120, bbox_inches="tight")
        if own:
            plt.close(fig)
    return fig


def plot_tolerated_histogram(results, magnitude: str = "actuator_fault.magnitude", by: Optional[Sequence[str]] = None,
                             bins: int = 20, path: Optional[str] = None, ax=None, title: Optional[str] = None):
    """Histogram of the tolerated magnitude over Monte Carlo samples: from a tolerance_limits
    table (its 'tolerated' column, bisection precision) or from sweep results
    (tolerated_magnitudes: grid resolution)."""
    import matplotlib
    if path is not None and ax is None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from .plots import quantity, quantity_label

    c = _cols(results)
    tol = c["tolerated"] if "tolerated" in c else tolerated_magnitudes(results, magnitude, by)[1]
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
    else:
        fig = ax.figure
    finite = tol[np.isfinite(tol)]
    ax.hist(finite, bins=bins, color="tab:blue", edgecolor="k")
    if len(finite) < len(tol):
        ax.text(0.02, 0.95, f"not drawn: {len(tol) - len(finite)} not tolerant at the smallest magnitude",
                transform=ax.transAxes, va="top")
    name = quantity(magnitude)[0]
    ax.set_xlabel(f"largest tolerated {quantity_label(magnitude)}" + ("" if "tolerated" in c else " (grid resolution)"))
    ax.set_ylabel("samples")
    ax.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    drawn = f"{len(finite)} of {len(tol)} samples drawn" if len(finite) < len(tol) else f"{len(tol)} samples"
    ax.set_title(title or f"largest tolerated {name}: {drawn}")
    if path is not None:
        fig.savefig(path, dpi=120, bbox_inches="tight")
        if own:
            plt.close(fig)
    return fig


# ----------------------------------------------------------------------------- TOML configuration
_SWEEP_KEYS = ("grid", "random", "samples", "seed", "chunk_size", "out", "stop_on_violation", "threads", "plot")
_PLOT_KEYS = {"map": ("x", "y", "value", "limit", "file"), "histogram": ("magnitude", "bins", "file")}


def _flatten(table: Mapping, leaf: Callable[[Any], bool], prefix: str = "") -> Dict[str, Any]:
    out: Dict[str, Any] = {}
    for k, v in table.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping) and not leaf(v):
            out.update(_flatten(v, leaf, key + "."))
        else:
            out[key] = v
    return out


def from_config(data: Mapping, where: str = "config") -> Tuple[Scenario, Dict[str, Any]]:
    """A parsed sweep TOML: ``[scenario]`` (keys of Scenario.from_dict) and ``[sweep]`` (grid,
    random, samples, seed, chunk_size, out, stop_on_violation, threads, plot). Returns
    (base scenario, keyword arguments of sweep() plus 'plot'). Every key is checked here, by name."""
    if not isinstance(data, Mapping):
        raise ValueError(f"{where} must be a table")
    unknown = sorted(map(str, set(data) - {"scenario", "sweep"}))
    if unknown:
        raise ValueError(f"{where}: unknown top-level key {unknown[0]!r} (known: scenario, sweep)")
    if "sweep" not in data:
        raise ValueError(f"{where}: a [sweep] table is required")
    try:
        scenario = data.get("scenario", {})
        if not isinstance(scenario, Mapping):
            raise ValueError(f"must be a table, got {scenario!r}")
        base = Scenario.from_dict(dict(scenario))
    except ValueError as e:
        raise ValueError(f"{where}: [scenario] {e}") from None
    sw = data["sweep"]
    if not isinstance(sw, Mapping):
        raise ValueError(f"{where}: sweep must be a table")
    unknown = sorted(map(str, set(sw) - set(_SWEEP_KEYS)))
    if unknown:
        raise ValueError(f"{where}: [sweep] unknown key {unknown[0]!r} (known: {', '.join(sorted(_SWEEP_KEYS))})")
    try:
        kw = _sweep_options(sw)
        for name in ("grid", "random", "plot"):
            if not isinstance(sw.get(name, {}), Mapping):
                raise ValueError(f"[sweep] {name} must be a table, got {sw[name]!r}")
        range_keys = {"start", "stop", "num", "step", "values"}
        kw["grid"] = _flatten(sw.get("grid", {}), lambda v: bool(set(v) & range_keys))
        # a distribution table holds numbers and lists only; a table holding tables is a dotted path
        kw["random"] = _flatten(sw.get("random", {}), lambda v: not any(isinstance(x, Mapping) for x in v.values()))
        kw["plot"] = _plot_options(base, sw.get("plot", {}), set(kw["grid"]) | set(kw["random"]))
    except ValueError as e:
        raise ValueError(f"{where}: {e}") from None
    return base, kw


_PLOT_FILES = {"map": "tolerance_map.png", "histogram": "tolerated_histogram.png"}  # default file names


def _plot_default(function, name: str):
    return inspect.signature(function).parameters[name].default


def _check_plots(base: Scenario, kw: Mapping[str, Any], plot: Mapping[str, Mapping], where: str) -> None:
    """Everything the [sweep.plot] tables need from the sweep, checked before it runs: a map's
    x and y swept with at least 2 values each, a histogram's magnitude on the grid, known
    columns, numbers where numbers go, and files that can be written."""
    from .outputs import figure_file

    grid, random, samples = kw.get("grid") or {}, kw.get("random") or {}, kw.get("samples")
    for path in list(grid) + list(random):  # a typo in a swept path first, by name
        check_path(base, path)

    def values_of(path: str) -> int:  # distinct values the sweep gives `path`
        if path in grid:
            return len(np.unique(_axis(path, grid[path])))
        return int(samples or 0) if path in random else 0

    columns = set(grid) | set(random) | {n for n, t in _SUMMARY_FIELDS if not t.startswith("U")} | {"index"}
    for name, table in plot.items():
        label = f"{where}: [sweep.plot.{name}]"
        figure_file(f"{label} file", os.path.join(kw["out"], table.get("file", _PLOT_FILES[name])))
        if name == "map":
            for axis in ("x", "y"):
                path = table.get(axis, _plot_default(plot_tolerance_map, axis))
                if values_of(path) < 2:
                    raise ValueError(f"{label} {axis} = {path!r}: a tolerance map needs at least 2 values of each "
                                     f"axis; the sweep gives it {values_of(path)} (sweep it in [sweep.grid] with 2 or "
                                     f"more values)")
            value = table.get("value", _plot_default(plot_tolerance_map, "value"))
            if value not in columns:
                raise ValueError(f"{label} value = {value!r} is not a numeric column of the results "
                                 f"(known: {', '.join(sorted(columns))})")
            limit = table.get("limit")
            if limit is not None and (isinstance(limit, bool) or not isinstance(limit, (int, float))
                                      or not math.isfinite(limit)):
                raise ValueError(f"{label} limit must be a finite number, got {limit!r}")
        else:
            path = table.get("magnitude", _plot_default(plot_tolerated_histogram, "magnitude"))
            if path not in grid:
                raise ValueError(f"{label} magnitude = {path!r} must be a [sweep.grid] parameter (the histogram reads "
                                 f"the largest tolerated grid value of each other point)")
            bins = table.get("bins")
            if "bins" in table and (isinstance(bins, bool) or not isinstance(bins, int) or bins < 1):
                raise ValueError(f"{label} bins must be an integer >= 1, got {bins!r}")


def _sweep_options(sw: Mapping) -> Dict[str, Any]:
    """The scalar [sweep] keys, each checked."""
    checks = {"samples": lambda n, v: _integer(n, v, 1, MAX_RUNS), "seed": lambda n, v: _integer(n, v, 0, 2**128),
              "chunk_size": lambda n, v: _integer(n, v, 1, MAX_RUNS), "threads": lambda n, v: _integer(n, v, 0, 4096),
              "out": _directory, "stop_on_violation": _bool}
    return {k: checks[k](f"[sweep] {k}", v) for k, v in sw.items() if k in checks}


def _plot_options(base: Scenario, plot: Mapping, swept: set) -> Dict[str, Dict[str, Any]]:
    """The [sweep.plot] tables, each key checked (known keys, paths, a result column, numbers)."""
    columns = swept | {n for n, t in _SUMMARY_FIELDS if np.dtype(t).kind in "fiub"} | {"index"}
    out = {}
    for name, table in plot.items():
        where = f"[sweep.plot.{name}]"
        if name not in _PLOT_KEYS:
            raise ValueError(f"[sweep.plot] unknown key {name!r} (known: {', '.join(_PLOT_KEYS)})")
        if not isinstance(table, Mapping):
            raise ValueError(f"{where} must be a table, got {table!r}")
        bad = sorted(map(str, set(table) - set(_PLOT_KEYS[name])))
        if bad:
            raise ValueError(f"{where} unknown key {bad[0]!r} (known: {', '.join(_PLOT_KEYS[name])})")
        opts = dict(table)
        for key in ("x", "y", "magnitude"):
            if key in opts:
                check_path(base, _string(f"{where} {key}", opts[key]))
        if "value" in opts and opts["value"] not in columns:
            raise ValueError(f"{where} value = {opts['value']!r} is not a numeric column of the results "
                             f"(known: {', '.join(sorted(columns))})")
        if "limit" in opts:
            if not _is_number(opts["limit"]) or not math.isfinite(opts["limit"]):
                raise ValueError(f"{where} limit must be a finite number, got {opts['limit']!r}")
            opts["limit"] = float(opts["limit"])
        if "bins" in opts:
            opts["bins"] = _integer(f"{where} bins", opts["bins"], 1, 10**6)
        if "file" in opts:
            _string(f"{where} file", opts["file"])
        out[name] = opts
    return out


def run_config(data: Mapping, where: str = "config", out: Optional[str] = None, threads: Optional[int] = None,
               executor=None, progress: bool = True, chunk_size: Optional[int] = None,
               overwrite: bool = False) -> Dict[str, Any]:
    """Run a parsed sweep TOML; writes results and plots under `out`; returns a short report.
    The output directory and the plots' configuration are checked before anything runs."""
    from .outputs import writable_dir

    base, kw = from_config(data, where)
    plot = kw.pop("plot")
    if out is not None:
        kw["out"] = out
    kw.setdefault("out", "sweep")
    if threads is not None:
        kw["threads"] = threads
    if chunk_size is not None:
        kw["chunk_size"] = chunk_size
    writable_dir("out" if out is not None else f"{where}: [sweep] out", kw["out"])
    _check_plots(base, kw, plot, where)
    res = sweep(base, executor=executor, progress=progress, as_frame=False, overwrite=overwrite, **kw)
    report = {"runs": int(len(res)), "tolerant": int(res["tolerant"].sum()), "out": kw["out"],
              "files": [os.path.join(kw["out"], f) for f in ("results.npz", "results.csv")]}
    for name, function in (("map", plot_tolerance_map), ("histogram", plot_tolerated_histogram)):
        if name in plot:
            p = dict(plot[name])
            f = os.path.join(kw["out"], p.pop("file", _PLOT_FILES[name]))
            function(res, path=f, **p)
            report["files"].append(f)
    return report
