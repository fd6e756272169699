#!/usr/bin/env python3
"""FEM speed against accuracy (a benchmark, not a test).

Four studies, each printing one line per `cvd fem` run:

layer  (the goal) The 100 d box (n = 70, 14 layers, base 99.3 d, height
       H = 9.69 d) against an independent reference: the analytic layer on a
       rigid base with the SAME boundary conditions and the SAME load -- the
       bonded base of docs/model.md §7 (u = 0; the K(s) of compare/layer.cpp,
       which depends on nu) for mu = 1, the smooth base (u_z = 0, no shear)
       for mu = 0, and the uniform disc of radius 0.5 d (Hankel factor
       2 J1(xi a)/(xi a)) rather than a point force -- integrated here with
       scipy's adaptive quadrature to 1e-12, independently of the C++
       Hankel code. Side walls at 50 d = 5 H do not matter: the layer
       field there is below 1e-3 of its peak. The error is max |FEM - layer|
       over the base grid nodes within r < 2 H, divided by the layer's peak;
       also the RMS over those nodes and the same for the base traction from
       the consistent reactions. Q2 on the default mesh (element_size 8,
       load_element_size 0.5, vertical cap H/12), on --ranks ranks (2). The
       goal line says whether it is within 1 % in under 60 s wall.
nu     The same box, bonded, as nu -> 0.5 (0.3, 0.45, 0.49, 0.499), Q1 and Q2
       on the same mesh, against the bonded layer with that nu: where Q1 locks.
formulation
       The same box, bonded, for nu in --formulation-nu (0.25 ... 0.499):
       each case of --formulation-cases (displacement Q1, displacement Q2,
       mixed Q2-Q1 by default, on the layer study's mesh) against the bonded
       layer with that nu: DOFs, iterations, wall and solve time, the base
       peak's error and the largest error within r < 2H. The displacement
       formulation's locking stays in the table on purpose.
size   (--sizes) boxes of n lattice constants, Q1 levels 0..L and Q2 levels
       0..L-1 against Q2 at level L of the same box (no analytic reference
       is exact there: the walls of a small box matter). Level L divides
       element_size, load_element_size AND the vertical cap by 2^L (the
       vertical thickness at the base dominates the base-stress error, so
       refining only laterally is not a convergence study).

All runs sample the base grid at cg.spacing = 0.5 d. Prints a table and
writes OUT/convergence.csv (and OUT/convergence.png when matplotlib is there).

The speed figure of bench/fem/RESULTS.md: run on an otherwise idle machine with
  /usr/bin/python3 bench/fem/convergence.py --cvd build/bin/cvd --out OUT --study layer
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time
import warnings

LAYERS = 14
H_BOX = 0.5 + (LAYERS - 1) / math.sqrt(2)  # DEM load point height = FEM box height [d]


def scene_text(n, degree, level, nu, args, mu, formulation="displacement", h_far=None, h_load=None):
    h_far = args.h_far if h_far is None else h_far
    h_load = args.h_load if h_load is None else h_load
    vertical = min(h_far, H_BOX / 12) / 2 ** level
    return f"""name = "bench_fem_n{n}"
