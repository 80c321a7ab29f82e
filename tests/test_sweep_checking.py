"""A sweep checks its values once per distinct axis value (not per run), behind a progress bar
of its own, before anything runs."""

import numpy as np
import pytest

import gpiftc.sweep as sw
import gpiftc.sweep.definition as definition
import gpiftc.sweep.runner as runner
from gpiftc import ActuatorFault, Scenario
from gpiftc.sweep import Uniform, sweep

BASE = Scenario(duration=0.2, dt=1e-3, actuator_fault=ActuatorFault(onset=0.05))


def _count_validations(monkeypatch):
    calls = []
    validated = sw._validated
    monkeypatch.setattr(
        definition,
        "_validated",
        lambda base, point, *a, **k: calls.append(dict(point)) or validated(base, point, *a, **k),
    )
    paths = []
    check_path = sw.check_path
    monkeypatch.setattr(definition, "check_path", lambda base, path: paths.append(path) or check_path(base, path))
    return calls, paths


def test_values_are_checked_once_per_distinct_axis_value_not_per_point(monkeypatch):
    calls, paths = _count_validations(monkeypatch)
    defn = sw.SweepDefinition.build(
        BASE,
        grid={"actuator_fault.magnitude": np.linspace(0, 4, 50), "plant.B": [0.0, 0.01, 0.01, 0.02]},
        random={"plant.Fc": Uniform(0.0, 0.03)},
        samples=30,
        seed=1,
    )
    assert defn.runs == 50 * 4 * 30
    assert len(calls) == 50 + 3 + 2  # each distinct grid value, and the extremes of the drawn column
    # each check sets one value, with the other grid axes at their first value
    assert all(set(c) - {"plant.Fc"} == {"actuator_fault.magnitude", "plant.B"} for c in calls)
    assert all(c["plant.B"] == 0.0 for c in calls if c["actuator_fault.magnitude"] != 0.0)
    assert sorted(paths) == ["actuator_fault.magnitude", "plant.B", "plant.Fc"]  # each path once


def test_a_bad_value_fails_before_anything_runs_and_names_itself(monkeypatch):
    ran = []
    monkeypatch.setattr(runner, "_run_chunk", lambda *a: ran.append(1))
    with pytest.raises(ValueError, match=r"sweep: plant.B = -0.5: pendulum.B must be >= 0"):
        sweep(BASE, grid={"plant.B": [0.0, 0.01, -0.5]}, progress=False)
    assert ran == []


class _Bars:
    """A stand-in for tqdm that records what is shown, in order."""

    events = []

    def __init__(self, total=None, initial=0, desc=None, unit=None, **kw):
        self.desc = desc
        self.events.append(("open", desc, total, kw.get("delay", 0)))

    def update(self, n=1):
        self.events.append(("update", self.desc, n))

    def close(self):
        self.events.append(("close", self.desc))


def test_the_check_runs_behind_a_progress_bar_before_the_sweep_bar(monkeypatch):
    tqdm = pytest.importorskip("tqdm.auto")
    monkeypatch.setattr(tqdm, "tqdm", _Bars)
    _Bars.events = []
    checked = []
    validated = sw._validated
    monkeypatch.setattr(
        definition,
        "_validated",
        lambda base, point, *a, **k: checked.append(len(_Bars.events)) or validated(base, point, *a, **k),
    )
    sweep(BASE, grid={"actuator_fault.magnitude": np.linspace(0, 4, 7)}, progress=True)
    ev = _Bars.events
    assert ev[0][:3] == ("open", "checking values", 7) and ev[0][3] > 0  # shown only when checking is slow
    assert checked[0] == 1  # the bar exists before the first value is checked
    assert [e for e in ev if e[:2] == ("update", "checking values")] == [("update", "checking values", 1)] * 7
    assert ev.index(("close", "checking values")) < ev.index(("open", "sweep", 7, 0))
