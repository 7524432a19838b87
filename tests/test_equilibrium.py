"""The condensing 50 x 50 block becomes a round drop at the vdW liquid density (physics.md 7, 9)."""

import numpy as np
import pytest

import vdwdrop
from vdwdrop import theory


def test_maxwell_construction_fixed_points():
    Tc, rho_c, pc = theory.critical_point(2.0, 0.5, 1.0)
    assert Tc == pytest.approx(8 * 2 / (27 * 0.5)) and rho_c == pytest.approx(2 / 3)
    for T in (0.1, 0.2, 0.5):
        rl, rg = theory.coexistence(T)
        # equal pressure and chemical potential on both sides
        assert theory.vdw_pressure(rl, T) == pytest.approx(theory.vdw_pressure(rg, T), abs=1e-12)
        assert theory.chemical_potential(rl, T) == pytest.approx(theory.chemical_potential(rg, T), abs=1e-12)
        assert rg < rho_c < rl < 2.0
    assert theory.coexistence(0.2)[0] == pytest.approx(1.894427, abs=1e-6)  # docs/physics.md section 9
    # low-T liquid branch of these parameters: rho_l ~ 1 + sqrt(1 - T)
    assert theory.coexistence(0.05)[0] == pytest.approx(1 + np.sqrt(0.95), rel=1e-6)
    # the two branches merge at the critical point
    rl, rg = theory.coexistence(0.999 * Tc)
    assert abs(rl - rg) < 0.2
    with pytest.raises(ValueError, match="temperature"):
        theory.coexistence(1.5)


def roundness(x):
    """Relative spread of the boundary radius over 16 angular sectors (0 for a circle)."""
    x = x - x.mean(axis=0)
    r = np.hypot(x[:, 0], x[:, 1])
    sector = (np.floor((np.arctan2(x[:, 1], x[:, 0]) + np.pi) / (2 * np.pi) * 16).astype(int)) % 16
    edge = np.array([r[sector == s].max() for s in range(16)])
    return edge.std() / edge.mean()


@pytest.mark.slow
def test_condensed_block_is_round_at_liquid_density():
    # Equilibration protocol of vdwdrop.equilibrate (see docs/validation.md): thermostat at T0,
    # strong damping through the first collapse, then weak damping; KGC off while equilibrating.
    d = vdwdrop.Drop.lattice(50, 50, spacing=0.75, temperature=0.2)
    integ = vdwdrop.Integrator(d, thermostat=0.2, damping=1.0, kgc=False, density="normalised_summation")
    assert roundness(d.positions) > 0.1  # a square to start with
    integ.run(2000)  # t = 10
    integ.damping = 0.1
    integ.run(14000)  # t = 80
    assert roundness(d.positions) < 0.01
    assert integ.energy()["kinetic"] < 0.5
    rho_liquid, _ = theory.coexistence(0.2)
    r = np.linalg.norm(d.positions - d.centre_of_mass(), axis=1)
    interior = d.density[r < 10.0]
    assert interior.mean() == pytest.approx(rho_liquid, rel=0.01)
    # the equivalent radius of that density matches the second moment of the drop, sqrt(2 <r^2>)
    R = np.sqrt(len(d) / (np.pi * interior.mean()))
    assert R == pytest.approx(20.5, rel=0.01)
    assert np.sqrt(2 * np.mean(r**2)) == pytest.approx(R, rel=0.03)
    # Laplace: the mechanical (virial) interior pressure is the jump sigma / R, with sigma near the
    # held drops of docs/validation.md ("Density treatment": 3.38-3.39 at N = 900, 3.39-3.40 at
    # N = 2500, and 3.37 for this drop settled in docs/paper);
    # the model's continuum limit, theory.planar_surface_tension(0.2) = 3.87, lies above: the discrete
    # sums and the smoothing h lower it at this resolution (docs/validation.md, "Surface tension").
    inside = r < 0.5 * R
    p_in = vdwdrop.analysis.virial_pressure(d.positions, d.velocities, d.mass, d.density, integ.pair_virial(), inside)
    assert 3.2 < p_in * R < 3.6
