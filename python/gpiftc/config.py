"""Validated configuration objects: plant, nominal controller, FTC loop, observer gains, faults,
trajectory and scenario. Every value is checked on construction; a bad one raises ValueError that
names the field and the value. ``Scenario.from_dict`` rejects unknown keys by name.

The checks are split by what they need: the types here (the kernel's conversions would turn True
into 1.0 or 1.5 into 1), the values in the kernel (gpiftc/run_config.hpp's check_values, called
through each bound struct's ``validate``, and by the kernel itself before every run), so a value's
rule and message are stated once. What stays here needs Python's objects: the trajectories (sampled
here), the observer designs, and the checks across fields (durations, onsets, joint counts).

Defaults are the paper's (§4.3-4.4) where it gives a value, and this project's documented choice
where it does not (docs/reproduction.md lists every one).
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import math
import os
import types
import warnings
from dataclasses import dataclass, field
from typing import (
    TYPE_CHECKING,
    Any,
    Callable,
    Dict,
    Iterable,
    Iterator,
    List,
    Literal,
    Mapping,
    Optional,
    Sequence,
    Tuple,
    Union,
)

import numpy as np

from . import _core

Number = Union[float, int]
#: What a per-joint field takes (one value for every joint, or one per joint) ...
VectorLike = Union[Number, Sequence[Number], np.ndarray]
#: ... and what it holds once checked: a tuple of floats (one entry: the same on every joint).
Vector = Tuple[float, ...]
#: The string choices of the configuration fields (each checked on construction).
Integrator = Literal["rk4", "semi_implicit_euler"]
NominalIntegrator = Literal["same_as_plant", "rk4", "semi_implicit_euler"]
Discretization = Literal["zoh", "euler"]
NominalObserverInput = Literal["commanded", "applied"]
Injection = Literal["reference", "torque"]
Detection = Literal["zhat1", "fault_estimate"]
FtcObserverInput = Literal["ftc_output", "applied_torque"]
FaultShape = Literal["step", "ramp", "sinusoid"]
#: (q_d, q̇_d, q̈_d), each (steps, n).
Reference = Tuple[np.ndarray, np.ndarray, np.ndarray]


# ----------------------------------------------------------------------------- helpers
# Every field's type goes through one of these: a number is an int or a float (numpy scalars too),
# never a bool, a string or bytes; an integer is an integral number; a flag is a bool.
def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


def _number(name: str, value: Any) -> float:
    if not _is_number(value):
        raise ValueError(f"{name} must be a number, got {value!r}")
    try:
        return float(value)
    except OverflowError:  # an int beyond the float range
        raise ValueError(f"{name} must be finite, got {value!r}") from None


def _finite(name: str, value: Any) -> float:
    v = _number(name, value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def _positive(name: str, value: Any) -> float:
    v = _number(name, value)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be positive and finite, got {value!r}")
    return v


def _nonnegative(name: str, value: Any) -> float:
    v = _finite(name, value)
    if v < 0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return v


def _integer(name: str, value: Any, low: Optional[int] = None, high: Optional[int] = None) -> int:
    """An integral number (3 or 3.0; not True, 1.5, inf or nan) in [low, high]."""
    integral = _is_number(value) and (
        isinstance(value, (int, np.integer)) or (math.isfinite(value) and float(value).is_integer())
    )
    if not integral:
        raise ValueError(f"{name} must be an integer{f' >= {low}' if low is not None else ''}, got {value!r}")
    v = int(value)
    if low is not None and high is not None and high - low <= 100 and not low <= v <= high:
        raise ValueError(f"{name} must be an integer in {low}..{high}, got {value!r}")
    if low is not None and v < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    if high is not None and v > high:
        raise ValueError(f"{name} must be an integer <= {high}, got {value!r}")
    return v


def _bool(name: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be true or false, got {value!r}")
    return bool(value)


def _string(name: str, value: Any) -> str:
    if not isinstance(value, str) or not value:
        raise ValueError(f"{name} must be a non-empty string, got {value!r}")
    return value


def _vector(name: str, value: VectorLike, check: Callable[[str, Any], float] = _number) -> Tuple[float, ...]:
    """A scalar (same on every joint) or a flat list/tuple/1-D array of numbers, each entry checked."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    if not isinstance(value, (list, tuple, np.ndarray)):
        return (check(name, value),)
    if isinstance(value, np.ndarray) and value.ndim > 1:
        raise ValueError(f"{name} must be a scalar or a flat list, got an array of shape {value.shape}")
    seq = list(value)
    if not seq:
        raise ValueError(f"{name} must not be empty")
    return tuple(check(f"{name}[{i}]", v) for i, v in enumerate(seq))


def _choice(name: str, value: Any, choices: Sequence[str]) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(repr(c) for c in choices)}, got {value!r}")
    return value


def _instance(name: str, value: Any, classes: tuple, optional: bool = False) -> Any:
    """value is one of the config classes (or None when optional)."""
    if value is None and optional:
        return None
    if not isinstance(value, classes):
        names = " or ".join(c.__name__ for c in classes) + (" or None" if optional else "")
        raise ValueError(f"{name} must be {names}, got {value!r}")
    return value


def _check_dof(name: str, vec: Tuple[float, ...], n: int) -> None:
    if len(vec) not in (1, n):
        raise ValueError(f"{name} has {len(vec)} entries, the plant has {n} degrees of freedom")


#: A field's type check: (name for the message, value) -> the value as stored.
_Check = Callable[[str, Any], Any]


@functools.lru_cache(maxsize=None)
def _field_kinds(config_class: Any) -> Tuple[Tuple[str, Optional[_Check], Any], ...]:
    """(name, type check or None, enum or None) of each field of a bound configuration struct: the
    type check by the kernel field's type (a text: a non-empty string, since the kernel's empty
    name means none, which is None here); None for a nested struct (or a list of lists)."""
    default = config_class()
    out: List[Tuple[str, Optional[_Check], Any]] = []
    for name in config_class.fields:
        value = getattr(default, name)
        kind = type(value)
        if hasattr(kind, "__members__"):
            out.append((name, None, kind))
        elif kind is list and not any(isinstance(v, list) for v in value):
            out.append((name, _vector, None))
        else:
            checks: Dict[type, _Check] = {float: _number, bool: _bool, int: _integer, str: _string}
            out.append((name, checks.get(kind), None))
    return tuple(out)


def _checked(
    obj: Any,
    config_class: Any,
    where: str,
    choices: Optional[Mapping[str, Sequence[str]]] = None,
    attrs: Optional[Mapping[str, str]] = None,
    names: Optional[Mapping[str, str]] = None,
) -> None:
    """Checks the frozen dataclass `obj` against the kernel's `config_class` (a bound run_config.hpp
    struct): each of its fields that the struct has by the same name (or the name `attrs` maps the
    kernel's to) gets the kernel field's type check here and is stored normalized (a per-joint
    field as a tuple of floats); an enumerator is one of the enum's names (or of `choices`). Then
    the kernel checks the values (validate: ValueError naming `where.field`, or the name `names`
    gives it, and the value). A field whose default is None may be None: it keeps the kernel's
    default here (and is filled in later, by the Scenario)."""
    config = config_class()
    own = _dataclass_fields(type(obj))  # type: ignore[arg-type]  # a class is hashable (mypy reads its unbound __hash__)
    for name, check, enum in _field_kinds(config_class):
        attr = (attrs or {}).get(name, name)
        if attr not in own or (check is None and enum is None):
            continue
        value = getattr(obj, attr)
        if value is None and own[attr]:
            continue
        label = (names or {}).get(name) or (f"{where}.{name}" if where else name)
        if enum is not None:
            _choice(label, value, (choices or {}).get(name) or tuple(enum.__members__))
            continue
        assert check is not None  # a field with neither is skipped above
        value = check(label, value)
        object.__setattr__(obj, attr, value)
        try:
            setattr(config, name, list(value) if isinstance(value, tuple) else value)
        except ValueError as e:  # beyond the range of the field's C++ type
            raise ValueError(f"{label} {str(e).split(' ', 1)[1]}") from None
    config.validate(where, dict(names or {}))


@functools.lru_cache(maxsize=None)
def _dataclass_fields(cls: type) -> Mapping[str, bool]:
    """Each field of a dataclass: whether it may be None (its default is None)."""
    return types.MappingProxyType({f.name: f.default is None for f in dataclasses.fields(cls)})


