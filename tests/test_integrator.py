"""The modified SPH scheme: pair forces, conservation, consistency, determinism, validation."""

import numpy as np
import pytest

import vdwdrop


def test_two_particle_short_range_force_repulsive_and_antisymmetric(two_particle_drop):
    d = two_particle_drop(1.0)
    integ = vdwdrop.Integrator(d, alpha=0.0)  # short-range terms alone
    a, _, _ = integ.derivatives()
    assert a[0, 0] < 0 < a[1, 0]  # pushed apart
    np.testing.assert_allclose(a[0], -a[1], atol=1e-14)
    # it grows on approach with the hyperbolic kernel
    closer = vdwdrop.Integrator(two_particle_drop(0.5), alpha=0.0).derivatives()[0]
    assert abs(closer[0, 0]) > abs(a[0, 0])


def test_two_particle_cohesive_force_attractive(two_particle_drop):
    d = two_particle_drop(4.0)  # 2h = 2.7 < r < 2H = 5.4: cohesion only
    a, _, _ = vdwdrop.Integrator(d).derivatives()
    assert a[0, 0] > 0 > a[1, 0]
    np.testing.assert_allclose(a[0], -a[1], atol=1e-15)
    # it is 2 a m dW^H/dr along the pair
    k = vdwdrop.Kernel("hyperbolic", 2.7)
    assert a[1, 0] == pytest.approx(2 * 2.0 * 1.0 * k.dwdr(4.0))


def test_linear_momentum_conserved_with_every_term(drop_factory):
    d = drop_factory(30, jitter=0.05, seed=3)
    rng = np.random.default_rng(4)
    d.velocities = rng.normal(0, 0.05, size=(900, 2))
    d.velocities -= d.velocities.mean(axis=0)
    d.temperature = rng.uniform(0.15, 0.25, size=900)
    integ = vdwdrop.Integrator(d)
    p0 = integ.momentum()
    integ.run(500)
    assert np.abs(integ.momentum() - p0).max() < 1e-11


@pytest.mark.parametrize("kw", [{}, {"kgc": True}])
def test_total_energy_drift_within_ten_times_the_measured(drop_factory, kw):
    # Measured: relative drift 6.3e-7 (defaults) and 5.4e-7 (KGC) after 2000 steps (dt = 0.005,
    # every term on; scripts/energy_drift_study.py, docs/validation.md).
    d = drop_factory(30)
    integ = vdwdrop.Integrator(d, **kw)
    e0 = integ.energy()
    integ.run(2000)
    e1 = integ.energy()
    assert e1["kinetic"] > 1.0  # the block really condenses and moves
    assert e1["thermal"] > e0["thermal"] * 1.2  # and heats
    drift = abs(e1["total"] - e0["total"]) / abs(e0["total"])
    assert drift < 6e-6


def test_energy_drift_is_second_order_in_dt(drop_factory):
    drifts = []
    for dt in (0.005, 0.0025):
        d = drop_factory(20)
        integ = vdwdrop.Integrator(d, dt=dt)
        e0 = integ.energy()["total"]
        integ.run(int(round(5.0 / dt)))
        drifts.append(abs(integ.energy()["total"] - e0))
    assert drifts[0] / drifts[1] > 3.0  # ~4 for a second-order scheme


def test_kgc_velocity_gradient_exact_for_linear_field(drop_factory):
    d = drop_factory(20, jitter=0.1, seed=5)
    G = np.array([[0.3, -0.7], [1.1, 0.2]])
    d.velocities = d.positions @ G.T  # u_k = G_kl x_l
    integ = vdwdrop.Integrator(d, kgc=True)
    grad = integ.velocity_gradient()
    r = np.linalg.norm(d.positions, axis=1)
    interior = r < 4.0
    assert interior.sum() > 30
    np.testing.assert_allclose(grad[interior], np.broadcast_to(G, grad[interior].shape), atol=1e-12)
    # without the correction the same gradient is only approximate
    plain = vdwdrop.Integrator(d.copy(), kgc=False).velocity_gradient()
    assert np.abs(plain[interior] - G).max() > 1e-3


