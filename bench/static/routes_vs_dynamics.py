#!/usr/bin/env python3
"""Accuracy against time of the static routes (issue 7).

For each box size, friction and force, runs `cvd dem` with the damped-dynamics
route (the reference) and with the linear route on the same scene, coarse-grains
both with `cvd cg`, and prints the relative L2 and max misfit of the linear
route's base sigma_zz response map against the dynamics one, with the wall time
of each route and their ratio. Writes routes.csv (and routes.png with
matplotlib) into the output folder.

  bench/static/routes_vs_dynamics.py --cvd build/bin/cvd --sizes 7 --forces 0.01 1 10 100 -o bench-routes
"""
import argparse
import csv
import math
import os
import subprocess
import time


def run(cmd):
    t0 = time.monotonic()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.monotonic() - t0


def base_map(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return [float(r["s_zz"]) for r in rows]


def misfit(a, b):
    num = math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))
    den = math.sqrt(sum(y * y for y in b))
    mx = max(abs(x - y) for x, y in zip(a, b)) / max(abs(y) for y in b)
    return num / den, mx


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cvd", default="build/bin/cvd")
    p.add_argument("--sizes", type=int, nargs="+", default=[7])
    p.add_argument("--mu", type=float, nargs="+", default=[0.0, 1.0])
    p.add_argument("--forces", type=float, nargs="+", default=[0.01, 1, 10, 100])
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("-o", "--out", default="bench-routes")
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    print(f"{'n':>3} {'mu':>4} {'F':>7} {'t_dyn[s]':>9} {'t_lin[s]':>9} {'lin/dyn time':>12} {'L2 misfit':>10} {'max misfit':>10}")
    for n in a.sizes:
        for mu in a.mu:
            for force in a.forces:
                maps, times = {}, {}
                for route in ("dynamics", "linear"):
                    tag = f"n{n}_mu{mu:g}_F{force:g}_{route}"
                    scene = os.path.join(a.out, tag + ".toml")
                    with open(scene, "w") as f:
                        f.write(f"name = \"{tag}\"\n[box]\nn = {n}\n[contact]\nmu = {mu}\n[load]\nforce = {force}\n"
                                f"[dem]\nroute = \"{route}\"\nthreads = {a.threads}\n[cg]\ncentral_slice = false\n"
                                "[output]\nvtk = false\n")
                    d = os.path.join(a.out, tag)
                    subprocess.run(["rm", "-rf", d], check=True)
                    times[route] = run([a.cvd, "dem", scene, "-o", d])
                    run([a.cvd, "cg", d])
                    maps[route] = base_map(os.path.join(d, "cg", "base.csv"))
                l2, mx = misfit(maps["linear"], maps["dynamics"])
                rows.append(dict(n=n, mu=mu, force=force, t_dynamics=times["dynamics"], t_linear=times["linear"],
                                 l2_misfit=l2, max_misfit=mx))
                print(f"{n:>3} {mu:>4g} {force:>7g} {times['dynamics']:>9.2f} {times['linear']:>9.2f} "
                      f"{times['linear'] / times['dynamics']:>12.3f} {l2:>10.3e} {mx:>10.3e}", flush=True)
    with open(os.path.join(a.out, "routes.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4))
        for n in a.sizes:
            for mu in a.mu:
                sel = [r for r in rows if r["n"] == n and r["mu"] == mu]
                ax.loglog([r["force"] for r in sel], [max(r["l2_misfit"], 1e-12) for r in sel], "o-",
                          label=f"n = {n}, mu = {mu:g}")
        ax.axhline(1e-3, color="grey", ls=":", label="1e-3 goal")
        ax.set_xlabel("F_app [mg]")
        ax.set_ylabel("linear route: rel. L2 misfit vs dynamics")
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(a.out, "routes.png"), dpi=120)
    except ImportError:
        print("matplotlib not available: no chart (use /usr/bin/python3)")


if __name__ == "__main__":
    main()