# The Python spellings of the kernel's one ObserverInput enum, per block (GpiController: the
# commanded torque or the applied one; Ftc: eq. (13)'s H⁻¹τ_FTC or the applied torque − τ_n).
_OBSERVER_INPUTS = {
    "nominal": {"commanded": "law_output", "applied": "applied"},
    "ftc": {"ftc_output": "law_output", "applied_torque": "applied"},
}


def _default(config_class: Any, name: str, spellings: Optional[Mapping[str, str]] = None) -> Any:
    """The default of a field, from the kernel's configuration schema (gpiftc/run_config.hpp): a
    per-joint default as its one value, an enumerator as its name (or its Python spelling)."""
    value = getattr(config_class(), name)
    if hasattr(type(value), "__members__"):
        return value.name if spellings is None else {v: k for k, v in spellings.items()}[value.name]
    return value[0] if isinstance(value, list) and len(value) == 1 else value


def _fill(config: Any, source: Any, **given: Any) -> Any:
    """Copy the fields of the kernel's `config` (a bound run_config.hpp struct) from the attributes
    of the same names of `source`, or from `given`; enumerators from their names."""
    for name, _, enum in _field_kinds(type(config)):  # type: ignore[arg-type]  # as in _checked
        value = given[name] if name in given else getattr(source, name)
        setattr(config, name, enum.__members__[value] if enum is not None else value)
    return config


def _keys(data: Iterable[Any]) -> str:
    return ", ".join(sorted(map(str, data)))


