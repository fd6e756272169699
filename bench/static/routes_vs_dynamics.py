#!/usr/bin/env python3
"""Accuracy against time of the static routes (docs/static_routes.md).

For each box size and friction the packing is settled ONCE (`cvd dem
--keep-settled`, load 0): by damped dynamics with friction, by the auto
route's FIRE without (the frictionless dynamics settle takes ~15 minutes on
the 7 box and lands on the same state to 4e-15 d, tests/static/minimiser_test).
Every route's response to every force then starts from that same settled
state (`cvd dem --settled-from`), so the misfits measure the response alone:

  reference   damped dynamics relaxed to tolerances scaled with the load
              (dem.force_tol = 1e-8 F_app, dem.relax_ke_tol = 1e-20 F_app^2),
              the load applied at once as docs/model.md §5 says
  quasistatic the same with the load rising over load.ramp_steps steps
              (--ramp-steps, default 20000): the quasi-static path the static
              routes follow by construction. With friction the two differ
              (the sudden load overshoots and slips contacts); the reference
              row's l2_vs_quasistatic is that path dependence. Limit the
              forces that get one with --quasistatic-forces (it costs a
              reference response each).
  dynamics    the protocol as a scene runs it by default (force_tol 1e-6 mg,
              relax_ke_tol 1e-16 mgd): its misfit is the dynamics' noise floor
  linear, minimiser, auto   with the reference's tolerances

Each run is coarse-grained with `cvd cg`; the misfit is the relative L2 (and
max) of its base sigma_zz response map against the reference's (l2_misfit,
max_misfit) and against the quasi-static one's (l2_vs_quasistatic,
max_vs_quasistatic; nan where there is none). Settle time and response time
(summary.json settle_time_s / response_time_s) are reported separately.
Writes OUT/routes_vs_dynamics.csv and, with matplotlib (Debian's
/usr/bin/python3), OUT/routes_vs_dynamics.png (misfit against response wall
time, one panel per reference); the last lines printed are the table.
`cvd report DIR` shows both when the CSV is at DIR/bench/routes_vs_dynamics.csv
(or given with --routes).

The 20000-step ramp: on the 7 box (mu 1, 1 mg) ramps of 2e3 to 3e5 steps land
on the same base map to 5e-6 (the packing's slowest mode is ~1e3 steps), and
the relax after it takes fewer steps than after the sudden load.

  timeout 3h /usr/bin/python3 bench/static/routes_vs_dynamics.py --cvd build/bin/cvd \\
      --sizes 7 14 28 --mu 0 1 --forces 0.01 1 10 100 -o bench-routes

Timings on a loaded machine are noise: the script runs every route with one
thread and prints the load average at the start and the end.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import time

ROUTES = ("dynamics", "linear", "minimiser", "auto")
FIELDS = ["n", "mu", "force", "route", "settle_route", "settle_s", "response_s", "wall_s", "l2_misfit",
          "max_misfit", "methods", "fell_back", "l2_vs_quasistatic", "max_vs_quasistatic"]
NAN = float("nan")


def reusable(run_dir, scene, text, needs):
    """A run made before (--reuse): its scene text is the one this call would
    write and the files it produced are there."""
    if not os.path.exists(scene) or open(scene).read() != text:
        return False
    return all(os.path.exists(os.path.join(run_dir, f)) for f in needs)


def run(cmd):
    t0 = time.monotonic()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.monotonic() - t0


def base_map(run_dir):
    with open(os.path.join(run_dir, "cg", "base.csv")) as f:
        return [float(r["s_zz"]) for r in csv.DictReader(f)]


def misfit(a, b):
    if b is None:
        return NAN, NAN
    num = math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))
    den = math.sqrt(sum(y * y for y in b))
    mx = max(abs(x - y) for x, y in zip(a, b)) / max(abs(y) for y in b)
    return num / den, mx


def summary(run_dir):
    with open(os.path.join(run_dir, "dem", "summary.json")) as f:
        return json.load(f)


def methods(s):
    stages = s.get("route_stages", [])
    how = "; ".join(f"{st['stage']}: {st['method']}" for st in stages if not st["method"].startswith("taken from"))
    if s.get("route") == "linear":
        a = s["linear_response"]["active_set"]
        how = f"{a['solves']} solves, {a['opened']} opened, {a['slid']} slid"
    return how, any(st.get("fell_back_to_dynamics") for st in stages)


def scene_text(tag, n, mu, force, route, settle, response, ramp_steps=0):
    # Without a ramp the text is the one earlier versions wrote, so that
    # --reuse accepts their runs.
    ramp = [f"ramp_steps = {ramp_steps}"] if ramp_steps else []
    lines = [f'name = "{tag}"', "[box]", f"n = {n}", "[contact]", f"mu = {mu}", "[load]", f"force = {force}",
             *ramp, "[dem]", f'route = "{route}"', "threads = 1"]
    lines += [f"{k} = {v:.17g}" for k, v in {**settle, **response}.items()]
    lines += ["[cg]", "central_slice = false", "[output]", "vtk = false"]
    return "\n".join(lines) + "\n"


def settle_settings(mu):
    # Tight enough for the smallest load (its residual 1e-8 of 0.01 mg with
    # friction); FIRE without friction stops at ~5e-10 mg, hence 1e-8 there.
    return {"settle_ke_tol": 1e-24, "force_tol": 1e-10} if mu > 0 else {"settle_ke_tol": 1e-16, "force_tol": 1e-8}


def response_settings(force, reference, mu):
    if not reference:
        return {"force_tol": 1e-6, "relax_ke_tol": 1e-16}  # the protocol's defaults
    # No tighter than the settle: the FIRE-settled frictionless state holds
    # residual forces near 1e-8 mg, which no response relaxes further in
    # reasonable time (it only binds at mu = 0 below 1 mg; 1e-6 of 0.01 mg).
    force_tol = max(1e-8 * force, settle_settings(mu)["force_tol"])
    return {"force_tol": force_tol, "relax_ke_tol": 1e-20 * force * force}


def number(r, key):
    """A CSV cell as a float; nan for a missing or empty one."""
    try:
        return float(r.get(key, "nan"))
    except ValueError:
        return NAN


def chart(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    markers = {"dynamics": "D", "linear": "s", "minimiser": "o", "auto": "^"}
    # Against each reference the other one is drawn too: their distance is the path dependence.
    panels = [("l2_misfit", "the protocol reference (sudden load)", {**markers, "quasistatic": "*"})]
    if any(not math.isnan(number(r, "l2_vs_quasistatic")) for r in rows):
        panels.append(("l2_vs_quasistatic", "the quasi-static reference (ramped load)", {**markers, "reference": "P"}))
    forces = sorted({float(r["force"]) for r in rows})
    colours = dict(zip(forces, plt.cm.viridis([i / max(1, len(forces) - 1) for i in range(len(forces))])))
    fig, axes = plt.subplots(1, len(panels), figsize=(6.5 * len(panels), 4.8), sharey=True, squeeze=False)
    for ax, (key, against, shown) in zip(axes[0], panels):
        for r in rows:
            err = number(r, key)
            if r["route"] not in shown or math.isnan(err):
                continue
            f = float(r["force"])
            ax.loglog(max(float(r["response_s"]), 1e-3), max(err, 1e-9), shown[r["route"]], ms=7,
                      color=colours[f], mfc=colours[f] if float(r["mu"]) > 0 else "none")
        for route, m in shown.items():
            label = {"dynamics": "dynamics (default tol.)", "quasistatic": "quasi-static dynamics",
                     "reference": "protocol dynamics"}.get(route, route)
            ax.plot([], [], m, color="k", mfc="none", label=label)
        for f in forces:
            ax.plot([], [], "o", color=colours[f], label=f"F = {f:g} mg")
        ax.axhline(1e-3, color="grey", ls=":", label="1e-3 goal")
        ax.set_xlabel("response wall time [s] (1 thread; settle shared, not included)")
        ax.set_title(f"against {against}", fontsize=10)
        ax.legend(fontsize=7, ncol=2)
    axes[0][0].set_ylabel("rel. L2 misfit of the base map")
    sizes = sorted({int(r["n"]) for r in rows})
    fig.suptitle(f"static routes, boxes {', '.join(map(str, sizes))}: filled mu = 1, open mu = 0", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def table(rows):
    """Each route's cell: misfit against the protocol reference / against the
    quasi-static one (response time); `path` is the protocol reference's
    distance to the quasi-static one."""
    lines = ["| n | mu | F [mg] | settle [s] | reference [s] | quasi-static [s] | path | " + " | ".join(ROUTES) + " |",
             "|---|---|---|---|---|---|---|" + "---|" * len(ROUTES)]
    keys = sorted({(int(r["n"]), float(r["mu"]), float(r["force"])) for r in rows})

    def e(x):
        return "-" if math.isnan(x) else f"{x:.1e}"

    for n, mu, f in keys:
        sel = {r["route"]: r for r in rows if (int(r["n"]), float(r["mu"]), float(r["force"])) == (n, mu, f)}
        ref, qs = sel.get("reference"), sel.get("quasistatic")
        cells = []
        for route in ROUTES:
            r = sel.get(route)
            cells.append("-" if r is None else f"{e(number(r, 'l2_misfit'))} / {e(number(r, 'l2_vs_quasistatic'))}"
                         f" ({float(r['response_s']):.3g} s)"
                         + {"True": " fell back", "failed": " failed"}.get(str(r["fell_back"]), ""))
        settle = next(iter(sel.values()))["settle_s"]
        lines.append(f"| {n} | {mu:g} | {f:g} | {float(settle):.3g} | "
                     f"{'-' if ref is None else format(float(ref['response_s']), '.3g')} | "
                     f"{'-' if qs is None else format(float(qs['response_s']), '.3g')} | "
                     f"{'-' if ref is None else e(number(ref, 'l2_vs_quasistatic'))} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cvd", default="build/bin/cvd")
    p.add_argument("--sizes", type=int, nargs="+", default=[7])
    p.add_argument("--mu", type=float, nargs="+", default=[0.0, 1.0])
    p.add_argument("--forces", type=float, nargs="+", default=[0.01, 1, 10, 100])
    p.add_argument("--routes", nargs="+", default=list(ROUTES), choices=ROUTES)
    p.add_argument("--settle-route", choices=("dynamics", "auto"),
                   help="how each (box, mu) is settled (default: dynamics with friction up to the 14 box, auto "
                        "without friction or beyond: the 28 box's dynamics settle costs ~30 min of a core, FIRE 18 s)")
    p.add_argument("--ramp-steps", type=int, default=20000,
                   help="load.ramp_steps of the quasi-static reference (default 20000)")
    p.add_argument("--quasistatic-forces", type=float, nargs="*",
                   help="the forces that get a quasi-static reference (default: every force; none: no value)")
    p.add_argument("--reuse", action="store_true",
                   help="keep the settles and runs in OUT whose scene is unchanged (e.g. the expensive references), "
                        "whichever binary made them: delete a route's runs to make them again with another")
    p.add_argument("--collect", action="store_true",
                   help="run nothing: gather the runs already in OUT (as --reuse would keep them) into one CSV, "
                        "chart and table")
    p.add_argument("-o", "--out", default="bench-routes")
    a = p.parse_args()
    a.reuse = a.reuse or a.collect
    qs_forces = a.forces if a.quasistatic_forces is None else a.quasistatic_forces
    os.makedirs(a.out, exist_ok=True)
    csv_path = os.path.join(a.out, "routes_vs_dynamics.csv")
    print(f"load average at start: {os.getloadavg()}", flush=True)
    rows = []

    def save():
        with open(csv_path, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=FIELDS)
            w.writeheader()
            w.writerows(rows)

    for n in a.sizes:
        for mu in a.mu:
            settle_route = a.settle_route or ("dynamics" if mu > 0 and n <= 14 else "auto")
            settled = os.path.join(a.out, f"n{n}_mu{mu:g}_settle")
            settle = settle_settings(mu)
            scene = settled + ".toml"
            text = scene_text(os.path.basename(settled), n, mu, 0, settle_route, settle, {})
            # A new settle makes every response made from the old one stale.
            reuse = a.reuse and reusable(settled, scene, text, ["dem/settled.bin", "dem/summary.json"])
            if a.collect and not reuse:
                continue
            if not reuse:
                with open(scene, "w") as f:
                    f.write(text)
                subprocess.run(["rm", "-rf", settled], check=True)
                run([a.cvd, "dem", scene, "-o", settled, "--keep-settled"])
            settle_s = summary(settled)["settle_time_s"]
            print(f"n = {n}, mu = {mu:g}: settled by {settle_route} in {settle_s:.3g} s", flush=True)
            for force in a.forces:
                maps = {}  # the references' base maps, by route
                quasi = any(math.isclose(force, q) for q in qs_forces)
                ref_row = None
                for route in ("reference", *(("quasistatic",) if quasi else ()), *a.routes):
                    tag = f"n{n}_mu{mu:g}_F{force:g}_{route}"
                    d = os.path.join(a.out, tag)
                    reference = route in ("reference", "quasistatic")
                    text = scene_text(tag, n, mu, force, "dynamics" if reference else route, settle,
                                      response_settings(force, route != "dynamics", mu),
                                      a.ramp_steps if route == "quasistatic" else 0)
                    t_route = time.monotonic()
                    try:
                        if reuse and reusable(d, d + ".toml", text, ["dem/summary.json", "cg/base.csv"]):
                            wall = summary(d)["wall_time_s"]
                        elif a.collect:
                            if route == "reference":
                                break
                            continue
                        else:
                            with open(d + ".toml", "w") as f:
                                f.write(text)
                            subprocess.run(["rm", "-rf", d], check=True)
                            wall = run([a.cvd, "dem", d + ".toml", "-o", d, "--settled-from", settled])
                            run([a.cvd, "cg", d])
                    except subprocess.CalledProcessError as e:
                        print(f"{n:>3} {mu:>4g} {force:>7g} {route:>11} failed (exit {e.returncode})", flush=True)
                        if route == "reference":
                            break
                        # A failure is a result too: no misfit, its time, fell_back = "failed".
                        rows.append(dict(n=n, mu=mu, force=force, route=route, settle_route=settle_route,
                                         settle_s=settle_s, response_s=time.monotonic() - t_route, wall_s="nan",
                                         l2_misfit="nan", max_misfit="nan", methods=f"failed (exit {e.returncode})",
                                         fell_back="failed", l2_vs_quasistatic="nan", max_vs_quasistatic="nan"))
                        save()
                        continue
                    s = summary(d)
                    m = base_map(d)
                    if reference:
                        maps[route] = m
                    l2, mx = misfit(m, maps["reference"])
                    q2, qx = misfit(m, maps.get("quasistatic"))
                    how, fell_back = methods(s)
                    if route == "quasistatic":
                        how = f"load ramped over {a.ramp_steps} steps"
                    row = dict(n=n, mu=mu, force=force, route=route, settle_route=settle_route, settle_s=settle_s,
                               response_s=s["response_time_s"], wall_s=wall, l2_misfit=l2, max_misfit=mx,
                               methods=how, fell_back=fell_back, l2_vs_quasistatic=q2, max_vs_quasistatic=qx)
                    rows.append(row)
                    if route == "reference":
                        ref_row = row
                    elif route == "quasistatic":
                        # The path dependence: the protocol's sudden load against the quasi-static path.
                        ref_row["l2_vs_quasistatic"], ref_row["max_vs_quasistatic"] = l2, mx
                    print(f"{n:>3} {mu:>4g} {force:>7g} {route:>11} response {s['response_time_s']:>8.3f} s  "
                          f"L2 {l2:.3e} max {mx:.3e}  vs quasi-static L2 {q2:.3e}  {how}"
                          f"{' (fell back)' if fell_back else ''}", flush=True)
                    save()
    print(f"load average at end: {os.getloadavg()}")
    try:
        chart(rows, os.path.join(a.out, "routes_vs_dynamics.png"))
    except ImportError:
        print("matplotlib not available: no chart (use /usr/bin/python3)")
    print(f"wrote {csv_path}")
    print("each route: rel. L2 of the base map against the protocol reference / against the quasi-static one "
          "(response time); path: the protocol reference against the quasi-static one")
    print(table(rows))


if __name__ == "__main__":
    main()