def _interior_anisotropy_change(drop, kw, inside, ratio):
    """Change of sum_i (W_xx - W_yy) over the particles ``inside`` under an area-keeping shear."""
    def anisotropy(d):
        W = np.asarray(vdwdrop.Integrator(d, **kw).pair_virial())[inside].sum(axis=0)
        return W[0, 0] - W[1, 1]
    sheared = drop.copy()
    sheared.deform(ratio)
    return anisotropy(sheared) - anisotropy(drop.copy())


@pytest.mark.parametrize("jitter", [0.0, 0.1])
def test_full_kgc_leaves_an_area_keeping_shear_without_shear_stress(drop_factory, jitter):
    # A fluid at uniform density and temperature has an isotropic stress whatever the shape its
    # particles are moved to by an area-keeping affine shear; the plain pair sums do not, which gives
    # the particle arrangement a shear rigidity (docs/validation.md, "Kernel gradient correction").
    # KGC on the short-range terms removes their part; on the cohesive force too, the rest. The
    # particles within 4 of the centre of a 40 x 40 lattice have full supports to two levels.
    d = drop_factory(40, jitter=jitter, seed=3)
    d.density = np.full(len(d), 1 / 0.75**2)
    inside = np.linalg.norm(d.positions - d.positions.mean(axis=0), axis=1) < 4.0
    plain = _interior_anisotropy_change(d, {"kgc": False}, inside, 1.1)
    short_only = _interior_anisotropy_change(d, {"kgc": True}, inside, 1.1)
    full = _interior_anisotropy_change(d, {"kgc": True, "kgc_cohesive": True}, inside, 1.1)
    assert plain > 0.5
    if jitter == 0:
        assert abs(full) < 1e-10 * plain  # exact on a lattice: each sum's first moment is corrected
        assert abs(short_only) > 0.02 * plain  # the cohesive sum's share
    else:
        assert abs(full) < 0.03 * plain


def _strain_flow_power_ratio(radius, d0=0.75, rate=0.01):
    """The scheme's viscous power on the strain u = rate (x, -y) of a round lattice patch, over the
    continuum's 4 eta rate^2 A (tau = 2 eta G, tau:grad u = 4 eta rate^2; A = N d0^2)."""
    g = (np.arange(int(2 * radius / d0) + 2) - (int(2 * radius / d0) + 1) / 2) * d0
    x = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    x = x[np.linalg.norm(x, axis=1) < radius]
    m, u = np.full(len(x), 1.0), rate * x * np.array([1.0, -1.0])

    def acc(eta):
        d = vdwdrop.Drop(x, velocities=u, temperature=0.2, mass=m, density=np.full(len(x), 1 / d0**2))
        return np.asarray(vdwdrop.Integrator(d, eta=eta, zeta=0.1 * eta).derivatives()[0])

    power = -float((m[:, None] * u * (acc(1.0) - acc(0.0))).sum())
    return power / (4 * rate**2 * len(x) * d0**2)


def test_viscous_power_on_a_strain_flow_tends_to_the_continuum_as_one_over_r():
    # The damping of a drop's l = 2 oscillation is this power over four times the flow's kinetic
    # energy (scripts/viscous_rate.py). Inside, the corrected velocity gradient of a linear field is
    # exact, so the power falls short of the continuum's only in a surface layer of fixed width w,
    # by 2 w / R: (1 - ratio) R is the same for both sizes and 2 w lies within h (1.35).
    small, large = _strain_flow_power_ratio(8.0), _strain_flow_power_ratio(12.0)
    assert 0 < 1 - large < 1 - small
    assert (1 - small) * 8.0 == pytest.approx((1 - large) * 12.0, rel=0.05)
    assert 0 < (1 - large) * 12.0 < 1.35


