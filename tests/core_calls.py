"""The kernel's typed entry points called with the configuration's plain names (test helpers)."""

import numpy as np

from gpiftc import _core


def plant_config(kind, parameters=()):
    c = _core.PlantConfig()
    c.kind = _core.PlantKind.__members__[kind]
    c.parameters = [float(v) for v in parameters]
    return c


def integrate_plant(kind, parameters, integrator, dt, q0, dq0, tau):
    """_core.integrate_plant: the bare plant under tau[k] held over step k; (q, dq), steps + 1 rows."""
    return _core.integrate_plant(
        plant_config(kind, parameters),
        _core.Integrator.__members__[integrator],
        dt,
        [float(v) for v in np.ravel(q0)],
        [float(v) for v in np.ravel(dq0)],
        np.asarray(tau, dtype=float),
    )


def parameter_names(kind):
    return _core.parameter_names(_core.PlantKind.__members__[kind])
