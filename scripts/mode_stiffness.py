"""The l = 2 mode's static stiffness of an equilibrium drop, against its Laplace sigma and its frequency.

The experiment's shear x' = x/(1+e), y' = (1+e) y (Drop.deform; shear_density.sheared here) is the l = 2 mode's shape in 2D. Sheared
by +-e from rest, the drop's generalised force along it is Q(e) = sum_i m_i a_i . dx_i/de with
dx_i/de = (-x_i, y_i) about the centre of mass, and its inertia M = sum_i m_i |dx_i/de|^2; the mode's
static frequency is omega_s^2 = -(dQ/de) / M (central difference), and sigma_s = omega_s^2 rho R^3 / 6
the surface tension a sharp-surfaced inviscid drop of that stiffness would have (Rayleigh). Two
densities: "frozen", each particle's density kept through the shear (the continuity equation's
instantaneous response: the shear keeps every area), and "interface relaxed", the frozen density
moved by w_i (rho^N_i(e) - rho^N_i(0)), rho^N the normalised summation density of the positions and
w_i the relaxation's interface weight (the limit the relaxation reaches when it is fast against the
period; physics.md section 4). Compare with the run's /analysis: sigma_laplace (p_in R),
sigma_from_frequency (Rayleigh's omega^2 rho R^3 / 6 on the measured frequency) and sigma_from_mode.
The continuity rows assume the run's free run used the continuity density (the default); for a run
with a summed density only the "summed" row applies. The adiabatic row lets the temperature follow the
work term with neither conduction nor viscous heating: a bound, as conduction evens the temperature
across the interface (about 2 wide) in rho c w^2 / kappa ~ 1.5, short against a period.

    .venv/bin/python scripts/mode_stiffness.py RUN.h5 [--strain 0.005]
"""

import argparse

import numpy as np

import vdwdrop
from vdwdrop import config
from vdwdrop.io import RunFile
from shear_density import sheared


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", help="a run file with an /equilibrium drop")
    p.add_argument("--strain", type=float, default=0.005, help="the shear e of the central difference")
    args = p.parse_args()
    run = RunFile(args.run)
    kw = config.integrator_kwargs(run.config)
    eq, a = run.equilibrium, run.analysis
    x0, m = np.asarray(eq["positions"]), np.asarray(eq["mass"])
    rho0, T0 = np.asarray(eq["density"]), np.asarray(eq["temperature"])
    c = (m[:, None] * x0).sum(axis=0) / m.sum()
    r0 = x0 - c
    direction = r0 * np.array([-1.0, 1.0])
    M = float((m[:, None] * direction**2).sum())

    def summed(x):
        it = vdwdrop.Integrator(vdwdrop.Drop(x, mass=m, temperature=T0),
                                **{**kw, "density": "normalised_summation"})
        return np.asarray(it.drop.density)

    def weight(x, rho):
        # w_i = min(1, |a_coh_i| / a_full), the cohesive acceleration the difference with alpha = 0
        def acc(alpha):
            it = vdwdrop.Integrator(vdwdrop.Drop(x, mass=m, temperature=T0, density=rho), **{**kw, "alpha": alpha})
            return np.asarray(it.derivatives()[0])
        a_coh = acc(kw["alpha"]) - acc(0.0)
        return np.minimum(1.0, np.linalg.norm(a_coh, axis=1) / kw["interface_acceleration"])

    def force(e, rho, T=T0):
        x = sheared(x0, c, (1 + e) ** 2)
        acc = np.asarray(vdwdrop.Integrator(vdwdrop.Drop(x, mass=m, temperature=T, density=rho), **kw).derivatives()[0])
        return float((m[:, None] * acc * direction).sum())

    R, rho_in = float(a["radius"]), float(a["interior_density"])
    e = args.strain
    # the densities' linear response to the shear: the summed density's, and the scheme's continuity
    # rate under the shear's velocity field dx/de (no relaxation)
    s_rho = (summed(sheared(x0, c, (1 + e) ** 2)) - summed(sheared(x0, c, (1 - e) ** 2))) / (2 * e)
    still = vdwdrop.Integrator(vdwdrop.Drop(x0, velocities=direction, mass=m, temperature=T0, density=rho0),
                               **{**kw, "interface_relaxation": 0.0})
    c_rho = np.asarray(still.derivatives()[1])
    # the work term's response without the heat conduction and the viscous heating (adiabatic)
    c_T = np.asarray(vdwdrop.Integrator(vdwdrop.Drop(x0, velocities=direction, mass=m, temperature=T0, density=rho0),
                                        **{**kw, "interface_relaxation": 0.0, "kappa": 0.0, "eta": 0.0,
                                           "zeta": 0.0}).derivatives()[2])
    w = weight(x0, rho0)
    tau = kw["interface_relaxation"]
    omega = 2 * np.pi / float(a.get("period", np.nan))
    rate = w / tau if tau > 0 else np.zeros_like(w)
    # d rho/dt = c de/dt + rate (s e - rho): at e = e0 exp(i omega t), rho = e0 exp(i omega t) response
    response = (1j * omega * c_rho + rate * s_rho) / (1j * omega + rate)

    def stiffness(rho_per_strain):
        """-dQ/de with each density moved by rho_per_strain * e."""
        return -(force(e, rho0 + e * rho_per_strain) - force(-e, rho0 - e * rho_per_strain)) / (2 * e)

    print(f"N = {len(m)}, R = {R:.3f}, interior density {rho_in:.5f}, shear e = +-{e:g}, "
          f"omega = {omega:.6f} (the run's period), tau = {tau:g}")
    rows = (("frozen (the continuum's continuity)", np.zeros_like(rho0)),
            ("the scheme's continuity, no relaxation", c_rho),
            ("summed (relaxed everywhere)", s_rho),
            ("the scheme's continuity, relaxed at the run's omega (in phase)", response.real))
    for label, per_strain in rows:
        omega2 = stiffness(per_strain) / M
        print(f"{label}: omega_s = {np.sqrt(max(omega2, 0)):.6f}, sigma_s = omega_s^2 rho R^3 / 6 = "
              f"{omega2 * rho_in * R**3 / 6:.4f}")
    k_adiabatic = -(force(e, rho0 + e * c_rho, T0 + e * c_T) - force(-e, rho0 - e * c_rho, T0 - e * c_T)) / (2 * e)
    print(f"the scheme's continuity and work term (adiabatic), no relaxation: omega_s = {np.sqrt(k_adiabatic / M):.6f}, "
          f"sigma_s = {k_adiabatic / M * rho_in * R**3 / 6:.4f}")
    # rho = Re(response) e + Im(response) (de/dt) / omega: the out-of-phase part is a force -b de/dt,
    # b = (stiffness with the densities moved by Im(response) - the frozen stiffness) / omega, which
    # damps the mode at b / 2M
    b = (stiffness(response.imag) - stiffness(np.zeros_like(rho0))) / omega
    print(f"the relaxation's out-of-phase force damps the mode at b / 2M = {b / (2 * M):.6f}")
    print(f"run: sigma_laplace {a.get('sigma_laplace', np.nan):.4f}, sigma_from_frequency "
          f"{a.get('sigma_from_frequency', np.nan):.4f}, sigma_from_mode {a.get('sigma_from_mode', np.nan):.4f}, "
          f"period {a.get('period', np.nan):.2f}, damping {a.get('damping', np.nan):.5f}")


if __name__ == "__main__":
    main()
