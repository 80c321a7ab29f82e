"""The nominal controllers (PD+, GPI, computed torque, a Python callable) and their conversion to
the kernel's NominalControllerConfig."""

from __future__ import annotations

import types
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Mapping, Optional, Union

import numpy as np

from .. import _core
from ._checks import Discretization, NominalObserverInput, Vector, VectorLike, _checked, _default, _enum, _fill
from .observer import _OBSERVER_INPUTS, ObserverDesign, ObserverLike, _observer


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