def test_kgc_cohesive_conserves_momentum_and_energy(drop_factory):
    # A sheared, jittered lattice collapsing under cohesion: the corrected cohesive pair force is
    # antisymmetric, and its work beside the plain gradient's goes into the thermal energy, so the
    # energy error is the time step's alone: second order, as the uncorrected scheme's.
    drifts = []
    for dt in (0.005, 0.0025):
        d = drop_factory(16, jitter=0.05, seed=2)
        d.deform(1.5)
        integ = vdwdrop.Integrator(d, dt=dt, kgc=True, kgc_cohesive=True)
        e0 = integ.energy()
        integ.run(int(round(3.0 / dt)))
        e1 = integ.energy()
        assert np.abs(integ.momentum()).max() < 1e-10
        assert e1["kinetic"] > 1.0  # the lattice moves
        drifts.append(abs(e1["total"] / e0["total"] - 1))
    assert drifts[0] < 1e-5
    assert drifts[0] / drifts[1] > 3.0


def test_kgc_cohesive_needs_the_cohesive_force_every_step(drop_factory):
    with pytest.raises(ValueError, match="cohesive_every"):
        vdwdrop.Integrator(drop_factory(4), kgc_cohesive=True, cohesive_every=2)


@pytest.mark.parametrize("kw", [{}, {"kgc": True, "density": "normalised_summation"}, {"kgc": True, "kgc_cohesive": True},
                                {"kgc": True, "kgc_form": "mean"}, {"kgc": True, "interface_relaxation": 1.0}])
def test_bitwise_identical_for_one_two_and_three_threads(drop_factory, kw):
    # Three threads split the rows and chunks at other places than one or two (on any core count).
    results = []
    for n in (1, 2, 3):
        vdwdrop.set_num_threads(n)
        d = drop_factory(16, jitter=0.02, seed=1)
        d.deform(1.5)  # moving particles: the Verlet lists are rebuilt during the run
        integ = vdwdrop.Integrator(d, **kw)
        integ.run(200)
        assert integ.list_rebuilds > 1
        results.append((d.positions.copy(), d.velocities.copy(), d.density.copy(), d.temperature.copy()))
    for other in results[1:]:
        for a, b in zip(results[0], other):
            assert np.array_equal(a, b)


def test_chunked_runs_equal_one_run(drop_factory):
    a, b = drop_factory(12), drop_factory(12)
    ia, ib = vdwdrop.Integrator(a), vdwdrop.Integrator(b)
    ia.run(60)
    for _ in range(6):
        ib.run(10)
    assert np.array_equal(a.positions, b.positions) and ib.step_count == 60
    assert ib.time == pytest.approx(0.3)


def test_predictor_corrector_and_leapfrog_converge_together(drop_factory):
    # Both schemes are second order: their difference at t = 1 shrinks ~4x when dt halves
    # (measured 2.1e-5 at dt = 0.005 and 5.2e-6 at dt = 0.0025).
    diffs = []
    for dt in (0.005, 0.0025):
        a, b = drop_factory(12), drop_factory(12)
        n = int(round(1.0 / dt))
        vdwdrop.Integrator(a, dt=dt, shepard_every=0).run(n)
        vdwdrop.Integrator(b, dt=dt, shepard_every=0, scheme="predictor_corrector").run(n)
        diffs.append(np.abs(a.positions - b.positions).max())
    assert diffs[0] < 1e-4
    assert diffs[0] / diffs[1] > 3.0


def test_thermostat_and_damping_controls(drop_factory):
    d = drop_factory(10)
    integ = vdwdrop.Integrator(d, thermostat=0.3, damping=0.5)
    integ.run(20)
    assert np.all(d.temperature == 0.3)
    integ.thermostat = None
    integ.damping = 0.0
    assert integ.thermostat is None and integ.parameters["damping"] == 0.0
    integ.run(20)
    assert not np.all(d.temperature == 0.3)


def test_refuses_density_at_or_above_one_over_beta():
    d = vdwdrop.Drop(np.array([[0.0, 0.0], [1.0, 0.0]]), density=[1.0, 2.0])
    with pytest.raises(ValueError, match="density: particle 1.*1/beta"):
        vdwdrop.Integrator(d)


