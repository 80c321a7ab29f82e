"""Measurement noise comes from the specified generator of cpp/include/gpiftc/random.hpp, so a seeded
noisy run gives the same numbers on every toolchain. The oracle (tests/reference_impl.py) implements
the specification independently; tests/test_oracle.py compares noisy closed loops tick for tick."""

import math
import os
import sys

import numpy as np

import gpiftc

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference_impl as ref  # noqa: E402

# The same golden deviates as cpp/tests/test_random.cpp (seed 42), bit for bit.
GOLDEN_SEED_42 = [
    float.fromhex(h)
    for h in (
        "-0x1.73d2feb0fb377p-1",
        "-0x1.b088028693f9cp-3",
        "0x1.c5e21f7812a4ep-3",
        "0x1.0ba8bb0c5fa51p-1",
        "0x1.db514bfac5b4ep-2",
        "0x1.7b6195d5a3e23p-1",
    )
]


def test_reference_generator_matches_published_xoshiro_vectors():
    src = ref.NormalSource(0)
    assert [src.next_u64() for _ in range(4)] == [
        11091344671253066420,
        13793997310169335082,
        1900383378846508768,
        7684712102626143532,
    ]


def test_reference_generator_matches_the_golden_deviates():
    src = ref.NormalSource(42)
    assert [src.next() for _ in range(6)] == GOLDEN_SEED_42


def test_kernel_noise_equals_the_specified_deviates():
    """The first measurement of a noisy run is q + σ·n₀ with n₀ the specified source's first deviate:
    seen through the PD+ torque of tick 0 on a constant reference at q = 0."""
    sigma = 1e-3
    base = gpiftc.Scenario(ftc=None, disturbance=None, trajectory=gpiftc.Constant(0.0), duration=1e-3, decimation=1)
    clean = gpiftc.simulate(base)
    for seed in (0, 42):
        noisy = gpiftc.simulate(base.replace(noise_std=sigma, seed=seed))
        n0 = ref.NormalSource(seed).next()
        # PD+ (eq. 21) at tick 0 on the measured q = σ n₀: τ₀ = −K_p σ n₀ + G sin(σ n₀), against 0 clean.
        kp, gravity = base.nominal.kp[0], base.design_model.gravity_gain
        expected = -kp * sigma * n0 + gravity * math.sin(sigma * n0)
        np.testing.assert_allclose(noisy.tau_cmd[0] - clean.tau_cmd[0], expected, rtol=1e-12)


def test_seeded_noise_is_deterministic_and_seed_dependent():
    sc = gpiftc.Scenario(duration=1.0, noise_std=1e-4, seed=5)
    a, b = gpiftc.simulate(sc), gpiftc.simulate(sc)
    np.testing.assert_array_equal(a.tau_cmd, b.tau_cmd)
    c = gpiftc.simulate(sc.replace(seed=6))
    assert not np.array_equal(a.tau_cmd, c.tau_cmd)
