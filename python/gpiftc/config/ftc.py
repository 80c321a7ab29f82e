"""The outer FTC loop, eq. (13) (Ftc), and its conversion to the kernel's FtcConfig."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Optional


from .. import _core
from ._checks import (
    Detection,
    Discretization,
    FtcObserverInput,
    Injection,
    Vector,
    VectorLike,
    _checked,
    _default,
    _fill,
)
from .controllers import Nominal
from .observer import _OBSERVER_INPUTS, ObserverDesign, ObserverLike, _observer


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
