#!/usr/bin/python3
"""The auto route's FIRE settle of packings with vacancies against the damped
dynamics settle (docs/static_routes.md), on small boxes.

For each box (n lattice constants, layers, vacancy fraction, seed, mu) it runs
`cvd dem` twice, `dem.route = "auto"` and `"dynamics"`, both with a FIRE
response, and compares the base-force response (final - initial) as a radial
profile in rings of 0.5 d around the load axis: the largest difference over
the largest value. The same distance between two seeds of one box, both
settled by dynamics, is the scale of the disorder. Prints one line per box and
writes OUT/vacancy_settles.csv.

    /usr/bin/python3 bench/static/vacancy_settles.py --cvd build/bin/cvd -o OUT \
        [--n 4 6] [--layers 6 10] [--fractions 0.05 0.1] [--seeds 1 2 3] [--mu 0 1]
"""
import argparse
import csv
import itertools
import json
import os
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
from cvd_io.snapshot import read_snapshot  # noqa: E402

SCENE = """name = "{name}"
[box]
n = {n}
layers = {layers}
vacancy_fraction = {fraction}
vacancy_seed = {seed}
[contact]
mu = {mu}
[load]
force = 1.0
[dem]
route = "{route}"
threads = 1
max_steps = 4000000
[output]
vtk = false
"""

RINGS = np.arange(0, 8.5, 0.5)


def base_profile(run):
    """The base-force response summed over rings of RINGS around the axis."""
    profile = np.zeros(len(RINGS) - 1)
    for name, sign in (("final", 1), ("initial", -1)):
        s = read_snapshot(os.path.join(run, "dem", name + ".snap"), verify=False)
        base = s.wall == 0
        r = np.hypot(s.wall_point[base][:, 0], s.wall_point[base][:, 1])
        profile += sign * np.histogram(r, RINGS, weights=-s.wall_force[base][:, 2])[0]
    return profile


def distance(a, b):
    return float(np.abs(a - b).max() / np.abs(a).max())


def run_dem(cvd, out, box, route):
    name = "n{n}_l{layers}_f{fraction}_s{seed}_mu{mu}_{route}".format(route=route, **box)
    scene = os.path.join(out, name + ".toml")
    with open(scene, "w") as f:
        f.write(SCENE.format(name=name, route=route, **box))
    t0 = time.monotonic()
    r = subprocess.run([cvd, "dem", scene, "-o", os.path.join(out, name)], capture_output=True, text=True)
    seconds = time.monotonic() - t0
    if r.returncode != 0:
        return None, seconds, r.stderr.strip().splitlines()[-1] if r.stderr.strip() else "failed"
    summary = json.load(open(os.path.join(out, name, "dem", "summary.json")))
    return os.path.join(out, name), seconds, summary


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cvd", required=True)
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--n", type=int, nargs="+", default=[4, 6])
    ap.add_argument("--layers", type=int, nargs="+", default=[6, 10])
    ap.add_argument("--fractions", type=float, nargs="+", default=[0.05, 0.1])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--mu", type=float, nargs="+", default=[0, 1])
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows, profiles = [], {}
    for mu, n, layers, fraction, seed in itertools.product(a.mu, a.n, a.layers, a.fractions, a.seeds):
        box = dict(n=n, layers=layers, fraction=fraction, seed=seed, mu=mu)
        fire_dir, fire_s, fire = run_dem(a.cvd, a.out, box, "auto")
        dyn_dir, dyn_s, dyn = run_dem(a.cvd, a.out, box, "dynamics")
        row = dict(box, auto_seconds=round(fire_s, 2), dynamics_seconds=round(dyn_s, 2))
        if isinstance(fire, dict):
            settle = fire["route_stages"][0]
            row.update(auto_settle=settle["method"], fire_steps=settle["iterations"], rounds=settle["rounds"])
        else:
            row.update(auto_settle="failed: " + fire)
        if isinstance(dyn, dict):
            row.update(dynamics_settle_steps=dyn["settle"]["steps"])
            profiles[(mu, n, layers, fraction, seed)] = base_profile(dyn_dir)
        else:
            row.update(dynamics_settle_steps="failed: " + dyn)
        if isinstance(fire, dict) and isinstance(dyn, dict) and fire["route_stages"][0]["method"] != "dynamics":
            row["fire_vs_dynamics"] = round(distance(profiles[(mu, n, layers, fraction, seed)], base_profile(fire_dir)), 6)
        rows.append(row)
        print(" ".join(f"{k}={v}" for k, v in row.items()), flush=True)
    columns = list(dict.fromkeys(k for r in rows for k in r))
    with open(os.path.join(a.out, "vacancy_settles.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        w.writerows(rows)
    # The scale of the disorder: two seeds of one box, both settled by dynamics.
    seeds = []
    for (mu, n, layers, fraction, s1), (mu2, n2, l2, f2, s2) in itertools.combinations(sorted(profiles), 2):
        if (mu, n, layers, fraction) == (mu2, n2, l2, f2):
            seeds.append(distance(profiles[(mu, n, layers, fraction, s1)], profiles[(mu2, n2, l2, f2, s2)]))
    for mu in a.mu:
        d = [r["fire_vs_dynamics"] for r in rows if r["mu"] == mu and "fire_vs_dynamics" in r]
        if d:
            print(f"mu = {mu:g}: FIRE against dynamics over {len(d)} boxes: median {np.median(d):.3g}, "
                  f"largest {max(d):.3g}, {sum(x < 1e-3 for x in d)} below 1e-3")
    if seeds:
        print(f"seed against seed (dynamics, same box): {len(seeds)} pairs, median {np.median(seeds):.3g}, "
              f"smallest {min(seeds):.3g}")


if __name__ == "__main__":
    main()
