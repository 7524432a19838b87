"""Density treatments (docs/physics.md section 4, docs/validation.md "Density treatment").

The equilibrium drop must not depend on its initial density field, its surface tension must stay
constant while it is held at rest, and a sheared drop with KGC must keep positive temperatures.
"""

import numpy as np
import pytest

import vdwdrop
from vdwdrop import analysis
from vdwdrop.experiment import interior_density_and_radius


def _held(n, report, **kw):
    """The equilibration protocol of vdwdrop.equilibrate: P R (virial interior pressure times the
    equivalent radius) at each report time."""
    d = vdwdrop.Drop.lattice(n, n, spacing=0.75, temperature=0.2)
    integ = vdwdrop.Integrator(d, thermostat=0.2, damping=1.0, **kw)
    integ.run(2000)
    integ.damping = 0.1
    out = []
    for t in report:
        integ.run(int(round((t - integ.time) / integ.dt)))
        _, R = interior_density_and_radius(d)
        inside = analysis.interior_mask(d.positions, 0.5 * R)
        p = analysis.virial_pressure(d.positions, d.velocities, d.mass, d.density, integ.pair_virial(), inside)
        out.append(p * R)
    return out


@pytest.mark.slow
def test_held_drop_surface_tension_is_steady_and_the_paper_filter_is_not():
    # 20 x 20 (R = 8.2): the normalised summation density keeps sigma = P R within 1 % between
    # t = 60 and 120; the paper-style Shepard filter on every particle inflates the surface and
    # lowers it by more than 5 % over the same interval (docs/validation.md measures both at N = 900).
    steady = _held(20, (60, 120), density="normalised_summation", kgc=False)
    assert abs(steady[1] / steady[0] - 1) < 0.01
    assert 3.0 < steady[1] < 4.0
    filtered = _held(20, (60, 120), density="continuity", shepard_every=20, kgc=False, interface_relaxation=0.0)
    assert filtered[1] / filtered[0] - 1 < -0.05


@pytest.mark.parametrize("density", ["summation", "normalised_summation"])
def test_summed_density_forgets_the_initial_field(density):
    # The lattice started from its (unset) summation density and from the uniform m / d0^2 gives the
    # same trajectory bit for bit: the density is a function of the positions.
    a = vdwdrop.Drop.lattice(14, 14, spacing=0.75, temperature=0.2)
    b = a.copy()
    b.density[:] = 1 / 0.75**2
    for d in (a, b):
        vdwdrop.Integrator(d, thermostat=0.2, damping=1.0, density=density).run(300)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.density, b.density)
    # the continuity density does remember it
    c = vdwdrop.Drop.lattice(14, 14, spacing=0.75, temperature=0.2)
    e = c.copy()
    e.density[:] = 1 / 0.75**2
    for d in (c, e):
        vdwdrop.Integrator(d, thermostat=0.2, damping=1.0, density="continuity", interface_relaxation=0.0).run(300)
    assert np.abs(c.density - e.density).max() > 1e-3


def test_normalised_summation_lifts_the_surface_deficit_in_part():
    # On the lattice the plain sum nearly halves at a corner (truncated support: 0.93 of 1.82); the
    # normalised sum lifts it (1.14), as its volume sum there is below 1, and leaves the bulk alone.
    d = vdwdrop.Drop.lattice(16, 16, spacing=0.75, temperature=0.2)
    plain, norm = d.copy(), d.copy()
    vdwdrop.Integrator(plain, density="summation")
    vdwdrop.Integrator(norm, density="normalised_summation")
    corner = np.argmax(np.linalg.norm(d.positions - d.positions.mean(axis=0), axis=1))
    centre = np.argmin(np.linalg.norm(d.positions - d.positions.mean(axis=0), axis=1))
    assert plain.density[corner] < 0.6 * plain.density[centre]
    assert norm.density[corner] > 1.2 * plain.density[corner]
    assert norm.density[centre] == pytest.approx(plain.density[centre], rel=1e-3)


@pytest.mark.slow
def test_kgc_on_a_sheared_small_drop_keeps_positive_temperatures_and_energy():
    # A 20 x 20 equilibrium drop (the default two-phase scheme) sheared to lambda = 4, KGC on, free
    # for t = 20: no negative temperature, energy conserved (the core temperature at t = 150 of a
    # 30 x 30 drop is in docs/validation.md).
    d = vdwdrop.Drop.lattice(20, 20, spacing=0.75, temperature=0.2)
    integ = vdwdrop.Integrator(d, thermostat=0.2, damping=1.0, density="normalised_summation")
    integ.run(2000)
    integ.damping = 0.1
    integ.run(8000)
    d.velocities[:] = 0
    d.deform(4.0)
    free = vdwdrop.Integrator(d, kgc=True)
    e0 = free.energy()["total"]
    free.run(4000)
    assert d.temperature.min() > 0.15
    assert abs(free.energy()["total"] / e0 - 1) < 1e-5


