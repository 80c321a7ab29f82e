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

One module per concern, each importing only those above it in this list:

- ``_checks``: the field types and their checks, the kernel-struct helpers (``_checked``,
  ``_default``, ``_fill``) and ``_from_dict``;
- ``trajectories``: Sinusoid, RestToRest, Constant and the checks of their range;
- ``plants``: Pendulum, PlanarArm, Urdf, PlantDefaults and ``_plant_config``;
- ``observer``: ObserverDesign and an ``observer`` field's table form;
- ``controllers``: PdPlus, GpiController, ComputedTorque, PythonController;
- ``ftc``: Ftc;
- ``faults``: ActuatorFault, SensorFault, ParameterFault, Disturbance;
- ``limits``: Limits, Plausibility;
- ``scenario``: Scenario, its checks across fields and its conversion to the kernel's RunConfig.

Every name is importable from here, as it was from the single module.
"""

from ._checks import (
    Detection,
    Discretization,
    FaultShape,
    FtcObserverInput,
    Injection,
    Integrator,
    NominalIntegrator,
    NominalObserverInput,
    Number,
    Vector,
    VectorLike,
)
from .trajectories import TRAJECTORIES, Constant, Reference, RestToRest, Sinusoid
from .plants import (
    DETECTION_FALLBACK_NM,
    DETECTION_SHARE,
    PLANTS,
    Pendulum,
    PlanarArm,
    PlantDefaults,
    Urdf,
    parameter_names,
)
from .observer import ObserverDesign, ObserverLike
from .controllers import NOMINALS, ComputedTorque, GpiController, Nominal, PdPlus, PythonController
from .ftc import Ftc
from .faults import ActuatorFault, Disturbance, ParameterFault, SensorFault
from .limits import Limits, Plausibility
from .scenario import MAX_STEPS, Scenario

# The private names code outside this package has imported from the single module (new code
# imports them from their own module), and _FrozenMap, the class a pickled Urdf names.
from ._checks import _FrozenMap as _FrozenMap
from ._checks import _bool as _bool
from ._checks import _default as _default
from ._checks import _fill as _fill
from ._checks import _finite as _finite
from ._checks import _integer as _integer
from ._checks import _is_number as _is_number
from ._checks import _positive as _positive
from ._checks import _string as _string
from .observer import _observer as _observer
from .plants import _plant_config as _plant_config
from .trajectories import _reference_range as _reference_range

__all__ = [
    "ActuatorFault",
    "ComputedTorque",
    "Constant",
    "DETECTION_FALLBACK_NM",
    "DETECTION_SHARE",
    "Detection",
    "Discretization",
    "Disturbance",
    "FaultShape",
    "Ftc",
    "FtcObserverInput",
    "GpiController",
    "Injection",
    "Integrator",
    "Limits",
    "MAX_STEPS",
    "NOMINALS",
    "Nominal",
    "NominalIntegrator",
    "NominalObserverInput",
    "Number",
    "ObserverDesign",
    "ObserverLike",
    "PLANTS",
    "ParameterFault",
    "PdPlus",
    "Pendulum",
    "PlanarArm",
    "PlantDefaults",
    "Plausibility",
    "PythonController",
    "Reference",
    "RestToRest",
    "Scenario",
    "SensorFault",
    "Sinusoid",
    "TRAJECTORIES",
    "Urdf",
    "Vector",
    "VectorLike",
    "parameter_names",
]
