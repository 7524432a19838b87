"""Cell-linked neighbour search against brute force, and thread control."""

import numpy as np
import pytest

import vdwdrop


def brute(x, radius):
    x = np.asarray(x, dtype=float)
    d = x[:, None, :] - x[None, :, :]
    r2 = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]
    i, j = np.nonzero(np.triu(r2 < radius * radius, k=1))
    return np.stack([i, j], axis=1)


@pytest.mark.parametrize("radius", [0.5, 2.7, 5.4])
def test_random_points(radius):
    x = np.random.default_rng(1).uniform(-12, 12, size=(700, 2))
    np.testing.assert_array_equal(vdwdrop.neighbour_pairs(x, radius), brute(x, radius))


def test_lattice_with_pairs_exactly_at_the_radius():
    g = np.arange(12, dtype=float)
    x = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    assert vdwdrop.neighbour_pairs(x, 1.0).shape == (0, 2)  # |x_i - x_j| < radius, strictly
    got = vdwdrop.neighbour_pairs(x, np.sqrt(2.0) + 1e-9)
    np.testing.assert_array_equal(got, brute(x, np.sqrt(2.0) + 1e-9))
    assert len(got) == 2 * 12 * 11 + 2 * 11 * 11


def test_points_far_apart():
    x = np.array([[0, 0], [0.3, 0], [1e6, 1e6], [1e6 + 0.3, 1e6], [-1e6, 5.0]])
    np.testing.assert_array_equal(vdwdrop.neighbour_pairs(x, 1.0), [[0, 1], [2, 3]])


@pytest.mark.parametrize("n", [0, 1])
def test_no_pairs_for_zero_or_one_point(n):
    out = vdwdrop.neighbour_pairs(np.zeros((n, 2)), 1.0)
    assert out.shape == (0, 2) and out.dtype == np.int64


def test_nan_positions_and_bad_radius():
    x = np.zeros((3, 2))
    x[2, 1] = np.nan
    with pytest.raises(ValueError, match="particle 2"):
        vdwdrop.neighbour_pairs(x, 1.0)
    with pytest.raises(ValueError, match="radius"):
        vdwdrop.neighbour_pairs(np.zeros((3, 2)), -1.0)
    with pytest.raises(ValueError, match=r"shape \(N, 2\)"):
        vdwdrop.neighbour_pairs(np.zeros((3, 3)), 1.0)


def test_thread_control():
    vdwdrop.set_num_threads(1)
    assert vdwdrop.get_num_threads() == 1
    with vdwdrop.NumThreads(2):
        assert vdwdrop.get_num_threads() == 2
    assert vdwdrop.get_num_threads() == 1
    with pytest.raises(ValueError, match="num_threads"):
        vdwdrop.set_num_threads(0)