def _from_dict(cls: type, data: Any, where: str) -> Any:
    """Build a dataclass from a dict, naming any unknown key."""
    if isinstance(data, cls):
        return data
    if not isinstance(data, Mapping):
        raise ValueError(f"{where} must be a table/dict, got {data!r}")
    names = {f.name for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(map(str, set(data) - names))
    if unknown:
        raise ValueError(f"{where}: unknown key {unknown[0]!r} (known: {_keys(names)})")
    return cls(**data)


# ----------------------------------------------------------------------------- plants
def _parameter_default(kind: str, name: str) -> float:
    """A model parameter's default, from the C++ model's Parameters (stated there once)."""
    kernel_kind = _core.PlantKind.__members__[kind]
    return dict(zip(_core.parameter_names(kernel_kind), _core.parameter_defaults(kernel_kind)))[name]


def parameter_names(kind: str) -> List[str]:
    """The parameter names of a plant kind ('pendulum', 'planar_arm'), in the kernel's order."""
    return _core.parameter_names(_enum(_core.PlantKind, kind))


@dataclass(frozen=True)
class PlantDefaults:
    """What a Scenario takes from its plant's class for the fields left at None: the actuator
    saturation (``tau_max``), the Definition 1 limits (``limits.torque``, ``limits.error_deg``) and
    the reference (``trajectory``). Each plant class states them once, in ``defaults()``."""

    tau_max: Tuple[float, ...]  # actuator saturation per joint [N m]
    torque_limit: Tuple[float, ...]  # Definition 1: max |τ| per joint [N m]
    error_deg: float  # Definition 1: max |q − q_d| [°]
    trajectory: Union["Sinusoid", "RestToRest", "Constant"]  # q_d(t)
    # The FTC detector: its signal under eqs. (12)–(13) read literally, 'zhat1' (§4.4, ±1) or
    # 'fault_estimate' (f̂ [N m]); under any other reading ẑ₁ has other units, and it is f̂. The
    # threshold on |f̂| per joint [N m].
    detection: Detection
    fault_threshold: Tuple[float, ...]


#: The arm and a URDF robot alarm when |f̂| exceeds this share of the joint's default torque
#: limit (its actuator's rating), or this many N m on a joint with no limit. Our choice: the
#: paper's ±1 on ẑ₁ stands for K_p H = 0.79 N m on the pendulum, 18 % of its 4.48 N m motor; 5 %
#: keeps a fault of a few percent of a robot joint's rating detectable (5 N m on the Panda's
#: 87 N m elbow: 4.35 N m).
DETECTION_SHARE = 0.05
DETECTION_FALLBACK_NM = 1.0
_ZHAT1_THRESHOLD = (_default(_core.FtcConfig, "threshold"),)  # §4.4: ±1 on ẑ₁


def _detection_threshold(torque_limit: Sequence[float]) -> Tuple[float, ...]:
    """The default threshold on |f̂| [N m] for joints with these Definition 1 torque limits."""
    return tuple(DETECTION_SHARE * t if math.isfinite(t) else DETECTION_FALLBACK_NM for t in torque_limit)


def _plant_checked(plant: Union["Pendulum", "PlanarArm"]) -> None:
    """Every parameter a number here; the kernel's model checks the values (each parameter's
    sign, H(q) positive definite, the gravity terms finite), naming `kind.parameter`."""
    for name in parameter_names(plant.kind):
        object.__setattr__(plant, name, _number(f"{plant.kind}.{name}", getattr(plant, name)))
    _core.check_plant(_plant_config(plant))


@dataclass(frozen=True)
class Pendulum:
    """The paper's geared pendulum, eq. (19). B and Fc are not given in the paper (our defaults)."""

    L: float = _parameter_default("pendulum", "L")
    M: float = _parameter_default("pendulum", "M")
    m: float = _parameter_default("pendulum", "m")
    N: float = _parameter_default("pendulum", "N")
    J: float = _parameter_default("pendulum", "J")
    g: float = _parameter_default("pendulum", "g")
    B: float = _parameter_default("pendulum", "B")
    Fc: float = _parameter_default("pendulum", "Fc")

    kind = "pendulum"
    dof = 1

    def __post_init__(self) -> None:
        _plant_checked(self)

    @classmethod
    def defaults(cls) -> PlantDefaults:
        """§4.4: the actuator saturates at 4.48 N m, which is also the Definition 1 torque limit,
        and the error margin is 2°. The reference (π/2 rad at 0.2 Hz, ``Sinusoid()``) is our
        choice where the paper is silent."""
        return PlantDefaults(
            tau_max=(4.48,),
            torque_limit=(4.48,),
            error_deg=2.0,
            trajectory=Sinusoid(),
            detection="zhat1",
            fault_threshold=(_default(_core.PdPlusConfig, "kp") * cls().inertia,),  # what ±1 on ẑ₁ stands for
        )

    @property
    def inertia(self) -> float:
        """H_n of eq. (19) [kg m²]."""
        return self.J + self.L * self.L / (self.N * self.N) * (self.M / 3 + self.m)

    @property
    def gravity_gain(self) -> float:
        """G_n of eq. (19) [N m]."""
        return (self.M / 2 + self.m) * self.g * self.L / self.N

    def values(self) -> List[float]:
        return [getattr(self, n) for n in parameter_names(self.kind)]

    def parameter_names(self) -> List[str]:
        return parameter_names(self.kind)

    def parameter(self, name: str) -> float:
        return float(getattr(self, name))

    def with_parameter(self, name: str, value: float) -> Any:
        return dataclasses.replace(self, **{name: value})

    def without_friction(self) -> "Pendulum":
        return dataclasses.replace(self, B=0.0, Fc=0.0)


@dataclass(frozen=True)
class PlanarArm:
    """2-link planar arm of Kelly & Santibáñez (their Pelican prototype); friction is our choice."""

    m1: float = _parameter_default("planar_arm", "m1")
    m2: float = _parameter_default("planar_arm", "m2")
    l1: float = _parameter_default("planar_arm", "l1")
    lc1: float = _parameter_default("planar_arm", "lc1")
    lc2: float = _parameter_default("planar_arm", "lc2")
    I1: float = _parameter_default("planar_arm", "I1")
    I2: float = _parameter_default("planar_arm", "I2")
    g: float = _parameter_default("planar_arm", "g")
    B1: float = _parameter_default("planar_arm", "B1")
    B2: float = _parameter_default("planar_arm", "B2")
    Fc1: float = _parameter_default("planar_arm", "Fc1")
    Fc2: float = _parameter_default("planar_arm", "Fc2")

    kind = "planar_arm"
    dof = 2

    @classmethod
    def defaults(cls) -> PlantDefaults:
        """The Pelican's motors deliver at most 150 N m (shoulder) and 15 N m (elbow) (Kelly &
        Santibáñez); these are the saturation and the Definition 1 torque limits. The reference is
        ±45° on both joints at 0.2 Hz: its gravity torque is at most (m1 lc1 + m2 l1) g sin 45° +
        m2 lc2 g ≈ 8.6 N m at the shoulder and 0.46 N m at the elbow. The error margin is the
        pendulum's 2°: with the same K_p = 100, PD+ turns a constant torque f into an error of
        f/K_p on any plant, so 2° means the same 3.5 N m of uncompensated torque."""
        rating = (150.0, 15.0)
        return PlantDefaults(
            tau_max=rating,
            torque_limit=rating,
            error_deg=2.0,
            trajectory=Sinusoid(amplitude=(math.pi / 4, math.pi / 4), frequency=0.2),
            detection="fault_estimate",
            fault_threshold=_detection_threshold(rating),
        )

    def __post_init__(self) -> None:
        _plant_checked(self)

    def values(self) -> List[float]:
        return [getattr(self, n) for n in parameter_names(self.kind)]

    def parameter_names(self) -> List[str]:
        return parameter_names(self.kind)

    def parameter(self, name: str) -> float:
        return float(getattr(self, name))

    def with_parameter(self, name: str, value: float) -> Any:
        return dataclasses.replace(self, **{name: value})

    def without_friction(self) -> "PlanarArm":
        return dataclasses.replace(self, B1=0.0, B2=0.0, Fc1=0.0, Fc2=0.0)


@dataclass(frozen=True)
class Urdf:
    """A robot described by a URDF file, its dynamics evaluated by Pinocchio in C++ (the robots
    extra: ``pip install 'gpiftc[robots]'``).

    ``joints`` are the actuated joints, parent before child (None: every movable joint); the others
    are locked at ``locked`` (joint name → position [rad or m]; unlisted: 0). ``parameters``
    overrides the URDF's values by name (``parameter_names()``: ``<link>.mass``,
    ``<link>.com.x`` / ``.y`` / ``.z`` [m, link frame], ``payload.mass``, ``<joint>.damping``,
    ``<joint>.friction``). A relative ``path`` is taken from the working directory here, and from
    the TOML file's directory in a TOML scenario."""

    path: str  # absolute
    joints: Optional[Tuple[str, ...]] = None
    locked: Mapping[str, float] = field(default_factory=dict)
    gravity: Vector = (0.0, 0.0, -9.81)
    parameters: Mapping[str, float] = field(default_factory=dict)

    kind = "urdf"
    if TYPE_CHECKING:  # the constructor takes each field's input form (the defaults are the fields')

        def __init__(
            self,
            path: Union[str, "os.PathLike[str]"],
            joints: Optional[Sequence[str]] = ...,
            locked: Mapping[str, float] = ...,
            gravity: Sequence[float] = ...,
            parameters: Mapping[str, float] = ...,
        ) -> None: ...

        # What __post_init__ reads from the robot (attributes, not fields).
        _info: Mapping[str, Tuple[Any, ...]] = field(init=False)
        _names: Tuple[str, ...] = field(init=False)
        _defaults: Tuple[float, ...] = field(init=False)

    def __post_init__(self) -> None:
        from .robots import load_robot, robots_module

        if not isinstance(self.path, (str, os.PathLike)) or not str(self.path):
            raise ValueError(f"urdf.path must be a file name, got {self.path!r}")
        object.__setattr__(self, "path", os.path.abspath(os.fspath(self.path)))
        if not os.path.isfile(self.path):
            raise ValueError(f"urdf.path: no such file {self.path!r}")
        if self.joints is not None:
            if isinstance(self.joints, str) or not all(isinstance(j, str) for j in self.joints):
                raise ValueError(f"urdf.joints must be a list of joint names, got {self.joints!r}")
            object.__setattr__(self, "joints", tuple(self.joints))
        if not isinstance(self.locked, Mapping) or not all(isinstance(k, str) for k in self.locked):
            raise ValueError(f"urdf.locked must map joint names to positions, got {self.locked!r}")
        locked = _FrozenMap((k, _finite(f"urdf.locked.{k}", v)) for k, v in self.locked.items())
        object.__setattr__(self, "locked", locked)
        gravity = _vector("urdf.gravity", self.gravity, _finite)
        if len(gravity) != 3:
            raise ValueError(f"urdf.gravity must have 3 entries, got {self.gravity!r}")
        object.__setattr__(self, "gravity", gravity)
        if not isinstance(self.parameters, Mapping):
            raise ValueError(f"urdf.parameters must map parameter names to values, got {self.parameters!r}")
        object.__setattr__(
            self, "parameters", _FrozenMap((k, _finite(f"urdf.parameters.{k}", v)) for k, v in self.parameters.items())
        )
        kernel = robots_module()  # ImportError naming the extra when Pinocchio is missing
        robot = load_robot(self.path, self.joints, dict(self.locked), self.gravity)  # names any bad field
        info = {
            "joint_names": tuple(robot.joint_names),
            "joint_kinds": tuple(robot.joint_kinds),
            **{k: tuple(float(x) for x in getattr(robot, k)) for k in ("lower", "upper", "effort", "velocity")},
            **{k: tuple(float(x) for x in getattr(robot, k)) for k in ("damping", "friction")},
        }
        names = list(kernel.parameter_names(self._plant_config(values=False)))
        unknown = sorted(set(self.parameters) - set(names))
        if unknown:
            raise ValueError(f"urdf.parameters: the robot has no parameter {unknown[0]!r} (it has {', '.join(names)})")
        object.__setattr__(self, "_info", info)
        object.__setattr__(self, "_names", tuple(names))
        object.__setattr__(self, "_defaults", tuple(kernel.parameter_defaults(self._plant_config(values=False))))
        kernel.check_plant(self._plant_config())  # masses, friction, H(q) positive definite

    def _plant_config(self, values: bool = True) -> "_core.PlantConfig":
        c = _core.PlantConfig()
        c.kind = _core.PlantKind.urdf
        u = c.urdf
        u.path = self.path
        u.joints = list(self.joints or ())
        u.locked_joints = list(self.locked)
        u.locked_values = [float(v) for v in self.locked.values()]
        u.gravity = list(self.gravity)
        if values:
            c.parameters = self.values()
        return c

    @property
    def dof(self) -> int:
        return len(self._info["joint_names"])

    @property
    def joint_names(self) -> Tuple[str, ...]:
        return tuple(self._info["joint_names"])

    @property
    def info(self) -> Mapping[str, Any]:
        """The actuated joints' names, kinds and URDF limits (lower, upper, effort, velocity) and
        damping and friction, as the loader read them."""
        return dict(self._info)

    def parameter_names(self) -> List[str]:
        return list(self._names)

    def parameter(self, name: str) -> float:
        if name not in self._names:
            raise ValueError(f"the robot has no parameter {name!r} (it has {', '.join(self._names)})")
        return float(self.parameters.get(name, self._defaults[self._names.index(name)]))

    def with_parameter(self, name: str, value: float) -> "Urdf":
        self.parameter(name)  # names it if unknown
        return dataclasses.replace(self, parameters={**self.parameters, name: value})

    def values(self) -> List[float]:
        return [float(self.parameters.get(n, d)) for n, d in zip(self._names, self._defaults)]

    def without_friction(self) -> "Urdf":
        zero = {n: 0.0 for n in self._names if n.endswith(".damping") or n.endswith(".friction")}
        return dataclasses.replace(self, parameters={**self.parameters, **zero})

    def defaults(self) -> PlantDefaults:
        """The URDF's effort limits are the saturation and the Definition 1 torque limits (a joint
        without one: no saturation, and no torque limit). The reference moves every joint about
        the middle of its position range (0 for a continuous joint) with an amplitude of a quarter
        of its half-range, at most 0.5 rad, at 0.2 Hz, so that it stays inside the joint limits."""
        info = self._info
        effort = tuple(float(e) if e > 0 else math.inf for e in info["effort"])
        offset, amplitude = [], []
        for lo, hi in zip(info["lower"], info["upper"]):
            if math.isfinite(lo) and math.isfinite(hi):
                offset.append(0.5 * (lo + hi))
                amplitude.append(min(0.25 * 0.5 * (hi - lo), 0.5))
            else:
                offset.append(0.0)
                amplitude.append(0.5)
        trajectory = Sinusoid(amplitude=tuple(amplitude), frequency=0.2, offset=tuple(offset))
        return PlantDefaults(
            tau_max=effort,
            torque_limit=effort,
            error_deg=2.0,
            trajectory=trajectory,
            detection="fault_estimate",
            fault_threshold=_detection_threshold(effort),
        )


class _FrozenMap(Mapping):
    """An immutable, hashable mapping (the name → value fields of a frozen configuration)."""

    def __init__(self, items: Iterable[Tuple[str, float]] = ()) -> None:
        self._d = dict(items)

    def __getitem__(self, key: str) -> float:
        return self._d[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._d)

    def __len__(self) -> int:
        return len(self._d)

    def __hash__(self) -> int:
        return hash(tuple(self._d.items()))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Mapping) and dict(self._d) == dict(other)

    def __repr__(self) -> str:
        return repr(self._d)