def test_numerical_failure_names_step_particle_quantity_and_keeps_state():
    # Two particles driven together at high speed: density passes 1/beta.
    x = np.array([[-0.6, 0.0], [0.6, 0.0]])
    d = vdwdrop.Drop(x, velocities=[[40.0, 0], [-40.0, 0]], density=1.9, temperature=0.0)
    integ = vdwdrop.Integrator(d, alpha=0.0, eta=0.0, zeta=0.0, kappa=0.0, shepard_every=0)
    with pytest.raises(vdwdrop.NumericalError) as info:
        integ.run(100)
    err = info.value
    assert err.quantity == "density" and err.particle in (0, 1) and err.step >= 1
    assert f"step {err.step}" in str(err)
    assert integ.step_count == err.step - 1
    assert np.all(d.density < 2.0) and np.all(np.isfinite(d.positions))


GOOD = dict(dt=0.005, kernel="hyperbolic", h=1.35, H=2.7, alpha=2.0, beta=0.5, k=1.0, xi=2.0, kappa=5.0,
            eta=1.0, zeta=0.1, shepard_every=20, thermostat=None, damping=0.0, scheme="leapfrog")


@pytest.mark.parametrize(
    "key, value",
    [("dt", 0.0), ("dt", -1.0), ("dt", np.nan), ("kernel", "gauss"), ("h", 0.0), ("H", 1.0), ("H", -2.0),
     ("alpha", -1.0), ("beta", 0.0), ("k", 0.0), ("xi", -2.0), ("kappa", -1.0), ("eta", -0.1), ("zeta", -0.1),
     ("shepard_every", -1), ("thermostat", 0.0), ("thermostat", -0.2), ("damping", -1.0), ("scheme", "rk9"),
     ("heat_regulariser", 0.0), ("skin", -0.1), ("kgc_none", 0.9), ("density", "sph"), ("work", "half"), ("kgc_form", "own"),
     ("shepard_full", -1.0), ("delta", -0.1), ("delta_sound_speed", 0.0)],
)
def test_bad_parameter_raises_value_error_naming_it(key, value):
    kw = dict(GOOD, **{key: value})
    with pytest.raises(ValueError, match=key if key not in ("kernel",) else "kernel"):
        vdwdrop.Integrator(vdwdrop.Drop.lattice(3, 3), **kw)


def test_parameters_round_trip():
    integ = vdwdrop.Integrator(vdwdrop.Drop.lattice(3, 3), eta=0.1, thermostat=0.2, kgc=True, density="summation")
    p = integ.parameters
    assert p["eta"] == 0.1 and p["thermostat"] == 0.2 and p["kernel"] == "hyperbolic" and p["kgc"] is True
    assert p["density"] == "summation"


def test_integrator_and_configuration_run_one_scheme():
    # vdwdrop.Integrator(drop), `vdwdrop run` and vdwdrop-bench share Parameters' defaults.
    from vdwdrop import config

    p = vdwdrop.Integrator(vdwdrop.Drop.lattice(3, 3)).parameters
    model = config.default_config()["model"]
    shared = set(p) & set(model)
    assert {"kgc", "density", "work", "shepard_every", "delta", "interface_relaxation", "relaxation_cap", "dt", "eta", "h", "H"} <= shared
    assert {k: p[k] for k in shared} == {k: model[k] for k in shared}
    assert (p["kgc"], p["density"], p["work"], p["shepard_every"], p["interface_relaxation"], p["relaxation_cap"]) == (
        True, "continuity", "own", 0, 0.3, True)


def test_method_of_planes_equals_virial_pressure_in_a_uniform_lattice():
    # In a uniform lattice at rest every interior particle is force-free, so the force transmitted
    # across any line equals the volume-averaged virial pressure; both differ from the EOS by the
    # lattice sums (the reason the Laplace fit uses the virial, docs/validation.md).
    d0 = 0.75
    drop = vdwdrop.Drop.lattice(40, 40, spacing=d0, temperature=0.2)
    rho = 1.0 / d0**2
    drop.density[:] = rho
    integ = vdwdrop.Integrator(drop, kgc=False)
    x = drop.positions
    c = x.mean(axis=0)
    inner = np.abs(x - c).max(axis=1) < 4 * d0
    p_vir = vdwdrop.analysis.virial_pressure(x, drop.velocities, drop.mass, drop.density, integ.pair_virial(), inner)
    for offset in (0.0, 0.3 * d0, 0.5 * d0):
        for normal in ([0.0, 1.0], [1.0, 0.0]):
            n = np.array(normal)
            # a segment of whole lattice periods whose ends meet no crossing point
            t = integ.pressure_across(c + offset * n + 0.013 * n[::-1], n, 2 * d0)
            assert n @ t == pytest.approx(p_vir, rel=1e-9)
            assert abs(t @ n[::-1]) < 1e-12  # no shear traction
    p_eos = integ.pressure()[0]
    assert abs(p_vir - p_eos) > 1e-3 * abs(p_eos)
    with pytest.raises(ValueError, match="normal"):
        integ.pressure_across(c, [0.0, 0.0], 1.0)
    with pytest.raises(ValueError, match="half_length"):
        integ.pressure_across(c, [0.0, 1.0], -1.0)


