"""Host-to-firmware hand-off: a C header with every constant of a Scenario's controller.

``gpiftc export-firmware CONFIG.toml --out gains.h`` (or :func:`export_header`) writes one
``static const`` config struct of the C API (``gpiftc/c_api.h``). It holds the nominal model α₀, the
PD+ and FTC gains, the saturation, the detector threshold, dt, the options, the observer design and
its discrete matrices Φ, Γ_u, Γ_y (and the prefilter's), computed here by the kernel exactly as the
target would compute them. The target then builds the controller with ``*_init_discrete()``: no
matrix exponential and no double-precision arithmetic in the image.

The C API runs FTC around PD+ (eqs. 11–13, 20–21) with observers up to order
``GPIFTC_C_MAX_ORDER`` (3, the paper's); other scenarios are refused by name.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Literal, Optional, Sequence, Union

import numpy as np

from . import _core
from .config import Ftc, PdPlus, Scenario, parameter_names

if TYPE_CHECKING:
    import os

#: The C scalar type of an exported controller.
Scalar = Literal["float", "double"]

MAX_ORDER = 3  # GPIFTC_C_MAX_ORDER of gpiftc/c_api.h
STATES = MAX_ORDER + 2
_C_KEYWORDS = frozenset(
    "auto break case char const continue default do double else enum extern float for goto if inline int long "
    "register restrict return short signed sizeof static struct switch typedef union unsigned void volatile while "
    "_Bool _Complex _Imaginary _Alignas _Alignof _Atomic _Generic _Noreturn _Static_assert _Thread_local".split()
)
_PLANTS = {"pendulum": "pendulum", "planar_arm": "arm"}
_SCALARS = {"float": "f32", "double": "f64"}
_OPTIONS = {
    "integrator": {"rk4": "GPIFTC_RK4", "semi_implicit_euler": "GPIFTC_SEMI_IMPLICIT_EULER"},
    "injection": {"reference": "GPIFTC_INJECT_REFERENCE", "torque": "GPIFTC_INJECT_TORQUE"},
    "observer_input": {"ftc_output": "GPIFTC_OBSERVER_FTC_OUTPUT", "applied_torque": "GPIFTC_OBSERVER_APPLIED_TORQUE"},
    "discretization": {"zoh": "GPIFTC_ZOH", "euler": "GPIFTC_EULER"},
    "detection": {"zhat1": "GPIFTC_DETECT_ZHAT1", "fault_estimate": "GPIFTC_DETECT_FAULT_ESTIMATE"},
}
_DETECTION_SIGNAL = {"zhat1": "|zhat1|", "fault_estimate": "|f_hat| [N m]"}


def controller_type(scenario: Scenario, scalar: Scalar = "float") -> str:
    """The C API type that runs this scenario's controller, e.g. ``gpiftc_pendulum_f32``."""
    if scalar not in _SCALARS:
        raise ValueError(f"scalar must be 'float' or 'double', got {scalar!r}")
    if scenario.plant.kind not in _PLANTS:
        raise ValueError(
            f"plant: the C API runs the {' and the '.join(_PLANTS)}, not a {scenario.plant.kind} plant "
            "(a URDF robot's controller runs in C++ on the host: gpiftc/robots/urdf_model.hpp)"
        )
    return f"gpiftc_{_PLANTS[scenario.plant.kind]}_{_SCALARS[scalar]}"


def _c_number(x: float) -> str:
    if math.isinf(x):
        return "INFINITY" if x > 0 else "-INFINITY"
    return repr(float(x))  # shortest round trip: the C compiler reads back exactly this double


def _array(values: Union[Sequence[float], np.ndarray]) -> str:
    a = np.asarray(values, dtype=float)
    if a.ndim == 1:
        return "{" + ", ".join(_c_number(v) for v in a) + "}"
    return "{" + ", ".join(_array(row) for row in a) + "}"


def _per_joint(vec: Sequence[float], n: int) -> list:
    v = list(vec)
    return v * n if len(v) == 1 else v