PLANTS = {"pendulum": Pendulum, "planar_arm": PlanarArm, "urdf": Urdf}


# ----------------------------------------------------------------------------- observer gains
@dataclass(frozen=True)
class ObserverDesign:
    """Coefficients λ_{p+1} … λ₀ of s^(p+2) + λ_{p+1} s^(p+1) + … + λ₀ (eq. 4), highest first.

    ``lambdas`` is one list (every channel) or one list per channel; None (the default) is the
    paper's design (:meth:`paper`). Build it from the paper's pattern, from desired roots
    (:meth:`from_roots`), from one bandwidth (:meth:`bandwidth`), or give it directly.
    Non-Hurwitz coefficients are rejected.
    """

    lambdas: Tuple[Tuple[float, ...], ...] = None  # type: ignore[assignment]  # None: the paper's, filled in
    if TYPE_CHECKING:  # the constructor takes each field's input form (the defaults are the fields')

        def __init__(
            self, lambdas: Union[None, Sequence[Number], Sequence[Sequence[Number]], np.ndarray] = ...
        ) -> None: ...

    def __post_init__(self) -> None:
        lam: Any = self.lambdas
        if lam is None:
            lam = tuple(tuple(ch) for ch in _core.FtcConfig().lambdas)  # the kernel's default: the paper's
        if not isinstance(lam, (list, tuple, np.ndarray)) or len(lam) == 0:
            raise ValueError(
                f"observer.lambdas must be a non-empty list of coefficients (or one list per channel), got {lam!r}"
            )
        if not any(isinstance(c, (list, tuple, np.ndarray)) for c in lam):  # a single channel given flat
            lam = (lam,)
        for i, ch in enumerate(lam):
            if not isinstance(ch, (list, tuple, np.ndarray)):
                raise ValueError(f"observer.lambdas[{i}] must be a list of coefficients, got {ch!r}")
        lam = tuple(
            tuple(_finite(f"observer.lambdas[{i}][{j}]", c) for j, c in enumerate(ch)) for i, ch in enumerate(lam)
        )
        for i, ch in enumerate(lam):
            if len(ch) < 3 or len(ch) > 8:
                raise ValueError(f"observer.lambdas[{i}] must have p+2 coefficients with 1 <= p <= 6, got {len(ch)}")
            if len(ch) != len(lam[0]):
                raise ValueError("observer.lambdas: every channel must have the same order")
            if not _core.is_hurwitz(list(ch)):
                roots = np.roots([1.0, *ch])
                worst = roots[np.argmax(roots.real)]
                raise ValueError(
                    f"observer.lambdas[{i}] = {list(ch)} is not Hurwitz: root {worst:.6g} has real part >= 0"
                )
        object.__setattr__(self, "lambdas", lam)

    @property
    def order(self) -> int:
        """p, the degree of the perturbation's time polynomial (eq. 2) plus one."""
        return len(self.lambdas[0]) - 2

    @classmethod
    def paper(cls, zeta_o: float = 2.0, omega_o: float = 10.0, p_o: float = 10.0) -> "ObserverDesign":
        """§4.3: p_o(s) = (s² + 2ζₒωₙₒ s + ωₙₒ²)² (s + pₒ), p = 3."""
        args = [
            _positive(f"observer.paper.{n}", v) for n, v in (("zeta_o", zeta_o), ("omega_o", omega_o), ("p_o", p_o))
        ]
        return cls._coefficients("observer.paper", _core.paper_observer_coefficients(*args))

    @classmethod
    def from_roots(cls, roots: Sequence[complex]) -> "ObserverDesign":
        """Any p+2 roots (real, or complex-conjugate pairs) in the open left half-plane."""
        if not isinstance(roots, (list, tuple, np.ndarray)) or not 3 <= len(roots) <= 8:
            raise ValueError(f"observer.roots must be a list of p+2 roots with 1 <= p <= 6, got {roots!r}")
        out = []
        for i, r in enumerate(roots):
            if not (_is_number(r) or isinstance(r, (complex, np.complexfloating))):
                raise ValueError(f"observer.roots[{i}] must be a number, got {r!r}")
            try:
                r = complex(r)
            except OverflowError:  # an int beyond the float range, as _number
                raise ValueError(f"observer.roots[{i}] must be finite, got {r!r}") from None
            if not (math.isfinite(r.real) and math.isfinite(r.imag)):
                raise ValueError(f"observer.roots[{i}] must be finite, got {r!r}")
            if r.real >= 0:
                raise ValueError(f"observer.roots[{i}] = {r!r} is not in the open left half-plane")
            out.append(r)
        try:
            coefficients = _core.polynomial_from_roots(out)
        except ValueError as e:
            raise ValueError(f"observer.roots = {list(roots)!r}: {e}") from None
        return cls._coefficients("observer.roots", coefficients)

    @classmethod
    def bandwidth(cls, omega_o: float, order: int = 3) -> "ObserverDesign":
        """All p+2 roots at −ωₒ (the usual ADRC 'bandwidth' tuning)."""
        omega_o = _positive("observer.bandwidth", omega_o)
        order = _integer("observer.order", order, 1, 6)
        return cls._coefficients("observer.bandwidth", _core.polynomial_from_roots([-omega_o] * (order + 2)))

    @classmethod
    def _coefficients(cls, where: str, coefficients: Sequence[float]) -> "ObserverDesign":
        """The design's λ's, refused by the name of the input when they overflow."""
        if not all(math.isfinite(c) for c in coefficients):
            raise ValueError(f"{where}: the coefficients overflow ({list(coefficients)})")
        return cls((tuple(coefficients),))

    def roots(self) -> np.ndarray:
        return np.array([np.roots([1.0, *ch]) for ch in self.lambdas])


#: What an ``observer`` field takes: a design, its coefficient list(s), or a table (``_observer``).
ObserverLike = Union[ObserverDesign, Sequence[Any], Mapping[str, Any]]
_OBSERVER_DESIGNS = ("lambdas", "roots", "paper", "bandwidth")
_OBSERVER_KEYS = tuple(sorted((*_OBSERVER_DESIGNS, "order")))  # an observer table's keys
_PAPER_KEYS = tuple(inspect.signature(ObserverDesign.paper).parameters)  # zeta_o, omega_o, p_o


def _observer(value: Any, where: str) -> ObserverDesign:
    """An ObserverDesign, a coefficient list, or a table with one of lambdas, roots, paper (a
    table of zeta_o, omega_o, p_o) or bandwidth, plus an optional order. ``order`` sets p for
    ``bandwidth``; with the other designs (or alone, meaning the paper's p = 3) it must agree
    with the design's order, else it is refused."""
    if isinstance(value, ObserverDesign):
        return value
    if isinstance(value, (list, tuple)):
        return _named(where, lambda: ObserverDesign(tuple(value)))
    if not isinstance(value, Mapping):
        raise ValueError(f"{where} must be an ObserverDesign, a coefficient list or a table, got {value!r}")
    unknown = sorted(map(str, set(value) - set(_OBSERVER_KEYS)))
    if unknown:
        raise ValueError(f"{where}: unknown key {unknown[0]!r} (known: {', '.join(_OBSERVER_KEYS)})")
    given = [k for k in _OBSERVER_DESIGNS if k in value]
    if len(given) > 1:
        raise ValueError(f"{where}: {given[0]!r} and {given[1]!r} conflict; give one")
    kind = given[0] if given else "paper"
    if kind == "bandwidth":
        return _named(where, lambda: ObserverDesign.bandwidth(value["bandwidth"], value.get("order", 3)))
    if kind == "roots":
        design = _named(where, lambda: ObserverDesign.from_roots(value["roots"]))
    elif kind == "lambdas":
        design = _named(where, lambda: ObserverDesign(value["lambdas"]))
    else:
        paper = value.get("paper", {})
        if not isinstance(paper, Mapping):
            raise ValueError(f"{where}.paper must be a table of {', '.join(_PAPER_KEYS)}, got {paper!r}")
        bad = sorted(map(str, set(paper) - set(_PAPER_KEYS)))
        if bad:
            raise ValueError(f"{where}.paper: unknown key {bad[0]!r} (known: {', '.join(_PAPER_KEYS)})")
        design = _named(where, lambda: ObserverDesign.paper(**paper))
    if "order" in value:
        order = _integer(f"{where}.order", value["order"], 1, 6)
        if order != design.order:
            raise ValueError(
                f"{where}: order = {order} disagrees with the {kind} design, whose order is "
                f"{design.order}; give the order with bandwidth, or drop it"
            )
    return design