def test_cohesive_density_from_the_verlet_list_equals_the_cell_list_sum(drop_factory):
    # After steps the long Verlet list covers every pair within 2H and energy() sums over it; a
    # fresh integrator (no lists yet) sums over a cell list: the same rho^H to round-off.
    d = drop_factory(16, jitter=0.05)
    integ = vdwdrop.Integrator(d)
    integ.run(30)
    fresh = vdwdrop.Integrator(d.copy())
    a, b = integ.cohesive_density(), fresh.cohesive_density()
    assert np.allclose(a, b, rtol=1e-13, atol=0)
    assert integ.energy()["cohesive"] == pytest.approx(fresh.energy()["cohesive"], rel=1e-13)
    d.positions[:] += 10.0  # a rigid shift moves every particle past skin/2: the cell-list path again
    assert np.allclose(integ.cohesive_density(), b, rtol=1e-12, atol=0)


def test_short_list_skin_does_not_change_results(drop_factory):
    # The short list's out-of-range slots add exact zeros to sums taken in slot order, so its skin
    # and its rebuilds (from the long list) leave every result bitwise as it was.
    results = []
    for short_skin in (0.0, 0.2, 0.4):
        d = drop_factory(16, jitter=0.02, seed=1)
        d.velocities = np.random.default_rng(2).normal(0, 0.1, size=d.positions.shape)
        integ = vdwdrop.Integrator(d, short_skin=short_skin)
        integ.run(300)
        results.append((d.positions.copy(), d.velocities.copy(), d.density.copy(), d.temperature.copy(),
                        integ.short_list_rebuilds, integ.list_rebuilds))
    assert results[0][4] > results[1][4] > results[2][4] == results[2][5]  # rebuilt as often as the skin asks
    for other in results[1:]:
        for a, b in zip(results[0][:4], other[:4]):
            assert np.array_equal(a, b)
    with pytest.raises(ValueError, match="short_skin"):
        vdwdrop.Integrator(drop_factory(4), short_skin=0.5)  # more than skin
    assert vdwdrop.Integrator(drop_factory(4), skin=0.1).parameters["short_skin"] == 0.1  # unset: min(0.2, skin)


def test_pair_diagnostics_of_a_restored_integrator_are_those_of_its_state(drop_factory):
    # A checkpoint restore installs the derivatives without a pair pass; the virial, velocity
    # gradients and correction matrices must still be those of the state, not of empty pair data.
    d = drop_factory(16, jitter=0.02, seed=1)
    d.deform(1.3)
    integ = vdwdrop.Integrator(d, kgc=True)
    integ.run(50)
    W, G, L = integ.pair_virial(), integ.velocity_gradient(), integ.correction_matrices()
    assert np.abs(W).max() > 0 and np.abs(G).max() > 0
    copy = vdwdrop.Drop(d.positions, velocities=d.velocities, temperature=d.temperature, mass=d.mass, density=d.density)
    restored = vdwdrop.Integrator(copy, kgc=True)
    restored.set_clock(integ.time, integ.step_count)
    restored.verlet_reference = integ.verlet_reference
    restored.set_derivatives(*integ.derivatives())
    np.testing.assert_array_equal(restored.pair_virial(), W)
    np.testing.assert_array_equal(restored.velocity_gradient(), G)
    np.testing.assert_array_equal(restored.correction_matrices(), L)
    restored.run(10)
    integ.run(10)
    assert np.array_equal(copy.positions, d.positions)  # the diagnostics left the trajectory alone