def config_values(scenario: Scenario) -> dict:
    """The fields of the C config struct for ``scenario``, as Python values (what the header holds)."""
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a gpiftc.Scenario, got {scenario!r}")
    if not isinstance(scenario.nominal, PdPlus):
        raise ValueError(
            f"nominal: the firmware controller (C API) runs FTC around PD+; nominal.kind must be "
            f"'pd_plus', got {scenario.nominal.kind!r}"
        )
    n = scenario.plant.dof
    ftc = scenario.ftc if scenario.ftc is not None else scenario.replace(ftc=Ftc()).ftc  # filled, disabled
    assert ftc is not None and ftc.observer is not None and ftc.threshold is not None  # a Scenario fills them in
    lambdas = [list(ch) for ch in ftc.observer.lambdas]
    lambdas = lambdas * n if len(lambdas) == 1 else lambdas
    order = len(lambdas[0]) - 2
    if order > MAX_ORDER:
        raise ValueError(
            f"ftc.observer: the firmware controller (C API) takes observers up to order p = {MAX_ORDER} "
            f"(GPIFTC_C_MAX_ORDER), got p = {order}"
        )
    phi, gamma_u, gamma_y, rho = [], [], [], 0.0
    for ch in lambdas:
        m = _core.firmware_matrices(
            ch, scenario.dt, ftc.discretization, int(ftc.prefilter_order), ftc.prefilter_cutoff, ftc.prefilter_damping
        )
        phi.append(m["phi"])
        gamma_u.append(m["gamma_u"])
        gamma_y.append(m["gamma_y"])
        rho = max(rho, m["spectral_radius"])
    return {
        "model": scenario.design_model.values(),
        "kp": _per_joint(scenario.nominal.kp, n),
        "kv": _per_joint(scenario.nominal.kv, n),
        "zeta": _per_joint(ftc.zeta, n),
        "omega_n": _per_joint(ftc.omega_n, n),
        "threshold": _per_joint(ftc.threshold, n),
        "detection": ftc.detection,
        "tau_max": _per_joint(scenario.tau_max, n),
        "dt": scenario.dt,
        "integrator": scenario.nominal_model_integrator,  # the C API's integrator is its nominal model's
        "injection": ftc.injection,
        "observer_input": ftc.observer_input,
        "ftc_enabled": scenario.ftc is not None,
        "order": order,
        "lambdas": [ch + [0.0] * (STATES - len(ch)) for ch in lambdas],
        "discretization": ftc.discretization,
        "prefilter_order": int(ftc.prefilter_order),
        "prefilter_cutoff": ftc.prefilter_cutoff,
        "prefilter_damping": ftc.prefilter_damping,
        "phi": phi,
        "gamma_u": gamma_u,
        "gamma_y": gamma_y,
        "spectral_radius": rho,
        "prefilter_phi": m["prefilter_phi"],
        "prefilter_gamma": m["prefilter_gamma"],
    }


def export_header(
    scenario: Scenario, scalar: Scalar = "float", name: str = "gpiftc_config", source: Optional[str] = None
) -> str:
    """The C header text: ``static const <type>_config <name> = {...};`` for ``scenario``."""
    ctype = controller_type(scenario, scalar)
    if not (name.isascii() and name.isidentifier()) or name in _C_KEYWORDS:
        raise ValueError(f"name must be a C identifier, got {name!r}")
    v = config_values(scenario)
    names = parameter_names(scenario.plant.kind)
    guard = f"{name.upper()}_H"
    fields = [
        f".model = {_array(v['model'])},  /* nominal model alpha_0: {', '.join(names)} */",
        f".kp = {_array(v['kp'])}, .kv = {_array(v['kv'])},  /* PD+, eqs. (20)-(21) */",
        f".zeta = {_array(v['zeta'])}, .omega_n = {_array(v['omega_n'])},  /* FTC law, eq. (13) */",
        f".threshold = {_array(v['threshold'])},  /* detector on {_DETECTION_SIGNAL[v['detection']]} */",
        f".tau_max = {_array(v['tau_max'])},  /* saturation [N m] */",
        f".dt = {_c_number(v['dt'])},  /* [s] */",
        f".integrator = {_OPTIONS['integrator'][v['integrator']]},",
        f".injection = {_OPTIONS['injection'][v['injection']]},",
        f".observer_input = {_OPTIONS['observer_input'][v['observer_input']]},",
        f".detection = {_OPTIONS['detection'][v['detection']]},",
        f".ftc_enabled = {int(v['ftc_enabled'])},",
        f".order = {v['order']},  /* observer order p */",
        f".lambdas = {_array(v['lambdas'])},  /* lambda_{{p+1}} ... lambda_0 per joint, eq. (4) */",
        f".discretization = {_OPTIONS['discretization'][v['discretization']]},",
        f".prefilter_order = {v['prefilter_order']}, .prefilter_cutoff = {_c_number(v['prefilter_cutoff'])}, "
        f".prefilter_damping = {_c_number(v['prefilter_damping'])},",
        f".matrices_dt = {_c_number(v['dt'])},",
        f".phi = {_array(v['phi'])},",
        f".gamma_u = {_array(v['gamma_u'])},",
        f".gamma_y = {_array(v['gamma_y'])},",
        f".spectral_radius = {_c_number(v['spectral_radius'])},",
        f".prefilter_phi = {_array(v['prefilter_phi'])}, .prefilter_gamma = {_array(v['prefilter_gamma'])},",
    ]
    body = "\n".join("    " + f for f in fields)
    origin = f" from {source}" if source else ""
    return (
        f"/* Written by gpiftc export-firmware{origin}: every constant of the scenario's controller\n"
        f" * (FTC around PD+ on the {scenario.plant.kind}, {scalar}, dt = {scenario.dt:g} s), with the observer's\n"
        f" * discrete matrices computed on the host. Build it with\n"
        f" *   {ctype}_init_discrete(&controller, &{name});\n"
        f" * (C99; regenerate rather than edit: phi, gamma_u, gamma_y belong to lambdas and dt). */\n"
        f"#ifndef {guard}\n#define {guard}\n\n#include <math.h>\n\n#include <gpiftc/c_api.h>\n\n"
        f"static const {ctype}_config {name} = {{\n{body}\n}};\n\n#endif /* {guard} */\n"
    )


def write_header(
    scenario: Scenario,
    path: Union[str, "os.PathLike[str]"],
    scalar: Scalar = "float",
    name: str = "gpiftc_config",
    source: Optional[str] = None,
) -> Path:
    """Write :func:`export_header` to ``path`` (replaced atomically); returns the path."""
    text = export_header(scenario, scalar=scalar, name=name, source=source)
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)
    return path
