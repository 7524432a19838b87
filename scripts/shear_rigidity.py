"""Shear rigidity of an equilibrium drop's particle arrangement (docs/validation.md, "One drop").

The paper's shear moves the particles affinely, x' = x/(1+e), y' = (1+e)y, which keeps every area,
so the continuity density keeps its value and a fluid's stress stays the isotropic p(rho): a liquid
at rest has no shear stress, whatever its shape. The particles' pair sums are functions of their
arrangement, so an anisotropic interior stress right after the shear is a rigidity of the
arrangement itself. With P the virial pressure tensor of the particles within R/2 of the centre
(P = sum_i (m_i u_i (x) u_i + W_i) / A, W_i = 1/2 sum_j x_ij (x) F_ij, Integrator.pair_virial), an
elastic solid of shear modulus G gives P_xx - P_yy = 4 G e. Such a G adds 8 G / (rho R^2) to the
n = 2 mode's omega^2 (an elastic disc's strain energy 2 pi G R^2 e^2 beside the surface's
3 pi sigma R e^2 / 2, over the kinetic pi rho R^4 e'^2 / 4), which the last column turns into a
period with the exact viscous normal mode's omega (theory.viscous_normal_mode). The first line gives the
interior's hexatic bond order (analysis.hexatic_order): the particles of a drop at rest arrange
themselves hexagonally, which is where the rigidity comes from.

    .venv/bin/python scripts/shear_rigidity.py RUN.h5 [--ratios 1.01,1.05,1.1,1.2,1.4] [--set h=1.8] [--set kgc=true]
"""

import argparse
import math

import numpy as np

import vdwdrop
from vdwdrop import analysis, config, theory
from vdwdrop.io import RunFile
from vdwdrop.runner import load_initial_drop


def sheared_copy(drop, ratio):
    d = vdwdrop.Drop(np.array(drop.positions), velocities=np.array(drop.velocities),
                     temperature=np.array(drop.temperature), mass=np.array(drop.mass), density=np.array(drop.density))
    d.deform(ratio)
    return d


def interior_stress(drop, kwargs, mask):
    """The virial pressure tensor of the particles in mask (velocities are zero after deform)."""
    W = np.asarray(vdwdrop.Integrator(drop, **kwargs).pair_virial())
    area = float((np.asarray(drop.mass)[mask] / np.asarray(drop.density)[mask]).sum())
    return W[mask].sum(axis=0) / area


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", help="a run file whose /equilibrium drop is used")
    p.add_argument("--ratios", default="1.01,1.05,1.1,1.2,1.4", help="aspect ratios of the shear")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="another Integrator parameter for the stress sums (e.g. h=1.8, kgc=true; repeatable): the same arrangement's response")
    args = p.parse_args()
    drop, info = load_initial_drop(args.run)
    kwargs = config.integrator_kwargs(RunFile(args.run).config)
    for item in args.set:
        name, value = item.split("=", 1)
        if value.lower() in ("true", "false"):
            kwargs[name] = value.lower() == "true"  # bool("false") would be True
        elif name in kwargs and kwargs[name] is not None:
            kwargs[name] = type(kwargs[name])(value)
        else:
            kwargs[name] = float(value)
    x = np.asarray(drop.positions)
    R, rho = float(info["radius"]), float(info["interior_density"])
    mask = np.linalg.norm(x - x.mean(axis=0), axis=1) < R / 2
    sigma = float(info.get("interior_pressure", math.nan)) * R
    gamma, omega = theory.viscous_normal_mode(sigma, rho, R, kwargs.get("eta", 1.0))
    P0 = interior_stress(sheared_copy(drop, 1.0), kwargs, mask)
    print(f"{args.run}: R = {R:.3f}, rho = {rho:.4f}, sigma = P R = {sigma:.3f}, {int(mask.sum())} particles within R/2; "
          f"exact mode period {2 * math.pi / omega:.2f}; at rest, with this force law, p = {0.5 * (P0[0, 0] + P0[1, 1]):.4f}, P_xx - P_yy = {P0[0, 0] - P0[1, 1]:.3e}, P_xy = {P0[0, 1]:.3e}; "
          f"hexatic order psi_6 = {analysis.hexatic_order(x, mask):.3f} (1: triangular lattice, 0.37: random points)")
    print("| lambda0 | e | change of P_xx - P_yy | G = change / (4 e) | period with G |")
    print("|---|---|---|---|---|")
    for ratio in (float(v) for v in args.ratios.split(",")):
        e = math.sqrt(ratio) - 1
        P = interior_stress(sheared_copy(drop, ratio), kwargs, mask)
        change = (P[0, 0] - P[1, 1]) - (P0[0, 0] - P0[1, 1])
        G = change / (4 * e)
        w2 = omega**2 + 8 * G / (rho * R**2)
        period = 2 * math.pi / math.sqrt(w2) if w2 > 0 else math.nan
        print(f"| {ratio} | {e:.4f} | {change:.4e} | {G:.4f} | {period:.1f} |")


if __name__ == "__main__":
    main()