def _named(where: str, build: Callable[[], ObserverDesign]) -> ObserverDesign:
    """build(), its ValueError said from where (ftc.observer, nominal.observer)."""
    try:
        return build()
    except ValueError as e:
        msg = str(e)
        raise ValueError(where + msg[len("observer") :] if msg.startswith("observer") else f"{where}: {msg}") from None


# ----------------------------------------------------------------------------- controllers
#: The Ftc fields a nominal controller fills when they are left at None (its ``ftc_defaults``):
#: eq. (12)–(13) read literally with the §4.3 observer (PD+, GPI), and the ADRC arrangement
#: (computed torque: torque injection, the applied torque in the observer, a 100 rad/s observer).
_PAPER_FTC: Mapping[str, Any] = types.MappingProxyType(
    {"injection": "reference", "observer_input": "ftc_output", "observer": ObserverDesign.paper()}
)
_ADRC_FTC: Mapping[str, Any] = types.MappingProxyType(
    {"injection": "torque", "observer_input": "applied_torque", "observer": ObserverDesign.bandwidth(100.0, order=3)}
)


@dataclass(frozen=True)
class PdPlus:
    """PD+ nominal controller, eqs. (20)–(21). K_p, K_v from §4.4."""

    kp: Vector = _default(_core.PdPlusConfig, "kp")
    kv: Vector = _default(_core.PdPlusConfig, "kv")
    kind = "pd_plus"
    label = "nominal"  # the name its messages give its fields by
    ftc_defaults = _PAPER_FTC  # the Ftc fields left at None around it: the paper's reading
    if TYPE_CHECKING:  # the constructor takes each field's input form (the defaults are the fields')

        def __init__(self, kp: VectorLike = ..., kv: VectorLike = ...) -> None: ...

    def __post_init__(self) -> None:
        _checked(self, _core.PdPlusConfig, self.label)


@dataclass(frozen=True)
class GpiController:
    """GPI observer-based nominal controller, eq. (3). ζ, ωₙ and the observer of §4.3."""

    zeta: Vector = _default(_core.GpiConfig, "zeta")
    omega_n: Vector = _default(_core.GpiConfig, "omega_n")
    observer: ObserverDesign = field(default_factory=ObserverDesign.paper)
    discretization: Discretization = _default(_core.GpiConfig, "discretization")
    observer_input: NominalObserverInput = _default(_core.GpiConfig, "observer_input", _OBSERVER_INPUTS["nominal"])
    kind = "gpi"
    label = "nominal"  # the name its messages give its fields by
    ftc_defaults = _PAPER_FTC  # the Ftc fields left at None around it: the paper's reading
    if TYPE_CHECKING:  # the constructor takes each field's input form (the defaults are the fields')

        def __init__(
            self,
            zeta: VectorLike = ...,
            omega_n: VectorLike = ...,
            observer: ObserverLike = ...,
            discretization: Discretization = ...,
            observer_input: NominalObserverInput = ...,
        ) -> None: ...

    def __post_init__(self) -> None:
        _checked(self, _core.GpiConfig, self.label, choices={"observer_input": tuple(_OBSERVER_INPUTS["nominal"])})
        object.__setattr__(self, "observer", _observer(self.observer, "nominal.observer"))


@dataclass(frozen=True)
class ComputedTorque:
    """Computed-torque (inverse-dynamics) nominal controller,
    τ = H(q)(q̈_d + K_v q̃̇ + K_p q̃) + C(q, q̇) q̇ + g(q), q̃ = q_d − q (gpiftc/computed_torque.hpp).
    K_p [1/s²] and K_v [1/s] act before the inertia: the defaults make q̃̈ + K_v q̃̇ + K_p q̃ = 0
    critically damped at 60 rad/s. ``compensate_friction`` adds the model's friction to τ; off by
    default, as PD+ (eq. 21): friction is part of the uncertainty the FTC loop absorbs."""

    kp: Vector = _default(_core.ComputedTorqueConfig, "kp")
    kv: Vector = _default(_core.ComputedTorqueConfig, "kv")
    compensate_friction: bool = _default(_core.ComputedTorqueConfig, "compensate_friction")
    kind = "computed_torque"
    label = "computed_torque"  # the name its messages give its fields by, as the kernel's
    # The Ftc fields left at None around it. Eq. (12) read literally does not carry over: a
    # reference shift δ becomes the torque H(q) K_p δ, so τ_FTC = H w in the reference acts K_p H
    # times (3600 H) harder than the FTC law and its observer assume, and the sampled loop is
    # unstable at 10 kHz on a robot joint (H ≈ 1 kg m²). Around computed torque the FTC adds
    # τ_FTC to the torque, its observer is told the torque that drove the error dynamics
    # (H⁻¹(τ_applied − τ_n): the inner loop's own reaction included), and it is fast enough to
    # follow a step (all five roots at −100 rad/s, p = 3; the paper's slowest root, −2.68 rad/s,
    # leaves the fault to computed torque for seconds).
    ftc_defaults = _ADRC_FTC
    if TYPE_CHECKING:  # the constructor takes each field's input form (the defaults are the fields')

        def __init__(self, kp: VectorLike = ..., kv: VectorLike = ..., compensate_friction: bool = ...) -> None: ...

    def __post_init__(self) -> None:
        _checked(self, _core.ComputedTorqueConfig, self.label)


@dataclass(frozen=True)
class PythonController:
    """Your own nominal controller, written in Python: ``output(q, dq, q_d, dq_d, ddq_d)`` returns
    the torque τ, an array of shape (n,), from the joint positions, velocities and the reference
    (each a fresh float array of shape (n,)). ``update(tau_applied)`` (optional) is told the torque
    applied after saturation, once per tick after ``output``; ``reset()`` (optional) goes back to
    time 0. Works wherever a built-in nominal controller does: :func:`gpiftc.simulate`,
    :class:`gpiftc.Controller`, batches and sweeps (a batch with one runs on one thread).

    The kernel calls it from C++ (gpiftc/callback_controller.hpp), taking the GIL for that call
    only. Each tick calls it twice: once for the nominal model's closed loop (q, q̇ are then the
    nominal model's q_n, q̇_n) and once for the plant (the measured q, q̇); so ``output`` should be a
    function of its arguments, and any state it keeps is shared by both loops. A NaN torque is
    held like a built-in controller's (step status ``diverged``). An exception, or a return value
    that is not n numbers, stops the calls: the run goes on with the last torque held, and
    :func:`gpiftc.simulate` (or :meth:`gpiftc.Controller.step`) then raises the same exception
    type, naming the tick and the time, chained from the original (a ValueError for a wrong
    return value). Its cost per tick, on top of the kernel's own work, is what
    bench/python_controller.py prints: two Python calls with five small arrays each.

    Around it the Ftc fields left at None are the ADRC arrangement (``ftc_defaults``, as around
    computed torque): the FTC adds its correction to the torque, because what a shifted reference
    does to an arbitrary controller is unknown, and its observer is told the applied torque, which
    holds for any controller. It has no linearization, so
    the sampled-stability warning is not checked for it; and it cannot come from a TOML file.
    """

    output: Callable[..., Any]
    update: Optional[Callable[[np.ndarray], Any]] = None
    reset: Optional[Callable[[], Any]] = None
    kind = "python"
    label = "nominal"  # the name its messages give its fields by
    ftc_defaults = _ADRC_FTC  # the Ftc fields left at None around it

    def __post_init__(self) -> None:
        if not callable(self.output):
            raise ValueError(f"nominal.output must be callable, got {self.output!r}")
        for name in ("update", "reset"):
            value = getattr(self, name)
            if value is not None and not callable(value):
                raise ValueError(f"nominal.{name} must be callable or None, got {value!r}")