[box]
n = {n}
layers = {LAYERS}
[contact]
mu = {mu}
[fem]
mesh = "dealii"
degree = {degree}
formulation = "{formulation}"
nu = {nu}
element_size = {h_far / 2 ** level}
load_element_size = {h_load / 2 ** level}
vertical_element_size = {vertical}
solver = "cg-amg"
tolerance = 1e-10
[cg]
spacing = 0.5
central_slice = false
[output]
vtk = false
"""


def read_csv(path, cols):
    with open(path) as f:
        return [tuple(float(r[c]) for c in cols) for r in csv.DictReader(f)]


def run_case(args, n, degree, level, nu, ranks=1, mu=1, formulation="displacement", h_far=None, h_load=None):
    tag = f"n{n}_q{degree}_l{level}_nu{nu}_r{ranks}_mu{mu}"
    if formulation != "displacement":
        tag += f"_{formulation}"
    if h_far is not None or h_load is not None:
        tag += f"_h{h_far}_{h_load}"
    d = os.path.join(args.out, tag)
    os.makedirs(d, exist_ok=True)
    scene = os.path.join(d, "scene.toml")
    text = scene_text(n, degree, level, nu, args, mu, formulation, h_far, h_load)
    wall_file = os.path.join(d, "wall_seconds")
    fresh = not (os.path.exists(wall_file) and os.path.exists(os.path.join(d, "fem", "summary.json"))
                 and os.path.exists(scene) and open(scene).read() == text)
    if fresh:
        with open(scene, "w") as f:
            f.write(text)
        cmd = [args.cvd, "fem", scene, "-o", d]
        if ranks > 1:
            cmd = [args.mpiexec] + args.mpiexec_flag + ["-np", str(ranks)] + cmd
        t0 = time.monotonic()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        wall = time.monotonic() - t0
        open(wall_file, "w").write(f"{wall}\n")
    else:
        wall = float(open(wall_file).read())  # same case already run in this OUT
    summary = json.load(open(os.path.join(d, "fem", "summary.json")))
    height = summary["box"]["height"]
    if abs(height - H_BOX) > 1e-9:
        raise SystemExit(f"{tag}: box height {height} is not the expected {H_BOX}")
    base = read_csv(os.path.join(d, "fem", "base.csv"), ("x", "y", "s_zz"))
    traction = read_csv(os.path.join(d, "fem", "base_traction.csv"), ("x", "y", "t_z"))
    return {"tag": tag, "base": base, "traction": traction, "height": height, "n": n, "degree": degree,
            "level": level, "nu": nu, "ranks": ranks, "mu": mu, "faces": summary["faces"],
            "load_radius": summary["load"]["radius"], "force": summary["load"]["force"],
            "dofs": summary["dofs"], "iterations": summary["iterations"], "wall": wall,
            "formulation": summary.get("formulation", "displacement"), "elements": summary.get("elements", f"Q{degree}"),
            "solver": summary["solver"],
            "solve_total": summary.get("solver_seconds", summary["times_seconds"].get("solve_total", 0.0)), "szz": [b[2] for b in base]}


# ---------------------------------------------------------------- the layer
def layer_transfer(s, base, nu):
    """K(s), s = xi H: sigma_zz(r, H) = F/(2 pi) int xi K(xi H) J0(xi r) dxi
    (compression positive). Smooth: docs/model.md §7. Bonded: compare/layer.hpp
    (derived there, checked there against the 4 x 4 boundary-value solve)."""
    import numpy as np
    if base == "smooth":
        if s > 20:
            e1, e3 = np.exp(-s), np.exp(-3 * s)
            return 2 * ((1 + s) * e1 - (1 - s) * e3) / (1 - np.exp(-4 * s) + 4 * s * np.exp(-2 * s))
        return 2 * (np.sinh(s) + s * np.cosh(s)) / (np.sinh(2 * s) + 2 * s)
    k = 3 - 4 * nu
    if s > 20:
        e1, e3 = np.exp(-s), np.exp(-3 * s)
        return 8 * (1 - nu) * ((1 - nu) * (e1 + e3) + 0.5 * s * (e1 - e3)) / (
            k * (1 + np.exp(-4 * s)) + (1 + k * k + 4 * s * s) * np.exp(-2 * s))
    return 8 * (1 - nu) * (2 * (1 - nu) * np.cosh(s) + s * np.sinh(s)) / (2 * k * np.cosh(2 * s) + 1 + k * k + 4 * s * s)


class LayerReference:
    """Base sigma_zz of the layer under a uniform disc load, tabulated in r."""

    def __init__(self, H, base, nu, load_radius, force):
        self.H, self.base, self.nu, self.a, self.F = H, base, nu, load_radius, force
        self.cache = {}

    def __call__(self, r):
        key = round(r, 9)
        if key not in self.cache:
            from scipy import integrate, special
            H, a = self.H, self.a

            def f(s):
                x = s * a / H
                disc = 1.0 if x < 1e-8 else 2 * special.j1(x) / x  # Hankel transform of the disc
                return s * layer_transfer(s, self.base, self.nu) * disc * special.j0(s * r / H)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                # K(s) < 2 (1+s) e^{-s}: nothing beyond s = 120 counts at 1e-40.
                val, _ = integrate.quad(f, 0, 120, limit=4000, epsabs=1e-15, epsrel=1e-12)
            self.cache[key] = self.F / (2 * math.pi) * val / H ** 2
        return self.cache[key]


def layer_errors(run):
    """max and RMS of |FEM - layer| / layer peak over the base nodes with
    r < 2H, for the sampled sigma_zz and for the reaction traction."""
    H = run["height"]
    faces = run["faces"]
    base = "bonded" if faces["base"] == "bonded" else "smooth"
    ref = LayerReference(H, base, run["nu"], run["load_radius"], run["force"])
    peak = ref(0.0)
    out = {"reference": f"{base} layer, disc a = {run['load_radius']}", "ref_peak": peak}
    for key, pts in (("sampled", run["base"]), ("traction", run["traction"])):
        near = [p for p in pts if math.hypot(p[0], p[1]) < 2 * H]
        diffs = [(p[2] - ref(math.hypot(p[0], p[1]))) / peak for p in near]
        out[key + "_max"] = max(abs(e) for e in diffs)
        out[key + "_rms"] = math.sqrt(sum(e * e for e in diffs) / len(diffs))
        axis = min(pts, key=lambda p: math.hypot(p[0], p[1]))
        out[key + "_axis"] = axis[2] / ref(math.hypot(axis[0], axis[1])) - 1
    return out


def errors(run, ref):
    peak = max(abs(v) for v in ref["szz"])
    diff = [a - b for a, b in zip(run["szz"], ref["szz"])]
    rms = math.sqrt(sum(e * e for e in diff) / len(diff)) / peak
    return rms, max(abs(e) for e in diff) / peak


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cvd", required=True)
    p.add_argument("--mpiexec", default="mpirun")
    p.add_argument("--mpiexec-flag", action="append", default=[],
                   help="a flag the launcher needs before -np (repeatable; the build passes "
                        "OpenMPI's --allow-run-as-root --oversubscribe to OpenMPI's launcher only)")
    p.add_argument("--out", default="bench_fem_out")
    p.add_argument("--study", default="layer,nu", help="comma list of layer, nu, size, formulation")
    p.add_argument("--n", type=int, default=70, help="box of the layer and nu studies (lattice constants)")
    p.add_argument("--ranks", type=int, default=2, help="MPI ranks of the layer study")
    p.add_argument("--sizes", default="7,28,70", help="size study: box sizes n")
    p.add_argument("--levels", type=int, default=2, help="size study: reference Q2 at level L; Q1 0..L, Q2 0..L-1")
    p.add_argument("--h-far", type=float, default=8.0)
    p.add_argument("--h-load", type=float, default=0.5)
    p.add_argument("--nu-sweep", default="0.3,0.45,0.49,0.499")
    p.add_argument("--formulation-nu", default="0.25,0.4,0.45,0.49,0.499",
                   help="formulation study: the nu values")
    p.add_argument("--formulation-cases", default="displacement:1,displacement:2,mixed:2",
                   help="formulation study: formulation:degree[:h_far:h_load] cases (mesh sizes default to the layer study's)")
    p.add_argument("--mpi", action="store_true", help="also time 1 rank against 2 on the layer study's box")
    args = p.parse_args()
    studies = set(s for s in args.study.split(",") if s)
    os.makedirs(args.out, exist_ok=True)
    rows = []
    goal_met = None

    def record(run, study, errs):
        row = {k: run[k] for k in ("n", "degree", "level", "nu", "mu", "ranks", "dofs", "iterations", "wall", "solve_total")}
        row["study"] = study
        row.update(errs)
        rows.append(row)

    if "layer" in studies:
        for mu in (1, 0):
            run = run_case(args, args.n, 2, 0, 0.3, ranks=args.ranks, mu=mu)
            e = layer_errors(run)
            record(run, "layer", {"max_error": e["sampled_max"], "rms_error": e["sampled_rms"],
                                  "traction_max_error": e["traction_max"], "axis_error": e["sampled_axis"]})
            print(f"layer  n={args.n} mu={mu} Q2 L0 nu=0.3 ranks={run['ranks']} dofs={run['dofs']} it={run['iterations']} "
                  f"wall={run['wall']:.1f}s | vs {e['reference']}: sampled s_zz max {e['sampled_max']:.2%} "
                  f"rms {e['sampled_rms']:.2%} axis {e['sampled_axis']:+.2%}; reaction traction max "
                  f"{e['traction_max']:.2%} axis {e['traction_axis']:+.2%}", flush=True)
            ok = e["sampled_max"] < 0.01 and run["wall"] < 60
            goal_met = ok if goal_met is None else goal_met and ok
        print(f"GOAL (100 d box within 1 % of the analytic layer in < 60 s wall on {args.ranks} ranks): "
              f"{'met' if goal_met else 'NOT met'}", flush=True)
        if args.mpi:
            one = run_case(args, args.n, 2, 0, 0.3, ranks=1, mu=1)
            two = run_case(args, args.n, 2, 0, 0.3, ranks=2, mu=1)
            m = max(abs(a - b) for a, b in zip(one["szz"], two["szz"])) / max(abs(v) for v in one["szz"])
            print(f"MPI n={args.n} Q2 L0: 1 rank {one['wall']:.2f} s (solve {one['solve_total']:.2f}), 2 ranks "
                  f"{two['wall']:.2f} s (solve {two['solve_total']:.2f}): speed-up {one['wall'] / two['wall']:.2f} "
                  f"(goal >= 1.6); base s_zz differ by {m:.1e} of the peak", flush=True)

    if "nu" in studies:
        for nu in [float(v) for v in args.nu_sweep.split(",") if v]:
            for degree in (1, 2):
                run = run_case(args, args.n, degree, 0, nu, ranks=args.ranks, mu=1)
                e = layer_errors(run)
                record(run, "nu", {"max_error": e["sampled_max"], "rms_error": e["sampled_rms"],
                                   "traction_max_error": e["traction_max"], "axis_error": e["sampled_axis"]})
                print(f"nu     n={args.n} Q{degree} nu={nu:<6} dofs={run['dofs']:8d} it={run['iterations']:5d} "
                      f"wall={run['wall']:6.1f}s | vs bonded layer: sampled max {e['sampled_max']:7.2%} "
                      f"axis {e['sampled_axis']:+7.2%}; traction max {e['traction_max']:7.2%}", flush=True)

    if "formulation" in studies:
        # Each formulation against the bonded layer with the same nu, on the
        # layer study's box; the error is that of the base peak (the node
        # nearest the axis) and the largest over r < 2H.
        for nu in [float(v) for v in args.formulation_nu.split(",") if v]:
            for case in [c for c in args.formulation_cases.split(",") if c]:
                parts = case.split(":")
                form, degree = parts[0], int(parts[1])
                h_far = float(parts[2]) if len(parts) > 2 else None
                h_load = float(parts[3]) if len(parts) > 3 else None
                run = run_case(args, args.n, degree, 0, nu, ranks=args.ranks, mu=1, formulation=form,
                               h_far=h_far, h_load=h_load)
                e = layer_errors(run)
                record(run, "formulation", {"formulation": run["formulation"], "elements": run["elements"],
                                            "h_far": h_far or args.h_far, "h_load": h_load or args.h_load,
                                            "max_error": e["sampled_max"], "rms_error": e["sampled_rms"],
                                            "traction_max_error": e["traction_max"], "axis_error": e["sampled_axis"],
                                            "traction_axis_error": e["traction_axis"]})
                print(f"formulation n={args.n} nu={nu:<6} {run['formulation']:>12} {run['elements']:>5} "
                      f"h={h_far or args.h_far}/{h_load or args.h_load} dofs={run['dofs']:8d} it={run['iterations']:5d} "
                      f"wall={run['wall']:6.1f}s solve={run['solve_total']:6.1f}s | vs bonded layer: peak "
                      f"{e['sampled_axis']:+7.2%} max {e['sampled_max']:7.2%}; traction peak {e['traction_axis']:+7.2%}",
                      flush=True)

    if "size" in studies:
        for n in [int(s) for s in args.sizes.split(",") if s]:
            ref = run_case(args, n, 2, args.levels, 0.3)
            print(f"reference n={n}: Q2 level {args.levels}, {ref['dofs']} DOFs, {ref['wall']:.1f} s", flush=True)
            for degree in (1, 2):
                for level in range(args.levels + (1 if degree == 1 else 0)):
                    run = run_case(args, n, degree, level, 0.3)
                    rms, mx = errors(run, ref)
                    record(run, "size", {"max_error": mx, "rms_error": rms})
                    print(f"size   n={n:3d} Q{degree} L{level} dofs={run['dofs']:9d} it={run['iterations']:4d} "
                          f"wall={run['wall']:7.2f}s rms={rms:.3e} max={mx:.3e} (vs Q2 L{args.levels})", flush=True)

    if not rows:
        return 0
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(os.path.join(args.out, "convergence.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 2, figsize=(11, 4.5))
        size_rows = [r for r in rows if r["study"] == "size"]
        for n in sorted(set(r["n"] for r in size_rows)):
            for degree in (1, 2):
                pts = [r for r in size_rows if r["n"] == n and r["degree"] == degree]
                ax[0].loglog([r["dofs"] for r in pts], [r["rms_error"] for r in pts], "o-", label=f"n={n} Q{degree}")
        for degree in (1, 2):
            pts = [r for r in rows if r["study"] == "nu" and r["degree"] == degree]
            if pts:
                ax[1].semilogy([0.5 - r["nu"] for r in pts], [r["max_error"] for r in pts], "o-", label=f"Q{degree}")
        ax[0].set_xlabel("DOFs"); ax[0].set_ylabel("base s_zz RMS error vs finest")
        ax[1].set_xlabel("0.5 - nu"); ax[1].set_xscale("log"); ax[1].set_ylabel("max error vs bonded layer (100 d)")
        for a in ax:
            a.grid(True, which="both", alpha=0.3)
            if a.get_legend_handles_labels()[0]:
                a.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "convergence.png"), dpi=120)
    except ImportError:
        pass
    print(f"wrote {os.path.join(args.out, 'convergence.csv')}")
    return 0 if goal_met in (None, True) else 1


if __name__ == "__main__":
    sys.exit(main())
