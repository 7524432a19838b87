"""Mechanical pressure of a uniform square lattice at rest (40 x 40, d0 = 0.75, rho = 1/d0^2, T = 0.2,
KGC off) against the vdW EOS: the interior virial pressure, the method of planes across two lines,
and p = rho k T / (1 - b rho) - a rho^2 (docs/validation.md, "Surface tension").

    .venv/bin/python scripts/lattice_pressure.py
"""

import numpy as np

import vdwdrop

d0 = 0.75
drop = vdwdrop.Drop.lattice(40, 40, spacing=d0, temperature=0.2)
drop.density[:] = 1.0 / d0**2
integ = vdwdrop.Integrator(drop, kgc=False)
x = drop.positions
c = x.mean(axis=0)
inner = np.abs(x - c).max(axis=1) < 4 * d0
p_vir = vdwdrop.analysis.virial_pressure(x, drop.velocities, drop.mass, drop.density, integ.pair_virial(), inner)
n = np.array([0.0, 1.0])
p_mop = [n @ integ.pressure_across(c + off * n + [0.013, 0.0], n, 2 * d0) for off in (0.0, 0.3 * d0)]
p_eos = integ.pressure()[0]
print(f"threads {vdwdrop.get_num_threads()}")
print(f"virial {p_vir:.4f}, method of planes {p_mop[0]:.4f} {p_mop[1]:.4f}, EOS {p_eos:.4f}, "
      f"virial/EOS - 1 = {p_vir / p_eos - 1:+.2%}")
