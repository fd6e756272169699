#!/usr/bin/env python3
"""Accuracy against time of the static routes (issue 7).

For each box size, friction and force, runs `cvd dem` with the damped-dynamics
route (the reference) and with each static route (linear, minimiser, auto) on
the same scene, coarse-grains every run with `cvd cg`, and prints the relative
L2 and max misfit of each route's base sigma_zz response map against the
dynamics one, with the wall time of each route and its ratio to the dynamics
run of the same scene (the peer, timed in the same run of this script).
Writes routes.csv and, with matplotlib (Debian's /usr/bin/python3), routes.png:
misfit against wall time, one marker per route, one colour per force.

  /usr/bin/python3 bench/static/routes_vs_dynamics.py --cvd build/bin/cvd --sizes 7 \\
      --mu 0 1 --forces 0.01 1 10 100 -o bench-routes

Timings on a loaded machine are noise: read the ratios, and say the load
(the script prints the load average at the start and the end).
"""
import argparse
import csv
import json
import math
import os
import subprocess
import time

ROUTES = ("dynamics", "linear", "minimiser", "auto")


def run(cmd):
    t0 = time.monotonic()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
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


def methods(summary_path):
    with open(summary_path) as f:
        s = json.load(f)
    stages = s.get("route_stages", [])
    fell_back = any(st.get("fell_back_to_dynamics") for st in stages)
    return "; ".join(f"{st['stage']}: {st['method']}" for st in stages), fell_back


def chart(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    markers = {"linear": "s", "minimiser": "o", "auto": "^"}
    forces = sorted({r["force"] for r in rows})
    colours = dict(zip(forces, plt.cm.viridis([i / max(1, len(forces) - 1) for i in range(len(forces))])))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for r in rows:
        if r["route"] == "dynamics":
            continue
        filled = r["mu"] > 0
        ax.loglog(r["time_ratio"], max(r["l2_misfit"], 1e-12), markers[r["route"]], ms=7,
                  color=colours[r["force"]], mfc=colours[r["force"]] if filled else "none")
    for route, m in markers.items():
        ax.plot([], [], m, color="k", mfc="none", label=route)
    for f in forces:
        ax.plot([], [], "o", color=colours[f], label=f"F = {f:g} mg")
    ax.axhline(1e-3, color="grey", ls=":", label="1e-3 goal")
    ax.set_xlabel("wall time / damped-dynamics wall time (same scene, same run)")
    ax.set_ylabel("rel. L2 misfit of the base map vs dynamics")
    ax.set_title("static routes: filled mu = 1, open mu = 0", fontsize=10)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cvd", default="build/bin/cvd")
    p.add_argument("--sizes", type=int, nargs="+", default=[7])
    p.add_argument("--mu", type=float, nargs="+", default=[0.0, 1.0])
    p.add_argument("--forces", type=float, nargs="+", default=[0.01, 1, 10, 100])
    p.add_argument("--routes", nargs="+", default=list(ROUTES[1:]), choices=ROUTES[1:])
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--reuse", action="store_true",
                   help="reuse the dynamics references already in the output folder (timed when they ran)")
    p.add_argument("-o", "--out", default="bench-routes")
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    print(f"load average at start: {os.getloadavg()}")
    rows = []
    print(f"{'n':>3} {'mu':>4} {'F':>7} {'route':>10} {'t[s]':>8} {'t/t_dyn':>8} {'L2 misfit':>10} "
          f"{'max misfit':>10}  methods")
    for n in a.sizes:
        for mu in a.mu:
            for force in a.forces:
                maps, times = {}, {}
                for route in ("dynamics", *a.routes):
                    tag = f"n{n}_mu{mu:g}_F{force:g}_{route}"
                    scene = os.path.join(a.out, tag + ".toml")
                    with open(scene, "w") as f:
                        f.write(f"name = \"{tag}\"\n[box]\nn = {n}\n[contact]\nmu = {mu}\n[load]\nforce = {force}\n"
                                f"[dem]\nroute = \"{route}\"\nthreads = {a.threads}\n[cg]\ncentral_slice = false\n"
                                "[output]\nvtk = false\n")
                    d = os.path.join(a.out, tag)
                    if route == "dynamics" and a.reuse and os.path.exists(os.path.join(d, "cg", "base.csv")):
                        # The reference of an earlier run of this script (its wall time as recorded then).
                        timing = os.path.join(d, "bench_wall_s")
                        times[route] = float(open(timing).read()) if os.path.exists(timing) else \
                            json.load(open(os.path.join(d, "dem", "summary.json")))["wall_time_s"]
                    else:
                        subprocess.run(["rm", "-rf", d], check=True)
                        try:
                            times[route] = run([a.cvd, "dem", scene, "-o", d])
                        except subprocess.CalledProcessError as e:
                            print(f"{n:>3} {mu:>4g} {force:>7g} {route:>10} failed (exit {e.returncode})", flush=True)
                            continue
                        with open(os.path.join(d, "bench_wall_s"), "w") as f:
                            f.write(f"{times[route]}\n")
                        run([a.cvd, "cg", d])
                    maps[route] = base_map(os.path.join(d, "cg", "base.csv"))
                    how, fell_back = methods(os.path.join(d, "dem", "summary.json"))
                    if "dynamics" not in maps:
                        break
                    l2, mx = misfit(maps[route], maps["dynamics"]) if route != "dynamics" else (0.0, 0.0)
                    row = dict(n=n, mu=mu, force=force, route=route, wall_s=times[route],
                               time_ratio=times[route] / times["dynamics"], l2_misfit=l2, max_misfit=mx,
                               methods=how, fell_back=fell_back)
                    rows.append(row)
                    print(f"{n:>3} {mu:>4g} {force:>7g} {route:>10} {row['wall_s']:>8.2f} {row['time_ratio']:>8.3f} "
                          f"{l2:>10.3e} {mx:>10.3e}  {how}{' (fell back)' if fell_back else ''}", flush=True)
                    with open(os.path.join(a.out, "routes.csv"), "w", newline="") as f:
                        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
                        w.writeheader()
                        w.writerows(rows)
    print(f"load average at end: {os.getloadavg()}")
    try:
        chart(rows, os.path.join(a.out, "routes.png"))
    except ImportError:
        print("matplotlib not available: no chart (use /usr/bin/python3)")


if __name__ == "__main__":
    main()
