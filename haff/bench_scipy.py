#!/usr/bin/python3
"""scipy.integrate.solve_bvp on the quasi-incompressible Haff problem, as a Python user would
set it up: u = sqrt(T) on y in [0, H (1 - 1e-9)] (the ODE is singular at y = H), Eq. (st1)
    u'' = u'/(H - y) + u/l^2,
wall condition Eq. (bc) at y = 0:  (1 - e^2) u^2 - (1 + e)^2 x^2 = (r d / a) 2 u u',
zero conductive flux at the top: u' = 0. Errors are measured against the closed form
T = A^2 I0^2((H - y)/l) (scipy.special.i0e, i1e; no overflow) at the final mesh points.

Prints one JSON object per line: z0 (= H/l), tol, nodes, us (median time per solve),
err (max relative error of T), success (solve_bvp's own verdict). Used by `haff bench`.
Problem parameters match haff/cli/cmd_bench.c: d = 0.2, t = r = gamma = a = 1, e_w = 0.9684,
x = 1.
"""
import json
import sys
import time

import numpy as np
from scipy.integrate import solve_bvp
from scipy.special import i0e, i1e

D_DIAM, R, GAMMA, A_WALL, E_W, X = 0.2, 1.0, 1.0, 1.0, 0.9684, 1.0
L = D_DIAM * np.sqrt(R / GAMMA)


def exact_lnT(y, H):
    """ln T of the closed form (haff/closures/qi_exact.h), in scaled Bessel functions."""
    z0 = H / L
    xi = np.maximum((H - y) / L, 0.0)
    c = 2 * R * D_DIAM / (A_WALL * L)
    den = (1 - E_W**2) * i0e(z0) ** 2 + c * i0e(z0) * i1e(z0)
    return np.log((1 + E_W) ** 2 * X**2) + 2 * np.log(i0e(xi)) - 2 * y / L - np.log(den)


def solve(H, tol):
    ytop = H * (1 - 1e-9)

    def rhs(y, U):
        u, up = U
        return np.vstack([up, up / (H - y) + u / L**2])

    def bc(Ua, Ub):
        u0, up0 = Ua
        return np.array([(1 - E_W**2) * u0**2 - (1 + E_W) ** 2 * X**2
                         - (R * D_DIAM / A_WALL) * 2 * u0 * up0, Ub[1]])

    y = np.linspace(0, ytop, 11)
    guess = np.vstack([np.ones_like(y), np.zeros_like(y)])
    return solve_bvp(rhs, bc, y, guess, tol=tol, max_nodes=200000)


def main():
    for z0 in (2, 10, 40, 200):
        H = z0 * L
        for tol in (1e-3, 1e-4, 1e-6, 1e-8, 1e-10):
            times = []
            sol = None
            for _ in range(3):
                t = time.perf_counter()
                sol = solve(H, tol)
                times.append(time.perf_counter() - t)
                if times[-1] > 2.0:
                    break
            lnT = 2 * np.log(np.abs(sol.y[0]))
            err = float(np.max(np.abs(np.expm1(lnT - exact_lnT(sol.x, H)))))
            if not np.isfinite(err):
                err = float("inf")
            print(json.dumps({"z0": z0, "tol": tol, "nodes": int(sol.x.size),
                              "us": 1e6 * float(np.median(times)), "err": err,
                              "success": bool(sol.success)}), flush=True)


if __name__ == "__main__":
    sys.exit(main())