def _continuity_offset_change(dt, **kw):
    """Largest change of rho_i - sum_j m_j W_ij over t = 2 of a jittered 16 x 16 lattice sheared to
    lambda0 = 1.5 and collapsing freely with the continuity density."""
    d = vdwdrop.Drop.lattice(16, 16)
    rng = np.random.default_rng(3)
    d.positions = d.positions + rng.uniform(-0.05, 0.05, size=(256, 2))
    vdwdrop.Integrator(d, dt=dt, **kw)  # fills the unset density (normalised sum)
    d.deform(1.5)
    kernel = vdwdrop.Kernel("hyperbolic", 1.35)

    def offset():
        x = np.asarray(d.positions)
        r = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(-1))
        return np.asarray(d.density) - kernel.w(r.ravel()).reshape(r.shape) @ np.asarray(d.mass)

    before = offset()
    integ = vdwdrop.Integrator(d, dt=dt, **kw)
    integ.run(int(round(2.0 / dt)))
    assert integ.energy()["kinetic"] > 1.0  # the lattice really moves
    return np.abs(offset() - before).max()


def test_plain_continuity_density_keeps_its_offset_from_the_summed_density():
    # sum_j m_j u_ij . grad_i W_ij is the exact time derivative of sum_j m_j W_ij, so the continuity
    # density differs from the plain sum by what it started with, up to the time step's error
    # (measured 6.6e-6 and 1.6e-6 at dt = 0.005 and 0.0025). KGC's corrected rate is not such a
    # derivative: its density drifts from the arrangement by 4.6e-2 at either dt (docs/validation.md).
    plain = {"kgc": False, "interface_relaxation": 0.0}
    coarse, fine = _continuity_offset_change(0.005, **plain), _continuity_offset_change(0.0025, **plain)
    assert coarse < 6.6e-5 and coarse / fine > 3.0
    assert _continuity_offset_change(0.0025, kgc=True, interface_relaxation=0.0) > 1e-3


def test_a_summed_free_run_that_the_shear_takes_past_the_limit_says_why():
    # A dense lattice (plain sum 1.97 < 1/b = 2) sheared to lambda0 = 5: its plain kernel sums pass
    # 1/b though no area changed. The free run refuses it with the parameter to change; the
    # continuity density keeps the unsheared value and runs.
    from vdwdrop import config, experiment

    cfg = config.load_config(overrides=["drop.nx=10", "drop.ny=10", "experiment.aspect_ratio=5.0",
                                        "experiment.t_end=0.1", 'model.density="summation"'])
    drop = vdwdrop.Drop.lattice(10, 10, spacing=0.75, temperature=0.2, mass=1.08)
    vdwdrop.Integrator(drop, density="summation")
    assert drop.density.max() < 2
    drop.deform(5.0)
    with pytest.raises(ValueError, match=r"model\.density = 'summation'.*aspect_ratio = 5.*continuity"):
        experiment.oscillate(drop.copy(), cfg)
    cfg["model"]["density"] = "continuity"
    result = experiment.oscillate(drop, cfg)
    assert result.integrator.time == pytest.approx(0.1)


def _relaxation_rates(drop, tau, **kw):
    """drho/dt with and without the interface relaxation, the normalised sum of the positions, and
    the drop's distances from its centre."""
    on = vdwdrop.Integrator(drop.copy(), interface_relaxation=tau, **kw).derivatives()[1]
    off = vdwdrop.Integrator(drop.copy(), interface_relaxation=0.0, **kw).derivatives()[1]
    summed = drop.copy()
    vdwdrop.Integrator(summed, density="normalised_summation", **kw)
    r = np.linalg.norm(drop.positions - drop.positions.mean(axis=0), axis=1)
    return np.asarray(on) - np.asarray(off), np.asarray(summed.density) - np.asarray(drop.density), r


@pytest.mark.parametrize("kgc", [False, True])
def test_interface_relaxation_moves_the_interface_density_to_the_positions_and_leaves_the_bulk(kgc):
    # A 24 x 24 lattice at the uniform density m / d0^2: its edge's continuity density is above the
    # normalised sum of its positions. The relaxation's rate is (rho^N - rho) / tau where the
    # cohesive pull is strong (the edge: weight 1), and zero at the centre, where the lattice's
    # cohesive sums cancel by symmetry.
    d = vdwdrop.Drop.lattice(24, 24, spacing=0.75, temperature=0.2)
    d.density[:] = 1 / 0.75**2
    extra, gap, r = _relaxation_rates(d, 2.0, kgc=kgc)
    edge = r > r.max() - 0.8
    assert gap[edge].max() < -0.2  # the edge's summed density is far below the uniform one
    np.testing.assert_allclose(extra[edge], gap[edge] / 2.0, rtol=1e-12, atol=1e-14)
    centre = r < 2.0
    assert np.abs(extra[centre]).max() < 1e-10 * np.abs(gap[edge]).max()


