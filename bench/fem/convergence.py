#!/usr/bin/env python3
"""FEM speed against accuracy (issue 5 benchmark; not a test).

For boxes of 10 d, 40 d and 100 d (n = 7, 28, 70 lattice constants, 14
layers), Q1 (levels 0..L) and Q2 (levels 0..L-1), run `cvd fem` and measure
the error of the base sigma_zz against the finest solution of that box (Q2
at level L) -- relative RMS and max over the base grid, divided by
the reference peak -- versus DOFs and versus wall time. Then the same on the
10 d box as nu -> 0.5, where Q1 locks. Optionally the speed-up of two MPI
ranks over one on the largest case.

Refinement level L uses element sizes element_size = h_far / 2^L and
load_element_size = h_load / 2^L (meshes graded toward the load, fem/grading).
All runs sample the same base grid (cg.spacing = 0.5 d), so errors compare
node by node.

Prints a table and writes OUT/convergence.csv (and OUT/convergence.png when
matplotlib is there).
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time


def scene_text(n, degree, level, nu, h_far, h_load, solver, mu=1):
    return f"""name = "bench_fem_n{n}"
[box]
n = {n}
[contact]
mu = {mu}
[fem]
mesh = "dealii"
degree = {degree}
nu = {nu}
element_size = {h_far / 2 ** level}
load_element_size = {h_load / 2 ** level}
solver = "{solver}"
tolerance = 1e-10
[cg]
spacing = 0.5
central_slice = false
[output]
vtk = false
"""


def run_case(args, n, degree, level, nu, ranks=1, mu=1):
    tag = f"n{n}_q{degree}_l{level}_nu{nu}_r{ranks}_mu{mu}"
    d = os.path.join(args.out, tag)
    os.makedirs(d, exist_ok=True)
    scene = os.path.join(d, "scene.toml")
    with open(scene, "w") as f:
        f.write(scene_text(n, degree, level, nu, args.h_far, args.h_load, "cg-amg", mu))
    cmd = [args.cvd, "fem", scene, "-o", d]
    if ranks > 1:
        cmd = [args.mpiexec, "--allow-run-as-root", "--oversubscribe", "-np", str(ranks)] + cmd
    wall_file = os.path.join(d, "wall_seconds")
    if os.path.exists(wall_file) and os.path.exists(os.path.join(d, "fem", "summary.json")):
        wall = float(open(wall_file).read())  # same case already run in this OUT
    else:
        t0 = time.monotonic()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        wall = time.monotonic() - t0
        open(wall_file, "w").write(f"{wall}\n")
    summary = json.load(open(os.path.join(d, "fem", "summary.json")))
    with open(os.path.join(d, "fem", "base.csv")) as f:
        base = [(float(r["x"]), float(r["y"]), float(r["s_zz"])) for r in csv.DictReader(f)]
    szz = [b[2] for b in base]
    return {"tag": tag, "base": base, "height": summary["box"]["height"], "n": n, "degree": degree, "level": level, "nu": nu, "ranks": ranks,
            "dofs": summary["dofs"], "iterations": summary["iterations"], "wall": wall,
            "solve_total": summary["times_seconds"]["solve_total"], "szz": szz}


def layer_sigma_zz(r, H, F=1.0):
    """Point force F on an elastic layer of thickness H on a smooth rigid base
    (physics.md section 7): sigma_zz(r) = F/(2 pi) int xi K(xi H) J0(xi r) dxi,
    K(s) = 2 (sinh s + s cosh s) / (sinh 2s + 2s); compression positive."""
    import numpy as np
    from scipy import integrate, special

    def K(s):
        if s > 300:  # the ratio without overflow
            return 2 * (1 + s) * np.exp(-s)
        return 2 * (np.sinh(s) + s * np.cosh(s)) / (np.sinh(2 * s) + 2 * s)

    val, _ = integrate.quad(lambda s: s * K(s) * special.j0(s * r / H), 0, 80, limit=800)
    return F / (2 * math.pi) * val / H ** 2


def errors(run, ref):
    peak = max(abs(v) for v in ref["szz"])
    diff = [a - b for a, b in zip(run["szz"], ref["szz"])]
    rms = math.sqrt(sum(e * e for e in diff) / len(diff)) / peak
    return rms, max(abs(e) for e in diff) / peak


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cvd", required=True)
    p.add_argument("--mpiexec", default="mpirun")
    p.add_argument("--out", default="bench_fem_out")
    p.add_argument("--sizes", default="7,28,70", help="box sizes n (lattice constants)")
    p.add_argument("--levels", type=int, default=2, help="reference: Q2 at level L; Q1 runs levels 0..L, Q2 0..L-1")
    p.add_argument("--h-far", type=float, default=2.0)
    p.add_argument("--h-load", type=float, default=0.5)
    p.add_argument("--nu-sweep", default="0.3,0.45,0.49,0.499")
    p.add_argument("--mpi", action="store_true", help="also time 2 ranks against 1 on the largest box")
    p.add_argument("--layer", action="store_true",
                   help="frictionless largest box (sliding walls), Q2 at each level, against the smooth-base layer solution")
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)
    rows = []

    def report(run, ref, study):
        rms, mx = errors(run, ref)
        row = {k: run[k] for k in ("n", "degree", "level", "nu", "ranks", "dofs", "iterations", "wall", "solve_total")}
        row.update(study=study, rms_error=rms, max_error=mx)
        rows.append(row)
        print(f"{study:8s} n={run['n']:3d} Q{run['degree']} L{run['level']} nu={run['nu']:<6} "
              f"dofs={run['dofs']:9d} it={run['iterations']:4d} wall={run['wall']:7.2f}s "
              f"rms={rms:.3e} max={mx:.3e}", flush=True)

    sizes = [int(s) for s in args.sizes.split(",") if s]
    for n in sizes:
        ref = run_case(args, n, 2, args.levels, 0.3)
        print(f"reference n={n}: Q2 level {args.levels}, {ref['dofs']} DOFs, {ref['wall']:.1f} s", flush=True)
        for degree in (1, 2):
            for level in range(args.levels + (1 if degree == 1 else 0)):
                report(run_case(args, n, degree, level, 0.3), ref, "size")
    for nu in [float(v) for v in args.nu_sweep.split(",") if v]:
        n = sizes[0]
        ref = run_case(args, n, 2, args.levels, nu)
        for degree in (1, 2):
            for level in range(args.levels + (1 if degree == 1 else 0)):
                report(run_case(args, n, degree, level, nu), ref, "nu")
    if args.mpi:
        n = sizes[-1]
        one = run_case(args, n, 2, args.levels - 1, 0.3, ranks=1)
        two = run_case(args, n, 2, args.levels - 1, 0.3, ranks=2)
        print(f"MPI n={n} Q2 L{args.levels - 1}: 1 rank {one['wall']:.2f} s, 2 ranks {two['wall']:.2f} s, "
              f"speed-up {one['wall'] / two['wall']:.2f} (goal >= 1.6)")
        m = max(abs(a - b) for a, b in zip(one["szz"], two["szz"])) / max(abs(v) for v in one["szz"])
        print(f"MPI difference of base s_zz: {m:.2e} (relative to the peak)")

    if args.layer:
        n = sizes[-1]
        for level in range(args.levels + 1):
            run = run_case(args, n, 2, level, 0.3, mu=0)
            H = run["height"]
            y_row = min(abs(b[1]) for b in run["base"])  # the grid row nearest y = 0
            near = [b for b in run["base"] if math.hypot(b[0], b[1]) <= 1.5 * H and abs(abs(b[1]) - y_row) < 1e-9]
            worst, peak = 0.0, layer_sigma_zz(0.0, H)
            for x, y, szz in near:
                worst = max(worst, abs(szz - layer_sigma_zz(math.hypot(x, y), H)) / peak)
            axis = min(run["base"], key=lambda b: math.hypot(b[0], b[1]))
            peak = layer_sigma_zz(math.hypot(axis[0], axis[1]), H)
            print(f"layer    n={n} Q2 L{level} dofs={run['dofs']:9d} wall={run['wall']:7.2f}s "
                  f"s_zz at the node nearest the axis={axis[2]:.6g} layer={peak:.6g} (rel {axis[2] / peak - 1:+.3e}); "
                  f"max |diff| on y=0, r<1.5H: {worst:.3e} of the peak", flush=True)

    if not rows:
        return 0
    with open(os.path.join(args.out, "convergence.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 2, figsize=(11, 4.5))
        for n in sizes:
            for degree in (1, 2):
                pts = [r for r in rows if r["study"] == "size" and r["n"] == n and r["degree"] == degree]
                ax[0].loglog([r["dofs"] for r in pts], [r["rms_error"] for r in pts], "o-", label=f"n={n} Q{degree}")
                ax[1].loglog([r["wall"] for r in pts], [r["rms_error"] for r in pts], "o-", label=f"n={n} Q{degree}")
        ax[0].set_xlabel("DOFs"); ax[1].set_xlabel("wall time [s]")
        for a in ax:
            a.set_ylabel("base s_zz error (RMS / peak)"); a.grid(True, which="both", alpha=0.3); a.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "convergence.png"), dpi=120)
    except ImportError:
        pass
    print(f"wrote {os.path.join(args.out, 'convergence.csv')}")


if __name__ == "__main__":
    sys.exit(main())
