"""The plants: the paper's pendulum, the planar arm, a URDF robot (Pinocchio), each with its
defaults (``PlantDefaults``), and their conversion to the kernel's PlantConfig."""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar, List, Mapping, Optional, Sequence, Tuple, Union

from .. import _core
from ._checks import Detection, Vector, _FrozenMap, _default, _enum, _finite, _number, _vector
from .trajectories import Constant, RestToRest, Sinusoid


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


@dataclass(frozen=True)
class _BuiltinPlant:
    """What the kernel's own models (Pendulum, PlanarArm) share: their fields are the model's
    parameters, by the kernel's names and in its order."""

    kind: ClassVar[str]

    def __post_init__(self) -> None:
        """Every parameter a number here; the kernel's model checks the values (each parameter's
        sign, H(q) positive definite, the gravity terms finite), naming `kind.parameter`."""
        for name in parameter_names(self.kind):
            object.__setattr__(self, name, _number(f"{self.kind}.{name}", getattr(self, name)))
        _core.check_plant(_plant_config(self))

    def values(self) -> List[float]:
        return [getattr(self, n) for n in parameter_names(self.kind)]

    def parameter_names(self) -> List[str]:
        return parameter_names(self.kind)

    def parameter(self, name: str) -> float:
        return float(getattr(self, name))

    def with_parameter(self, name: str, value: float) -> Any:
        return dataclasses.replace(self, **{name: value})


@dataclass(frozen=True)
class Pendulum(_BuiltinPlant):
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

    def without_friction(self) -> "Pendulum":
        return dataclasses.replace(self, B=0.0, Fc=0.0)


@dataclass(frozen=True)
class PlanarArm(_BuiltinPlant):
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
        from ..robots import load_robot, robots_module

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


PLANTS = {"pendulum": Pendulum, "planar_arm": PlanarArm, "urdf": Urdf}

_PLANT_CLASSES = (Pendulum, PlanarArm, Urdf)


def _plant_config(plant: Union[_BuiltinPlant, Urdf]) -> "_core.PlantConfig":
    if isinstance(plant, Urdf):
        return plant._plant_config()
    c = _core.PlantConfig()
    c.kind = _enum(_core.PlantKind, plant.kind)
    c.parameters = plant.values()
    return c