#: The nominal controllers by kind, and their classes.
NOMINALS = {"pd_plus": PdPlus, "gpi": GpiController, "computed_torque": ComputedTorque, "python": PythonController}
Nominal = Union[PdPlus, GpiController, ComputedTorque, PythonController]


@dataclass(frozen=True)
class Ftc:
    """The outer FTC loop, eq. (13): a GPI observer-based controller on e = q − q_n.

    injection: 'reference' (eq. 12, τ_FTC added to the inner loop's reference) or 'torque'.
    observer_input: 'ftc_output' (eq. 13 read literally, H⁻¹τ_FTC) or 'applied_torque'
    (H⁻¹(τ_applied − τ_n), the input of the error dynamics).
    Left at None, ``observer``, ``injection`` and ``observer_input`` are the nominal controller's
    ``ftc_defaults``: around PD+ and GPI the paper's (§4.3 observer, eqs. 12–13 literally), around
    computed torque torque injection, the applied torque and all observer roots at −100 rad/s.

    detection: what the detector compares with ``threshold``: 'zhat1', the observer's ẑ₁ (§4.4:
    ±1 on the pendulum), or 'fault_estimate', f̂ in N m per joint (``Result.fault_estimate``).
    Left at None, both are the plant's defaults (``PlantDefaults``): the pendulum keeps the
    paper's ±1 on ẑ₁ under the paper's reading (otherwise |f̂| > K_p H = 0.79 N m, what ±1 stands
    for); the arm and URDF robots detect on |f̂| above 5 % of each joint's torque limit. A
    threshold left at None is the default of the detection's signal: 1 on ẑ₁, the plant's on f̂.
    """

    zeta: Vector = _default(_core.FtcConfig, "zeta")
    omega_n: Vector = _default(_core.FtcConfig, "omega_n")
    observer: Optional[ObserverDesign] = None  # None: the nominal controller's (ftc_defaults)
    discretization: Discretization = _default(_core.FtcConfig, "discretization")
    injection: Optional[Injection] = None  # None: the nominal controller's (ftc_defaults)
    observer_input: Optional[FtcObserverInput] = None  # None: the nominal controller's (ftc_defaults)
    detection: Optional[Detection] = None  # None: the plant's default (PlantDefaults.detection)
    threshold: Optional[Vector] = None  # None: the plant's default for that detection
    prefilter_order: int = _default(_core.FtcConfig, "prefilter_order")  # low-pass on e: 0 (none), 1 or 2
    prefilter_cutoff: float = _default(_core.FtcConfig, "prefilter_cutoff")  # ω_c [rad/s]
    prefilter_damping: float = _default(_core.FtcConfig, "prefilter_damping")  # ζ of the 2nd-order prefilter
    if TYPE_CHECKING:  # the constructor takes each field's input form (the defaults are the fields')

        def __init__(
            self,
            zeta: VectorLike = ...,
            omega_n: VectorLike = ...,
            observer: Optional[ObserverLike] = ...,
            discretization: Discretization = ...,
            injection: Optional[Injection] = ...,
            observer_input: Optional[FtcObserverInput] = ...,
            detection: Optional[Detection] = ...,
            threshold: Optional[VectorLike] = ...,
            prefilter_order: int = ...,
            prefilter_cutoff: float = ...,
            prefilter_damping: float = ...,
        ) -> None: ...

    def __post_init__(self) -> None:
        _checked(self, _core.FtcConfig, "ftc", choices={"observer_input": tuple(_OBSERVER_INPUTS["ftc"])})
        if self.observer is not None:
            object.__setattr__(self, "observer", _observer(self.observer, "ftc.observer"))

    @property
    def literal_reading(self) -> bool:
        """Eqs. (12)–(13) read literally: τ_FTC into the reference, the observer told H⁻¹τ_FTC."""
        return self.injection == "reference" and self.observer_input == "ftc_output"

    def around(self, nominal: "Nominal") -> "Ftc":
        """This loop with its fields left at None that depend on the nominal controller
        (observer, injection, observer_input) taken from ``nominal.ftc_defaults``."""
        missing = {k: v for k, v in nominal.ftc_defaults.items() if getattr(self, k) is None}
        return dataclasses.replace(self, **missing) if missing else self


# ----------------------------------------------------------------------------- faults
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


# ----------------------------------------------------------------------------- trajectories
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
        _check_peak("trajectory.amplitude", self.amplitude, w * w)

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
        _check_peak("trajectory.goal - trajectory.start", (distance,), 5.78 / self.duration / self.duration)  # peak q̈_d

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


def _check_peak(name: str, values: Tuple[float, ...], gain: float) -> None:
    """The reference's peak acceleration (gain · |value|) must be a finite number."""
    peak = max(abs(v) for v in values)
    if peak > 0 and not math.isfinite(peak * gain):
        raise ValueError(f"{name} = {values!r}: the reference's acceleration overflows")


TRAJECTORIES = {"sinusoid": Sinusoid, "rest_to_rest": RestToRest, "constant": Constant}


# ----------------------------------------------------------------------------- scenario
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


MAX_STEPS = 10**8  # the most steps one run may take (10⁴ s at dt = 1e-4 s)
_TRAJECTORY_CLASSES = (Sinusoid, RestToRest, Constant)
_PLANT_CLASSES = (Pendulum, PlanarArm, Urdf)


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


