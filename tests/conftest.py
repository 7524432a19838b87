"""Shared fixtures: drop factories and thread pinning (as HOOMD's conftest factories)."""

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import vdwdrop

# Random-input tests (tests/test_random_input.py): 60 examples each in `make test`, 2000 in `make fuzz`.
settings.register_profile("default", max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("fuzz", max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("default")


@pytest.fixture(autouse=True)
def restore_threads():
    before = vdwdrop.get_num_threads()
    yield
    vdwdrop.set_num_threads(before)


@pytest.fixture
def drop_factory():
    """drop_factory(nx, ny=None, jitter=0, seed=0, **kw) -> lattice Drop, optionally jittered."""

    def make(nx, ny=None, jitter=0.0, seed=0, **kw):
        d = vdwdrop.Drop.lattice(nx, ny or nx, **kw)
        if jitter:
            rng = np.random.default_rng(seed)
            d.positions += rng.uniform(-jitter, jitter, size=d.positions.shape)
        return d

    return make


@pytest.fixture
def two_particle_drop():
    """two_particle_drop(r) -> two particles on the x axis a distance r apart, at rest, density 1."""

    def make(r):
        x = np.array([[-0.5 * r, 0.0], [0.5 * r, 0.0]])
        return vdwdrop.Drop(x, temperature=0.2, density=1.0)

    return make
