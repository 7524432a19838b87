"""Interior density of the equilibrium drop against Maxwell's liquid density shifted by the Laplace
pressure (docs/validation.md, "Condensation").

For each temperature, `vdwdrop.equilibrate` condenses the 50 x 50 lattice (the default protocol) and
the interior density (r < R/2) is compared with the liquid density rho at which the full vdW
pressure equals the coexistence pressure plus sigma / R, with sigma = P_in R the drop's own
(virial) Laplace jump:  p(rho, T) = p_coex(T) + P_in.

    .venv/bin/python scripts/condensation_check.py [--temperatures 0.2,0.4] [--n 50] [--set KEY=VALUE ...]
"""

import argparse

from scipy import optimize

from vdwdrop import config, theory
from vdwdrop.experiment import equilibrate


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--temperatures", default="0.2,0.4")
    ap.add_argument("--n", type=int, default=50)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="another configuration key (repeatable)")
    a = ap.parse_args()
    print("| T | rho_l (Maxwell) | P_in = sigma / R | rho_l shifted | interior density | difference | R | settled |")
    print("|---|---|---|---|---|---|---|---|")
    for T in (float(t) for t in a.temperatures.split(",")):
        cfg = config.load_config(None, [f"drop.temperature={T}", f"drop.nx={a.n}", f"drop.ny={a.n}", *a.set])
        drop, info = equilibrate(cfg)
        rho_l, rho_g = theory.coexistence(T)
        p_coex = theory.vdw_pressure(rho_l, T)
        p_in = info["interior_pressure"]
        shifted = optimize.brentq(lambda r: theory.vdw_pressure(r, T) - p_coex - p_in, rho_l - 0.2, min(rho_l + 0.2, 1.999))
        rho = info["interior_density"]
        print(f"| {T} | {rho_l:.6f} | {p_in:.5f} | {shifted:.5f} | {rho:.5f} | {100 * (rho / shifted - 1):+.2f} % | "
              f"{info['radius']:.3f} | {info['settled']} |")


if __name__ == "__main__":
    main()
