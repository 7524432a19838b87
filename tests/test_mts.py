"""Multiple time stepping of the cohesive force (cohesive_every > 1): schedule, accuracy, restarts."""

import numpy as np
import pytest

import vdwdrop
from vdwdrop import checkpoint, config
from vdwdrop.experiment import equilibrium_key


def cohesion_only(drop_factory, n=20, **kw):
    """A lattice block at T = 0 with no viscosity or conduction: the only force is the cohesive one,
    so the integrator's acceleration is the cohesive acceleration it used."""
    d = drop_factory(n, jitter=0.05, seed=2, temperature=0.0)
    d.velocities = np.random.default_rng(3).normal(0, 0.05, size=d.positions.shape)
    return d, vdwdrop.Integrator(d, eta=0.0, zeta=0.0, kappa=0.0, kgc=False, shepard_every=0, **kw)


def exact_acceleration(d):
    copy = vdwdrop.Drop(d.positions, velocities=d.velocities, temperature=d.temperature, density=d.density)
    return vdwdrop.Integrator(copy, eta=0.0, zeta=0.0, kappa=0.0, kgc=False, shepard_every=0).derivatives()[0]


@pytest.mark.parametrize("kw, name", [({"cohesive_every": 0}, "cohesive_every"),
                                      ({"cohesive_every": 2, "scheme": "predictor_corrector"}, "cohesive_every")])
def test_bad_cohesive_every_names_the_parameter(drop_factory, kw, name):
    with pytest.raises(ValueError, match=name):
        vdwdrop.Integrator(drop_factory(4), **kw)


def test_default_keeps_no_history(drop_factory):
    d = drop_factory(8)
    integ = vdwdrop.Integrator(d)
    integ.run(5)
    assert integ.parameters["cohesive_every"] == 1
    assert integ.cohesive_history[0] == -1 and integ.cohesive_history[2] == -1