def test_capped_relaxation_makes_no_new_density_maximum_and_keeps_a_summed_drop():
    # A 24 x 24 lattice at the uniform density m / d0^2, sheared to aspect ratio 4 as the experiment
    # shears: every area is kept, but the kernel sums of the sheared arrangement rise above the
    # uniform density. The normalised sum pulls those particles' density up; with the cap the
    # target is min(rho^N_i, max_j rho_j), here the uniform density: the capped relaxation only
    # lowers, and where rho^N is below the density it is the plain one.
    d = vdwdrop.Drop.lattice(24, 24, spacing=0.75, temperature=0.2)
    d.density[:] = 1 / 0.75**2
    d.deform(4.0)
    plain, gap, _ = _relaxation_rates(d, 0.3, kgc=True, relaxation_cap=False)
    capped, _, _ = _relaxation_rates(d, 0.3, kgc=True, relaxation_cap=True)
    raised = gap > 0
    assert raised.sum() > 50 and plain[raised].max() > 0.1
    assert capped.max() < 1e-10
    np.testing.assert_allclose(capped[~raised], plain[~raised], rtol=1e-12, atol=1e-14)
    # A drop whose density is its positions' normalised sum: rho^N_i = rho_i <= max_j rho_j, so
    # the cap leaves the relaxation, zero there, as it is.
    summed = vdwdrop.Drop.lattice(24, 24, spacing=0.75, temperature=0.2)
    vdwdrop.Integrator(summed, density="normalised_summation")
    summed.deform(4.0)
    vdwdrop.Integrator(summed, density="normalised_summation")
    plain, gap, _ = _relaxation_rates(summed, 0.3, kgc=True, relaxation_cap=False)
    capped, _, _ = _relaxation_rates(summed, 0.3, kgc=True, relaxation_cap=True)
    assert np.abs(gap).max() < 1e-12
    assert np.array_equal(capped, plain)


def test_interface_relaxation_removes_the_initial_density_memory_and_conserves():
    # The same lattice started from its (unset) normalised sum and from the uniform m / d0^2 and
    # condensed under the thermostat: the continuity density alone keeps the start's difference in
    # the interface; relaxed, the two drops' interface densities agree. Momentum stays zero and a
    # free run's energy is conserved: the relaxation changes pressures, not the energy.
    def interface_gap(**kw):
        a = vdwdrop.Drop.lattice(14, 14, spacing=0.75, temperature=0.2)
        b = a.copy()
        b.density[:] = 1 / 0.75**2
        for d in (a, b):
            vdwdrop.Integrator(d, thermostat=0.2, damping=1.0, **kw).run(1000)
        r = np.linalg.norm(a.positions - a.positions.mean(axis=0), axis=1)
        outer = r > np.percentile(r, 70)
        return np.abs(a.density - b.density)[outer].mean()

    kept, relaxed = interface_gap(interface_relaxation=0.0), interface_gap(interface_relaxation=0.5)
    assert kept > 0.05
    assert relaxed < 0.1 * kept
    d = vdwdrop.Drop.lattice(14, 14, spacing=0.75, temperature=0.2)
    d.density[:] = 1 / 0.75**2
    d.deform(1.5)
    integ = vdwdrop.Integrator(d, kgc=True, interface_relaxation=0.5)
    e0 = integ.energy()["total"]
    integ.run(600)
    assert integ.energy()["kinetic"] > 1.0  # the lattice collapses: the relaxation is at work
    assert np.abs(integ.momentum()).max() < 1e-10
    assert abs(integ.energy()["total"] / e0 - 1) < 1e-5


def test_interface_relaxation_refuses_bad_values_and_leaves_a_summed_density_alone():
    d = vdwdrop.Drop.lattice(6, 6)
    with pytest.raises(ValueError, match="interface_relaxation.*>= dt"):
        vdwdrop.Integrator(d, interface_relaxation=0.001)
    # a summed density is the positions' own: the relaxation has nothing to do there
    a, b = d.copy(), d.copy()
    vdwdrop.Integrator(a, interface_relaxation=1.0, density="normalised_summation").run(20)
    vdwdrop.Integrator(b, interface_relaxation=0.0, density="normalised_summation").run(20)
    assert np.array_equal(a.positions, b.positions)
    with pytest.raises(ValueError, match="interface_acceleration"):
        vdwdrop.Integrator(d, interface_relaxation=1.0, interface_acceleration=0.0)