@dataclass(frozen=True)
class Scenario:
    """One closed-loop experiment. ``ftc=None`` runs the nominal loop alone.

    ``plant`` is the simulated (true) plant, ``model`` the designer's nominal model used by the
    controllers and by the nominal closed loop that gives q_n (default: the plant without friction).

    ``trajectory``, ``tau_max`` and ``limits`` (or either of its fields) left at None are the
    plant's defaults (``Pendulum.defaults()``: the paper's 4.48 N m and 2°; ``PlanarArm.defaults()``:
    the Pelican's 150 / 15 N m motors). :meth:`replace` fills them in again from the new plant.

    Defaults where the paper is silent (see docs/reproduction.md): 20 s at dt = 1e-4 s with RK4 (the
    nominal model on the plant's integrator unless ``nominal_integrator`` says otherwise),
    disturbance 0.02 sin(2π·1 t) N m, the true plant starting on the reference. A fault must start
    before the end of the run, and a run takes at most MAX_STEPS steps.
    """

    plant: Union[Pendulum, PlanarArm, Urdf] = field(default_factory=Pendulum)
    nominal: Nominal = field(default_factory=PdPlus)
    ftc: Optional[Ftc] = field(default_factory=Ftc)
    trajectory: Union[Sinusoid, RestToRest, Constant] = None  # type: ignore[assignment]  # None: the plant's
    actuator_fault: Optional[ActuatorFault] = None
    sensor_fault: Optional[SensorFault] = None
    parameter_fault: Optional[ParameterFault] = None
    disturbance: Optional[Disturbance] = field(default_factory=lambda: Disturbance(amplitude=0.02, frequency=1.0))
    model: Optional[Union[Pendulum, PlanarArm, Urdf]] = None  # the designer's model; None: plant without friction
    tau_max: Vector = None  # type: ignore[assignment]  # actuator saturation (math.inf: none); None: the plant's
    limits: Limits = None  # type: ignore[assignment]  # None (or a None field): the plant's default
    dt: float = 1e-4
    duration: float = 20.0
    integrator: Integrator = "rk4"
    # the integrator of the nominal model that gives q_n (the FTC's, eq. 11); same_as_plant: integrator
    nominal_integrator: NominalIntegrator = _default(_core.NominalConfig, "nominal_integrator")
    q0: Optional[Vector] = None  # None: q_d(0)
    dq0: Optional[Vector] = None  # None: q̇_d(0)
    noise_std: Vector = 0.0  # type: ignore[assignment]  # the input form; kept as a tuple
    seed: int = 0
    decimation: int = 10
    divergence_bound: float = 1e4
    plausibility: Plausibility = field(default_factory=Plausibility)
    if TYPE_CHECKING:  # the constructor takes each field's input form (the defaults are the fields')

        def __init__(
            self,
            plant: Union[Pendulum, PlanarArm, Urdf] = ...,
            nominal: Nominal = ...,
            ftc: Optional[Ftc] = ...,
            trajectory: Optional[Union[Sinusoid, RestToRest, Constant]] = ...,
            actuator_fault: Optional[ActuatorFault] = ...,
            sensor_fault: Optional[SensorFault] = ...,
            parameter_fault: Optional[ParameterFault] = ...,
            disturbance: Optional[Disturbance] = ...,
            model: Optional[Union[Pendulum, PlanarArm, Urdf]] = ...,
            tau_max: Optional[VectorLike] = ...,
            limits: Optional[Limits] = ...,
            dt: float = ...,
            duration: float = ...,
            integrator: Integrator = ...,
            nominal_integrator: NominalIntegrator = ...,
            q0: Optional[VectorLike] = ...,
            dq0: Optional[VectorLike] = ...,
            noise_std: VectorLike = ...,
            seed: int = ...,
            decimation: int = ...,
            divergence_bound: float = ...,
            plausibility: Plausibility = ...,
        ) -> None: ...

        # The fields that were None, by name (``replace`` keeps them None): an attribute, not a field.
        _plant_defaulted: Dict[str, Any] = field(init=False)

    def __post_init__(self) -> None:
        _instance("plant", self.plant, _PLANT_CLASSES)
        if self.model is not None and type(self.model) is not type(self.plant):
            raise ValueError(f"model must be a {type(self.plant).__name__} like plant, got {self.model!r}")
        _instance("nominal", self.nominal, tuple(NOMINALS.values()))
        _instance("ftc", self.ftc, (Ftc,), optional=True)
        _instance("plausibility", self.plausibility, (Plausibility,))
        _instance("trajectory", self.trajectory, _TRAJECTORY_CLASSES, optional=True)
        for name, cls in (
            ("actuator_fault", ActuatorFault),
            ("sensor_fault", SensorFault),
            ("parameter_fault", ParameterFault),
            ("disturbance", Disturbance),
            ("limits", Limits),
        ):
            _instance(name, getattr(self, name), (cls,), optional=True)
        self._fill_plant_defaults()
        n = self.plant.dof
        # dt, tau_max, integrator, nominal_integrator, q0, dq0; noise_std, seed; divergence_bound; decimation
        for config_class in (_core.NominalConfig, _core.FaultyPlantConfig, _core.MonitorConfig, _core.RecordConfig):
            _checked(self, config_class, "")
        object.__setattr__(self, "duration", _positive("duration", self.duration))
        if self.duration < self.dt:
            raise ValueError(f"duration ({self.duration}) must be at least one step dt ({self.dt})")
        if self.duration / self.dt > MAX_STEPS:
            raise ValueError(
                f"duration / dt = {self.duration:g} / {self.dt:g} = {self.duration / self.dt:.3g} steps; "
                f"a run takes at most {MAX_STEPS:.0e} (raise dt or shorten duration)"
            )
        for name in ("actuator_fault", "sensor_fault", "parameter_fault"):
            fault = getattr(self, name)
            if fault is not None and fault.onset >= self.duration:
                raise ValueError(
                    f"{name}.onset = {fault.onset:g} s is at or after the end of the run "
                    f"(duration = {self.duration:g} s): the fault would never act"
                )
        names = self.plant.parameter_names()
        if self.parameter_fault is not None and self.parameter_fault.name not in names:
            raise ValueError(
                f"parameter_fault.name: the {self.plant.kind} has no parameter {self.parameter_fault.name!r} "
                f"(it has {', '.join(names)})"
            )
        if self.parameter_fault is not None:  # α₀ + Δα must still be a valid plant (eq. 10)
            pf = self.parameter_fault
            try:
                pf.faulty(self.plant)
            except ValueError as e:
                raise ValueError(
                    f"parameter_fault: {pf.name} + delta = {self.plant.parameter(pf.name) + pf.delta!r} "
                    f"is not a valid plant ({e})"
                ) from None
        for label, vec in self._vectors():
            _check_dof(label, vec, n)
        if isinstance(self.plant, Urdf):
            _check_joint_limits(self.plant, self.trajectory)
        from .analysis import check_ftc_reading  # the linear analysis of a non-default reading

        check_ftc_reading(self, stacklevel=3)

    def _fill_plant_defaults(self) -> None:
        """Replace the None fields by the plant's defaults; remember which were None (for replace)."""
        d = self.plant.defaults()
        given: dict = {}
        if self.trajectory is None:
            given["trajectory"] = None
            object.__setattr__(self, "trajectory", d.trajectory)
        if self.tau_max is None:
            given["tau_max"] = None
            object.__setattr__(self, "tau_max", d.tau_max)
        limits = self.limits if self.limits is not None else Limits()
        if limits.error_deg is None or limits.torque is None:
            given["limits"] = self.limits
            object.__setattr__(
                self,
                "limits",
                Limits(
                    error_deg=limits.error_deg if limits.error_deg is not None else d.error_deg,
                    torque=limits.torque if limits.torque is not None else d.torque_limit,
                ),
            )
        ftc = self.ftc
        if ftc is not None and (ftc.detection is None or ftc.threshold is None or ftc.around(self.nominal) is not ftc):
            given["ftc"] = ftc
            filled = ftc.around(self.nominal)
            detection = filled.detection
            if detection is None:
                detection = d.detection if filled.literal_reading else "fault_estimate"
            threshold = filled.threshold
            if threshold is None:
                threshold = _ZHAT1_THRESHOLD if detection == "zhat1" else d.fault_threshold
            filled = dataclasses.replace(filled, detection=detection, threshold=threshold)
            object.__setattr__(self, "ftc", filled)
        object.__setattr__(self, "_plant_defaulted", given)

    def _vectors(self) -> Iterator[Tuple[str, Any]]:
        yield "tau_max", self.tau_max
        yield "noise_std", self.noise_std
        yield "limits.torque", self.limits.torque
        yield "plausibility.max_error", self.plausibility.max_error
        yield "plausibility.max_velocity", self.plausibility.max_velocity
        for label, obj, attrs in (
            (self.nominal.label, self.nominal, ("kp", "kv", "zeta", "omega_n")),
            ("ftc", self.ftc, ("zeta", "omega_n", "threshold")),
            ("actuator_fault", self.actuator_fault, ("magnitude",)),
            ("sensor_fault", self.sensor_fault, ("bias", "drift")),
            ("disturbance", self.disturbance, ("offset", "amplitude")),
            ("trajectory", self.trajectory, ("amplitude", "frequency", "offset", "phase", "start", "goal", "value")),
        ):
            for a in attrs:
                if obj is not None and hasattr(obj, a):
                    yield f"{label}.{a}", getattr(obj, a)
        for name in ("q0", "dq0"):
            if getattr(self, name) is not None:
                yield name, getattr(self, name)
        for label, obs in (
            ("nominal.observer", getattr(self.nominal, "observer", None)),
            ("ftc.observer", getattr(self.ftc, "observer", None)),
        ):
            if obs is not None:
                yield f"{label}.lambdas (channels)", tuple(range(len(obs.lambdas)))

    @property
    def design_model(self) -> Union[Pendulum, PlanarArm, Urdf]:
        """The model the controllers and the nominal closed loop use (α₀). By default the plant
        without its friction terms: eq. (21) compensates none, and friction is part of the
        uncertainty Δd the FTC must absorb."""
        return self.model if self.model is not None else self.plant.without_friction()

    @property
    def nominal_model(self) -> Union[Pendulum, PlanarArm, Urdf]:
        """Deprecated name of :attr:`design_model` ("nominal" is the nominal controller)."""
        warnings.warn(
            "Scenario.nominal_model is deprecated: use Scenario.design_model (Scenario.nominal is the "
            "nominal controller)",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.design_model

    @property
    def nominal_model_integrator(self) -> Integrator:
        """The integrator the nominal model (q_n) runs with: ``nominal_integrator``, or the plant's
        ``integrator`` when that is ``same_as_plant``."""
        return self.integrator if self.nominal_integrator == "same_as_plant" else self.nominal_integrator

    @property
    def steps(self) -> int:
        return int(round(self.duration / self.dt))

    def replace(self, **changes: Any) -> "Scenario":
        """A copy with `changes`; the fields that were None (the plant's defaults) stay None, so
        they follow a new plant."""
        changes = _renamed(changes, "Scenario.replace")
        return dataclasses.replace(self, **{**self._plant_defaulted, **changes})

    def time(self) -> np.ndarray:
        return np.arange(self.steps) * self.dt

    def reference(self) -> Reference:
        """(q_d, q̇_d, q̈_d), each (steps, n)."""
        q, qd, qdd = self.trajectory.sample(self.time(), self.plant.dof)
        return (
            np.ascontiguousarray(q, dtype=float),
            np.ascontiguousarray(qd, dtype=float),
            np.ascontiguousarray(qdd, dtype=float),
        )

    def initial_state(self) -> Tuple[Tuple[float, ...], Tuple[float, ...]]:
        """(q(0), q̇(0)) of the true plant, one entry per joint: q0 and dq0, or where None the
        reference's q_d(0) and q̇_d(0)."""
        n = self.plant.dof
        q_d, qd_d, _ = self.trajectory.sample(np.array([0.0]), n)
        q0 = self.q0 if self.q0 is not None else q_d[0]
        dq0 = self.dq0 if self.dq0 is not None else qd_d[0]
        return (tuple(float(v) for v in np.broadcast_to(q0, (n,))), tuple(float(v) for v in np.broadcast_to(dq0, (n,))))

    # -- dict / TOML configuration ---------------------------------------------------------------
    @classmethod
    def from_dict(cls, data: Mapping, directory: Optional[str] = None) -> "Scenario":
        """Build from nested dicts (a parsed TOML file). Unknown keys raise ValueError naming them.
        ``directory``: where a relative ``path`` of a URDF plant or model is taken from (the TOML
        file's directory; None: the working directory).

        Tables: plant (kind = pendulum|planar_arm|urdf), nominal (kind = pd_plus|gpi|computed_torque), ftc (or
        ftc = false), trajectory (kind = sinusoid|rest_to_rest|constant), actuator_fault,
        sensor_fault, parameter_fault, disturbance (each also = false: none), model, limits,
        plausibility; plus the scalar fields. A table may also be given as the config object itself.
        """
        if not isinstance(data, Mapping):
            raise ValueError(f"scenario must be a table/dict, got {data!r}")
        data = _renamed(data, "scenario")
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(map(str, set(data) - names))
        if unknown:
            raise ValueError(f"scenario: unknown key {unknown[0]!r} (known: {_keys(names)})")
        kw = dict(data)

        def kinded(key: str, registry: Mapping[str, type], default: str) -> Any:
            if kw[key] is None or isinstance(kw[key], tuple(registry.values())):  # None: the default
                return kw[key]
            if not isinstance(kw[key], Mapping):
                raise ValueError(f"{key} must be a table/dict, got {kw[key]!r}")
            table = dict(kw[key])
            kind = table.pop("kind", default)
            if registry is NOMINALS and kind == "python":
                raise ValueError(
                    f"{key}.kind = 'python' cannot come from a file: a Python nominal controller is a callable, "
                    f"give gpiftc.PythonController(output=...) in Python"
                )
            if not isinstance(kind, str) or kind not in registry:
                raise ValueError(f"{key}.kind must be one of {', '.join(registry)}, got {kind!r}")
            path = table.get("path")
            if kind == "urdf" and directory is not None and isinstance(path, str) and not os.path.isabs(path):
                table["path"] = os.path.join(directory, path)
            return _from_dict(registry[kind], table, key)

        if "plant" in kw:
            kw["plant"] = kinded("plant", PLANTS, "pendulum")
        if "model" in kw:
            kw["model"] = kinded("model", PLANTS, getattr(kw.get("plant"), "kind", "pendulum"))
        if "nominal" in kw:
            kw["nominal"] = kinded("nominal", NOMINALS, "pd_plus")
        if "trajectory" in kw:
            kw["trajectory"] = kinded("trajectory", TRAJECTORIES, "sinusoid")
        if kw.get("limits") is not None:
            kw["limits"] = _from_dict(Limits, kw["limits"], "limits")
        if "plausibility" in kw:
            kw["plausibility"] = _from_dict(Plausibility, kw["plausibility"], "plausibility")
        for key, klass in (
            ("ftc", Ftc),
            ("actuator_fault", ActuatorFault),
            ("sensor_fault", SensorFault),
            ("parameter_fault", ParameterFault),
            ("disturbance", Disturbance),
        ):
            if key in kw:
                kw[key] = None if kw[key] is False or kw[key] is None else _from_dict(klass, kw[key], key)
        return cls(**kw)

    # -- the C++ run configuration ---------------------------------------------------------------
    def to_spec(self) -> "_core.RunConfig":
        """The kernel's typed run configuration (gpiftc/run_config.hpp, bound one-to-one)."""
        c = _core.RunConfig()
        n = c.nominal
        n.model = _plant_config(self.design_model)
        n.controller = _nominal_controller_config(self.nominal)
        n.tau_max = list(self.tau_max)
        n.integrator = _enum(_core.Integrator, self.integrator)
        n.nominal_integrator = _enum(_core.NominalIntegrator, self.nominal_integrator)
        n.dt, n.steps = self.dt, self.steps
        q0, dq0 = self.initial_state()
        n.q0, n.dq0 = list(q0), list(dq0)
        c.ftc = _ftc_config(self.ftc)
        _fill(c.plausibility, self.plausibility)
        p = c.plant
        p.parameters = self.plant.values()
        for name in ("actuator_fault", "sensor_fault", "parameter_fault", "disturbance"):
            if getattr(self, name) is not None:
                _fill(getattr(p, name), getattr(self, name))
        p.noise_std = list(self.noise_std)
        p.seed = int(self.seed)
        limits = self.limits
        assert limits.error_deg is not None and limits.torque is not None  # filled in on construction
        c.monitor.error_limit_deg = limits.error_deg
        c.monitor.torque_limit = list(limits.torque)
        c.monitor.divergence_bound = self.divergence_bound
        c.record.decimation = int(self.decimation)
        return c


_RENAMED = {"qd0": "dq0"}  # old name → new name, accepted with a DeprecationWarning for one release


def _renamed(data: Mapping, where: str) -> dict:
    out = dict(data)
    for old, new in _RENAMED.items():
        if old in out:
            if new in out:
                raise ValueError(f"{where}: {old!r} is the old name of {new!r}; give one")
            warnings.warn(f"{where}: {old!r} is deprecated, use {new!r}", DeprecationWarning, stacklevel=3)
            out[new] = out.pop(old)
    return out


def _enum(kind: Any, name: str) -> Any:
    """The bound C++ enumerator called `name` (the config classes check the names first)."""
    return kind.__members__[name]


def _plant_config(plant: Union[Pendulum, PlanarArm, Urdf]) -> "_core.PlantConfig":
    if isinstance(plant, Urdf):
        return plant._plant_config()
    c = _core.PlantConfig()
    c.kind = _enum(_core.PlantKind, plant.kind)
    c.parameters = plant.values()
    return c


def _nominal_controller_config(nominal: Nominal) -> "_core.NominalControllerConfig":
    c = _core.NominalControllerConfig()
    if isinstance(nominal, PythonController):
        c.kind = _core.NominalKind.callback
        c.callback = _core.python_controller(nominal.output, nominal.update, nominal.reset)
        return c
    c.kind = _enum(_core.NominalKind, nominal.kind)
    if isinstance(nominal, (PdPlus, ComputedTorque)):
        _fill(getattr(c, nominal.kind), nominal)
    else:
        _fill(
            c.gpi,
            nominal,
            lambdas=nominal.observer.lambdas,
            observer_input=_OBSERVER_INPUTS["nominal"][nominal.observer_input],
        )
    return c


def _ftc_config(ftc: Optional[Ftc]) -> "_core.FtcConfig":
    source = ftc if ftc is not None else Ftc()
    kernel = _core.FtcConfig()  # a disabled loop's (an unfilled Ftc's) fields: the kernel's defaults
    return _fill(
        kernel,
        source,
        enabled=ftc is not None,
        lambdas=source.observer.lambdas if source.observer is not None else kernel.lambdas,
        observer_input=_OBSERVER_INPUTS["ftc"][source.observer_input]
        if source.observer_input is not None
        else kernel.observer_input.name,
        injection=source.injection if source.injection is not None else kernel.injection.name,
        detection=source.detection if source.detection is not None else kernel.detection.name,
        threshold=source.threshold if source.threshold is not None else kernel.threshold,
    )