def test_samples_are_exact_and_between_them_linear_extrapolation(drop_factory):
    d, integ = cohesion_only(drop_factory, cohesive_every=10)
    integ.run(20)
    last_step, last, prev_step, prev = integ.cohesive_history
    assert (last_step, prev_step) == (20, 10)
    a20 = exact_acceleration(d)
    scale = np.abs(a20).max()
    # at a sample step the cohesive force is the exact sum (to the round-off of another list layout)
    np.testing.assert_allclose(integ.derivatives()[0], a20, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(last, a20, rtol=0, atol=1e-12 * scale)
    integ.run(7)
    a_used = integ.derivatives()[0]
    np.testing.assert_allclose(a_used, last + 0.7 * (last - prev), rtol=1e-14, atol=1e-15 * scale)
    # closer to the exact force than holding the last sample: the collapsing block's force grows
    # about as t^2, for which the extrapolation's error is 0.36 of the hold's (measured 0.30)
    a27 = exact_acceleration(d)
    err_extrapolated = np.abs(a_used - a27).max()
    err_held = np.abs(last - a27).max()
    assert err_held > 1e-3 * scale  # the force really changes over 7 steps
    assert err_extrapolated < 0.5 * err_held


def test_first_evaluation_of_a_trajectory_samples_exactly(drop_factory):
    d, integ = cohesion_only(drop_factory, cohesive_every=10)
    integ.set_clock(0.035, 7)  # not a multiple of 10
    integ.run(4)  # evaluations at steps 7 (the first: a sample), 8, 9, 10 (a sample), 11
    assert integ.cohesive_history[0] == 10 and integ.cohesive_history[2] == 7
    d.positions += 0.01  # changing the drop starts a new trajectory
    a = integ.derivatives()[0]
    assert integ.cohesive_history[0] == 11 and integ.cohesive_history[2] == -1
    np.testing.assert_allclose(a, exact_acceleration(d), rtol=0, atol=1e-12)


def test_energy_drift_and_trajectory_close_to_the_exact_scheme(drop_factory):
    # Measured (30 x 30 block condensing, 2000 steps): drift -6.4e-6 at cohesive_every = 10 against
    # 9.0e-7 for the exact scheme; kinetic energies 12.5007 and 12.4947.
    runs = {}
    for k in (1, 10):
        d = drop_factory(30)
        integ = vdwdrop.Integrator(d, cohesive_every=k)
        e0 = integ.energy()["total"]
        integ.run(2000)
        e1 = integ.energy()
        runs[k] = (abs(e1["total"] - e0) / abs(e0), e1["kinetic"])
    assert runs[10][0] < 1e-4
    assert runs[10][1] == pytest.approx(runs[1][1], rel=5e-3)


def test_linear_momentum_conserved(drop_factory):
    # Each sample is a sum of antisymmetric pair forces, so any linear combination of two samples
    # (the extrapolation) still has sum_i m_i a_i = 0.
    d = drop_factory(20, jitter=0.05, seed=3)
    rng = np.random.default_rng(4)
    d.velocities = rng.normal(0, 0.05, size=(400, 2))
    d.velocities -= d.velocities.mean(axis=0)
    integ = vdwdrop.Integrator(d, cohesive_every=10)
    p0 = integ.momentum()
    integ.run(505)
    assert np.abs(integ.momentum() - p0).max() < 1e-11


def test_bitwise_identical_for_one_and_two_threads(drop_factory):
    results = []
    for n in (1, 2):
        vdwdrop.set_num_threads(n)
        d = drop_factory(16, jitter=0.02, seed=1)
        vdwdrop.Integrator(d, cohesive_every=5).run(103)
        results.append((d.positions.copy(), d.velocities.copy(), d.density.copy(), d.temperature.copy()))
    for a, b in zip(*results):
        assert np.array_equal(a, b)


def test_checkpoint_mid_block_resumes_bitwise(drop_factory, tmp_path):
    kw = {"cohesive_every": 10}
    a = drop_factory(14, jitter=0.03, seed=5)
    vdwdrop.Integrator(a, **kw).run(50)

    b = drop_factory(14, jitter=0.03, seed=5)
    ib = vdwdrop.Integrator(b, **kw)
    ib.run(27)
    path = tmp_path / "ck.h5"
    checkpoint.save_checkpoint(path, ib, b, {}, "", {})
    ck = checkpoint.load_checkpoint(path)
    assert ck["cohesive_history"][0] == 20 and ck["cohesive_history"][2] == 10
    c, ic = checkpoint.restore_integrator(ck, lambda d: vdwdrop.Integrator(d, **kw))
    ic.run(23)
    for name in ("positions", "velocities", "density", "temperature"):
        assert np.array_equal(getattr(a, name), getattr(c, name)), name
    # without the samples the continuation differs (they are state, not a cache)
    ck["cohesive_history"] = None
    e, ie = checkpoint.restore_integrator(ck, lambda d: vdwdrop.Integrator(d, **kw))
    ie.run(23)
    assert not np.array_equal(a.positions, e.positions)


def test_history_setter_checks_its_arrays(drop_factory):
    d = drop_factory(4)
    integ = vdwdrop.Integrator(d, cohesive_every=4)
    with pytest.raises(ValueError, match="cohesive history"):
        integ.cohesive_history = (4, np.zeros((16, 2)), 8, np.zeros((16, 2)))  # previous after last
    with pytest.raises(ValueError, match="last"):
        integ.cohesive_history = (4, np.zeros((3, 2)), -1, np.zeros((0, 2)))


def test_config_option_and_cache_key():
    cfg = config.load_config()
    assert cfg["model"]["cohesive_every"] == 1
    mts = config.load_config(overrides=["model.cohesive_every=10"])
    assert equilibrium_key(mts) != equilibrium_key(cfg)
    with pytest.raises(ValueError, match="cohesive_every"):
        config.load_config(overrides=["model.cohesive_every=0"])
