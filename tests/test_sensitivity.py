"""gpiftc sensitivity: each variation's control choice is a parameter of compute_tables; the
reproduce module is left as it is (no monkeypatching), also when the computation fails."""

import pytest

import gpiftc.reproduce as rep
from gpiftc import sensitivity
from gpiftc.config import GpiController, PdPlus, Scenario

ORIGINAL = rep.control_scenario


def _recorded(monkeypatch, fail: bool = False):
    """compute_tables replaced by a recorder of the builder it is given."""
    seen = []

    def fake(sc, tol, control_scenario):
        seen.append((control_scenario, rep.control_scenario is ORIGINAL))
        if fail:
            raise RuntimeError("search failed")
        return []

    monkeypatch.setattr(sensitivity, "compute_tables", fake)
    return seen


@pytest.mark.parametrize(
    "name, options",
    [
        ("GPI observer fed applied torque", {"observer_input": "applied"}),
        ("Euler observers", {"discretization": "euler"}),
    ],
)
def test_a_nominal_variation_is_a_builder_not_a_patch(monkeypatch, name, options):
    seen = _recorded(monkeypatch)
    sensitivity._tables_for(name, Scenario(), 1e-2)
    ((build, untouched),) = seen
    assert untouched and rep.control_scenario is ORIGINAL
    base = Scenario()
    for control in rep.CONTROLS:
        got, plain = build(base, control), ORIGINAL(base, control)
        if "GPI" in control:
            assert got.nominal == GpiController(**options) and got.replace(nominal=plain.nominal) == plain
        else:
            assert got == plain and isinstance(got.nominal, PdPlus)


def test_the_other_variations_use_control_scenario_itself(monkeypatch):
    seen = _recorded(monkeypatch)
    sensitivity._tables_for("B = 0", Scenario(), 1e-2)
    assert seen == [(ORIGINAL, True)]


def test_reproduce_is_unchanged_when_the_computation_raises(monkeypatch):
    _recorded(monkeypatch, fail=True)
    with pytest.raises(RuntimeError, match="search failed"):
        sensitivity._tables_for("Euler observers", Scenario(), 1e-2)
    assert rep.control_scenario is ORIGINAL


def test_compute_tables_builds_every_scenario_with_the_given_builder():
    calls = []

    def build(base, control):
        calls.append(control)
        raise LookupError(control)

    with pytest.raises(LookupError, match="Cn GPI"):
        rep.compute_tables(Scenario(), control_scenario=build)
    assert calls == [rep.CONTROLS[0]]
