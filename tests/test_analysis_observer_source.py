"""The linear analysis reads the observer's A_L = S − L cᵀ from the kernel (_core.observer_matrices)
instead of building its own, and the loops built on it have the poles the closed forms give."""

import numpy as np
import pytest

from gpiftc import _core, analysis
from gpiftc.config import ObserverDesign
from gpiftc.sensitivity import gpi_step_disturbance_peak

PAPER = list(_core.paper_observer_coefficients(2.0, 10.0, 10.0))


@pytest.mark.parametrize("lam", [PAPER] + [list(ObserverDesign.bandwidth(15.0, p).lambdas[0]) for p in range(1, 7)])
def test_the_error_matrix_is_the_kernels_companion_of_the_gains(lam):
    A = analysis.observer_error_matrix(lam)
    for dt, disc in ((1e-3, "zoh"), (2e-4, "euler")):
        np.testing.assert_array_equal(A, _core.observer_matrices(lam, dt, disc)["error_matrix"])
    m = len(lam)
    np.testing.assert_array_equal(A[:-1, 1:], np.eye(m - 1))  # S: the integrator chain
    np.testing.assert_array_equal(A[:, 0], -np.asarray(lam))  # − L cᵀ
    np.testing.assert_allclose(np.poly(A)[1:], lam, rtol=1e-9)  # det(sI − A_L) = s^m + λ_{m−1} s^{m−1} + …


def test_gains_the_kernel_refuses_are_refused_by_name():
    with pytest.raises(ValueError, match="not Hurwitz"):
        analysis.observer_error_matrix([1.0, -2.0, 3.0])
    with pytest.raises(ValueError, match="not Hurwitz"):
        analysis.continuous_cascade_poles(50.0, 25.0, 0.0079, lambdas=[1.0, -2.0, 3.0])


@pytest.mark.parametrize("zeta, omega_n", [(10.0, 60.0), (0.7, 20.0)])
def test_the_gpi_loop_poles_are_the_controllers_and_the_observers(zeta, omega_n):
    """Separation: with ε = x − x̂ the loop is block triangular, so its poles are the roots of
    s² + 2ζωₙ s + ωₙ² and of the observer polynomial."""
    A = analysis.continuous_cascade_matrix(0.0, 0.0, 1.0, zeta, omega_n, injection="torque")
    want = np.concatenate([np.roots([1.0, 2 * zeta * omega_n, omega_n**2]), np.roots([1.0] + PAPER)])
    got = np.linalg.eigvals(A)
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(want), rtol=1e-6, atol=1e-6)
    slowest = gpi_step_disturbance_peak(zeta, omega_n)["slowest_pole"]
    assert slowest == pytest.approx(max(want.real), rel=1e-6)
