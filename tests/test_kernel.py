"""Kernel moments, derivative and continuity (physics.md sections 2 and 9)."""

import numpy as np
import pytest

import vdwdrop
from vdwdrop import analysis

KERNELS = ["hyperbolic", "cubic", "wendland_c2"]
CLUSTER_STEPS = 3000  # measured: cubic clustering index 0.40, hyperbolic 0


def grid_moments(k, n=802):
    # A grid offset from the kernel's centre by (0.37 d, 0.21 d): no symmetry cancels the first
    # moment by itself (as tests/cpp/test_kernel.cc).
    L = k.support
    d = 2 * L / (n - 1)
    x, y = np.meshgrid(-L + (np.arange(n) + 0.37) * d, -L + (np.arange(n) + 0.21) * d)
    w = k.w(np.hypot(x, y)) * d * d
    return w.sum(), (x * w).sum(), (y * w).sum()


@pytest.mark.parametrize("name", KERNELS)
@pytest.mark.parametrize("h", [0.5, 1.35, 2.7])
def test_zeroth_moment_one_first_moment_zero(name, h):
    m0, mx, my = grid_moments(vdwdrop.Kernel(name, h))
    # Measured: |m0 - 1| <= 6.2e-10, |first moment| / h <= 1.1e-11 (the hyperbolic kernel's cusp).
    assert m0 == pytest.approx(1.0, abs=5e-9)
    assert abs(mx) / h < 1e-10 and abs(my) / h < 1e-10


@pytest.mark.parametrize("name", KERNELS)
def test_dwdr_is_finite_difference_of_w(name):
    k = vdwdrop.Kernel(name, 1.35)
    r = np.linspace(0.01, k.support - 0.01, 500)
    e = 1e-6
    np.testing.assert_allclose(k.dwdr(r), (k.w(r + e) - k.w(r - e)) / (2 * e), atol=1e-7)


@pytest.mark.parametrize("name", KERNELS)
def test_continuous_at_one_and_two(name):
    h = 1.35
    k = vdwdrop.Kernel(name, h)
    for R in (1.0, 2.0):
        r = R * h
        assert k.w(r - 1e-10) == pytest.approx(k.w(r + 1e-10), abs=1e-8)
        assert k.dwdr(r - 1e-10) == pytest.approx(k.dwdr(r + 1e-10), abs=1e-8)
    assert k.w(2 * h) == 0.0 and k.dwdr(2 * h) == 0.0


def test_hyperbolic_is_convex_and_cubic_is_not():
    r = np.linspace(0, 2.7 - 1e-3, 2000)
    hyp = vdwdrop.Kernel("hyperbolic", 1.35)
    assert np.all(np.diff(hyp.dwdr(r)) >= -1e-12)  # d2W/dr2 >= 0: repulsion grows on approach
    cub = vdwdrop.Kernel("cubic", 1.35)
    assert np.any(np.diff(cub.dwdr(r)) < 0)  # the bell-shaped kernel's force drops near r = 0


def test_scalar_and_array_and_properties():
    k = vdwdrop.Kernel("hyperbolic", 1.35)
    assert isinstance(k.w(0.3), float)
    assert k.w(np.zeros((3, 2))).shape == (3, 2)
    assert k.support == 2.7 and k.h == 1.35 and k.name == "hyperbolic"
    assert k.w(0.0) == pytest.approx(6 / (3 * np.pi * 1.35**2))
    assert vdwdrop.Kernel("cubic_spline", 1.0).name == "cubic"


def test_bad_kernel_arguments_raise_value_error():
    with pytest.raises(ValueError, match="unknown kernel 'gauss'.*allowed"):
        vdwdrop.Kernel("gauss", 1.0)
    with pytest.raises(ValueError, match="h must be"):
        vdwdrop.Kernel("cubic", 0.0)
    with pytest.raises(ValueError, match="h must be"):
        vdwdrop.Kernel("cubic", -2.0)


def test_cubic_kernel_clusters_in_a_dynamic_run_and_the_hyperbolic_does_not(drop_factory):
    # The paper's Fig. 2: with the cubic spline, whose gradient vanishes at r = 0, particles pair up
    # (the tensile instability) as the drop condenses; the hyperbolic kernel keeps them apart.
    clustered = {}
    for kernel in ("cubic", "hyperbolic"):
        d = drop_factory(20, jitter=0.05, seed=4)
        integ = vdwdrop.Integrator(d, kernel=kernel, thermostat=0.2, damping=0.2)
        integ.run(CLUSTER_STEPS)
        clustered[kernel] = analysis.clustering_index(d.positions)
    assert clustered["hyperbolic"] == 0.0
    assert clustered["cubic"] > 0.25
