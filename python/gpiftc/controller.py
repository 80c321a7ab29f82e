"""The step-by-step cascade controller for loops driven from Python (same C++ object the
simulator uses): give it the measurement and the reference, get the torque."""
from __future__ import annotations

import numpy as np

from . import _core
from .analysis import check_sampled_stability
from .config import Scenario


class Controller:
    """FTC(nominal) controller built from a Scenario's plant, nominal controller, FTC and tau_max.

    Tick order: nominal model output → e = q − q_n → τ_FTC → inner controller → saturation →
    observer updates (docs/discrete-equations.md). step() never raises on NaN/inf measurements:
    it holds the last torque and sets status bit 1.
    """

    STATUS = {0: "ok", 1: "non_finite_input", 2: "diverged", 4: "saturated"}

    def __init__(self, scenario: Scenario):
        if not isinstance(scenario, Scenario):
            raise ValueError(f"scenario must be a gpiftc.Scenario, got {type(scenario).__name__}")
        check_sampled_stability(scenario, stacklevel=2)
        self.scenario = scenario
        self._c = _core.StepController(scenario.to_spec())
        self.dof = self._c.dof
        self.dt = scenario.dt

    def step(self, q, qd, q_d, qd_d, qdd_d) -> dict:
        """One tick: dict with tau (apply this), tau_commanded, tau_ftc, q_nominal, zhat1, alarm, status."""
        return self._c.step(np.atleast_1d(q), np.atleast_1d(qd), np.atleast_1d(q_d), np.atleast_1d(qd_d),
                            np.atleast_1d(qdd_d))

    def torque(self, q, qd, q_d, qd_d, qdd_d) -> np.ndarray:
        """One tick, the applied torque only."""
        return self._c.step_torque(np.atleast_1d(q), np.atleast_1d(qd), np.atleast_1d(q_d), np.atleast_1d(qd_d),
                                   np.atleast_1d(qdd_d))

    def torque_scalar(self, q: float, qd: float, q_d: float, qd_d: float, qdd_d: float) -> float:
        """One tick for a 1-DOF plant with plain floats (the fastest call from Python)."""
        return self._c.step_scalar(q, qd, q_d, qd_d, qdd_d)

    def engage(self, ramp_time: float = 0.0) -> None:
        """Inject τ_FTC again, ramping its share from the current value to 1 over ramp_time s."""
        self._c.set_engaged(True, float(ramp_time))

    def disengage(self, ramp_time: float = 0.0) -> None:
        """Stop injecting τ_FTC (ramped); the observer and the detector keep monitoring."""
        self._c.set_engaged(False, float(ramp_time))

    @property
    def blend(self) -> float:
        """Share of τ_FTC currently injected, 0 … 1."""
        return self._c.blend

    def reset(self, q0, qd0) -> None:
        self._c.reset(np.atleast_1d(np.asarray(q0, float)), np.atleast_1d(np.asarray(qd0, float)))

    @property
    def time(self) -> float:
        return self._c.time
