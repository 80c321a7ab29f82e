"""Names that cannot be misread: dq (velocity) beside q_d (reference), tracking_error (q − q_d),
design_model beside the nominal controller; the old names still work for one release, with a
DeprecationWarning. The version is stated once."""

import importlib.metadata
import re
from pathlib import Path

import numpy as np
import pytest

import gpiftc
from gpiftc import Scenario

ROOT = Path(__file__).resolve().parents[1]


def test_result_names_and_their_deprecated_aliases():
    r = gpiftc.simulate(Scenario(duration=0.05, decimation=1))
    assert r.dq.shape == r.q.shape and np.array_equal(r.tracking_error, r.q - r.q_d)
    with pytest.warns(DeprecationWarning, match="Result.qd is deprecated, use Result.dq"):
        assert np.array_equal(r.qd, r.dq)
    with pytest.warns(DeprecationWarning, match="Result.error is deprecated, use Result.tracking_error"):
        assert np.array_equal(r.error, r.tracking_error)
    with pytest.raises(AttributeError, match="no attribute 'qdd'"):
        r.qdd  # noqa: B018
    assert list(r.columns())[:6] == ["t", "q", "dq", "q_d", "q_n", "tracking_error"]


def test_scenario_dq0_and_the_old_qd0():
    sc = Scenario(duration=0.1, dq0=0.2)
    assert sc.initial_state()[1] == (0.2,)
    with pytest.warns(DeprecationWarning, match="'qd0' is deprecated, use 'dq0'"):
        assert Scenario.from_dict({"duration": 0.1, "qd0": 0.2}) == sc
    with pytest.warns(DeprecationWarning, match="'qd0' is deprecated"):
        assert Scenario(duration=0.1).replace(qd0=0.2) == sc
    with pytest.raises(ValueError, match="'qd0' is the old name of 'dq0'; give one"):
        Scenario.from_dict({"qd0": 0.1, "dq0": 0.2})


def test_design_model_and_the_old_nominal_model():
    sc = Scenario()
    assert sc.design_model == sc.plant.without_friction()
    with pytest.warns(DeprecationWarning, match="use Scenario.design_model"):
        assert sc.nominal_model == sc.design_model


def test_controller_takes_dq():
    c = gpiftc.Controller(Scenario(duration=0.1))
    assert np.isfinite(c.step(q=0.0, dq=0.0, q_d=0.0, dq_d=0.0, ddq_d=0.0)["tau"]).all()
    c.reset(q0=0.0, dq0=0.0)


def test_the_version_is_stated_once():
    init = (ROOT / "python" / "gpiftc" / "__init__.py").read_text()
    assert re.search(r'^__version__ = "([0-9.]+)"', init, re.M).group(1) == gpiftc.__version__
    assert importlib.metadata.version("gpiftc") == gpiftc.__version__
    for path in ("pyproject.toml", "CMakeLists.txt"):
        assert gpiftc.__version__ not in (ROOT / path).read_text(), f"{path} restates the version"


def test_the_two_tolerance_searches_say_how_they_differ():
    from gpiftc import search, sweep

    assert "tolerance_limits" not in sweep.__all__ and "tolerance_limit_per_point" in sweep.__all__
    assert "every point" in sweep.tolerance_limit_per_point.__doc__ and search.tolerance_limit.__doc__
    base = Scenario(duration=0.3, actuator_fault=gpiftc.ActuatorFault(onset=0.1))
    with pytest.warns(DeprecationWarning, match="use gpiftc.sweep.tolerance_limit_per_point"):
        old = sweep.tolerance_limits(base, grid={"ftc.omega_n": [60.0]}, high=8.0, tol=0.5, as_frame=False)
    new = sweep.tolerance_limit_per_point(base, grid={"ftc.omega_n": [60.0]}, high=8.0, tol=0.5, as_frame=False)
    assert np.array_equal(old["tolerated"], new["tolerated"])
