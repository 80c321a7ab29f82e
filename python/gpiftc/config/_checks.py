"""The field types of the configuration classes and their checks: every field's type goes through
one of these (a bad value raises ValueError naming the field and the value), and the conversions
between the configuration classes and the kernel's bound structs (gpiftc/run_config.hpp)."""

from __future__ import annotations

import dataclasses
import functools
import math
import types
from typing import Any, Callable, Dict, Iterable, Iterator, List, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np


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


def _enum(kind: Any, name: str) -> Any:
    """The bound C++ enumerator called `name` (the config classes check the names first)."""
    return kind.__members__[name]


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
