"""Drop construction, validation and zero-copy views."""

import copy

import numpy as np
import pytest

import vdwdrop


def test_lattice_is_centred_and_at_rest():
    d = vdwdrop.Drop.lattice(4, 3, spacing=0.75, temperature=0.3, mass=2.0)
    assert len(d) == 12
    np.testing.assert_allclose(d.positions.mean(axis=0), 0.0, atol=1e-15)
    assert np.all(d.velocities == 0) and np.all(d.temperature == 0.3) and np.all(d.mass == 2.0)
    assert np.all(np.isnan(d.density))  # not set until an Integrator sums it
    xs = np.unique(d.positions[:, 0])
    np.testing.assert_allclose(np.diff(xs), 0.75)


def test_views_are_zero_copy_and_writable():
    d = vdwdrop.Drop.lattice(3, 3)
    for name in ("positions", "velocities", "density", "temperature", "mass"):
        a = getattr(d, name)
        assert a.flags.owndata is False and a.flags.writeable
    d.positions[0, 0] = 42.0
    d.temperature[1] = 0.5
    assert d.positions[0, 0] == 42.0 and d.temperature[1] == 0.5
    assert d.positions.shape == (9, 2) and d.mass.shape == (9,)
    assert not d.thermal_energy.flags.writeable
    d.velocities = np.ones((9, 2))
    assert np.all(d.velocities == 1.0)
    with pytest.raises(ValueError, match=r"velocities must have shape \(9, 2\)"):
        d.velocities = np.ones((8, 2))


def test_constructor_from_arrays_and_copy_independence():
    x = np.array([[0.0, 0.0], [1.0, 0.0]])
    d = vdwdrop.Drop(x, velocities=[[0.1, 0], [0, 0]], temperature=[0.2, 0.3], mass=1.5, density=1.8)
    assert d.temperature[1] == 0.3 and d.density[0] == 1.8 and d.mass[1] == 1.5
    c = d.copy()
    c.positions[0, 0] = 5.0
    assert d.positions[0, 0] == 0.0
    assert copy.deepcopy(d).velocities[0, 0] == 0.1


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(positions=np.zeros((3, 3))), r"positions must have shape \(N, 2\)"),
        (dict(positions=[[0, np.nan], [1, 1]]), "positions: particle 0"),
        (dict(positions=np.zeros((2, 2)), velocities=np.zeros((3, 2))), r"velocities must have shape \(2, 2\)"),
        (dict(positions=np.zeros((2, 2)), mass=0.0), "mass"),
        (dict(positions=np.zeros((2, 2)), mass=[1.0, -1.0]), "mass: particle 1"),
        (dict(positions=np.zeros((2, 2)), temperature=-0.1), "temperature"),
        (dict(positions=np.zeros((2, 2)), density=[1.0, -2.0]), "density: particle 1"),
        (dict(positions=np.zeros((2, 2)), velocities=[[0, 0], [np.inf, 0]]), "velocities: particle 1"),
    ],
)
def test_bad_arrays_raise_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        vdwdrop.Drop(**kwargs)


def test_deform_is_pure_shear_about_centre_of_mass():
    d = vdwdrop.Drop.lattice(6, 6)
    d.positions += [3.0, -1.0]
    d.velocities[:] = 1.0
    c = d.centre_of_mass()
    d.deform(4.0)
    np.testing.assert_allclose(d.centre_of_mass(), c, atol=1e-12)
    assert np.all(d.velocities == 0)
    with pytest.raises(ValueError, match="aspect_ratio"):
        d.deform(0.0)
