#!/usr/bin/python3
"""The tables of docs/results.md from one run of a list of studies.

    /usr/bin/python3 bench/compare/study_tables.py DIR > tables.md

DIR is the output of `cvd study LIST -o DIR` (scenes/studies/reference.toml
for the reference study). Read: DIR/validity.json (the rows and verdicts,
docs/comparison.md "The validity map"), each run's compare/metrics.json (the
DEM base-force map's integral and its four-fold amplitude A4) and each study's study.json (the stages' seconds,
time per stage). Written: the verdict map over box side and friction (the
box.n sweeps), the counts per class, the time per study, and per study one
table with a line per run.
"""
import json
import os
import sys


def read_json(path):
    with open(path) as f:
        return json.load(f)


def percent(x):
    """A misfit as the results document writes it: three digits, or '-'."""
    return "-" if x is None else f"{100 * x:.3g}%"


def number(x, digits=3):
    return "-" if x is None else f"{x:.{digits}g}"


# The continua of the verdicts' misfits, in the order of the table's columns.
CONTINUA = [("boussinesq", "Boussinesq"), ("layer", "layer"), ("fem", "FEM"),
            ("fem_lattice", "FEM lattice"), ("fem_fitted", "FEM fitted nu")]


def run_seconds(study_dir):
    """Seconds of each run's stages (study.json `runs[].seconds`), by run directory name."""
    path = os.path.join(study_dir, "study.json")
    if not os.path.exists(path):
        return {}, {}
    study = read_json(path)
    per_run = {os.path.basename(r["dir"]): sum(r.get("seconds", {}).values()) for r in study["runs"]}
    return per_run, study.get("seconds", {})


def base_force_dem(root, row):
    """The DEM's base-force numbers of the run's compare/metrics.json (docs/comparison.md)."""
    try:
        return read_json(os.path.join(root, row["run"], "compare", "metrics.json"))["base_force"]["sources"]["dem"]
    except (OSError, KeyError):
        return {}


def verdict_cell(row, labels):
    v = row.get("verdict")
    if not v:
        return "no verdict"
    best = v["best"]
    return f"{v['class']} ({labels.get(best['continuum'], best['continuum'])} at {percent(best['misfit'])})"


def verdict_map(rows, labels):
    """Box side against friction over the box.n sweeps of square boxes."""
    cells = {}
    for r in rows:
        if r["sweep"] != "box.n" or r["box"]["nx"] != r["box"]["ny"]:
            continue
        cells.setdefault(round(r["box"]["lx"], 1), {})[r["mu"]] = verdict_cell(r, labels)
    mus = sorted({mu for c in cells.values() for mu in c})
    out = ["| L [d] | " + " | ".join(f"mu = {mu:g}" for mu in mus) + " |",
           "|---|" + "---|" * len(mus)]
    for side in sorted(cells):
        out.append(f"| {side} | " + " | ".join(cells[side].get(mu, "not run") for mu in mus) + " |")
    return out


def study_table(root, rows, seconds):
    head = ("| run | L_x x L_y [d] | layers | mu | F [mg] | particles | F_B/F | width ratio | shape (dip) | A4 | "
            + " | ".join(name for _, name in CONTINUA) + " | verdict | seconds |")
    out = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        b = r["box"]
        misfits = (r.get("verdict") or {}).get("misfits", {})
        dem = base_force_dem(root, r)
        dip = r.get("dip")
        shape = f"{r.get('shape_class')} ({number(dip, 2)})"
        cells = [os.path.basename(r["run"]), f"{b['lx']:.1f} x {b['ly']:.1f}", str(b["layers"]), f"{r['mu']:g}",
                 f"{r['force']:g}", str(r["particles"]), number(dem.get("integral_over_applied")), number(r.get("width_ratio")),
                 shape, number(dem.get("anisotropy", {}).get("amplitude"), 2)]
        cells += [percent(misfits.get(key)) for key, _ in CONTINUA]
        cells += [(r.get("verdict") or {}).get("class", "no verdict"),
                  number(seconds.get(os.path.basename(r["run"])), 3)]
        out.append("| " + " | ".join(cells) + " |")
    return out


def main(root):
    validity = read_json(os.path.join(root, "validity.json"))
    labels = validity["continuum_labels"]
    rows = validity["rows"]
    print("## The verdict map\n")
    print("\n".join(verdict_map(rows, labels)))
    print("\nRuns per verdict class: " + ", ".join(f"{k} {v}" for k, v in sorted(validity["counts"].items())) + "\n")
    print("## Time per study\n")
    print("| study | runs | dem | cg | fem (all solids) | compare | total [s] |\n|---|---|---|---|---|---|---|")
    tables = []
    total = 0.0
    for study in validity["studies"]:
        stem = study["study"]
        study_rows = [r for r in rows if r["study"] == stem]
        per_run, stages = run_seconds(os.path.join(root, stem))
        fem = sum(v for k, v in stages.items() if k.startswith("fem"))
        study_total = sum(stages.values())
        total += study_total
        print(f"| {stem} | {len(study_rows)} | {stages.get('dem', 0):.0f} | {stages.get('cg', 0):.0f} | {fem:.0f} | "
              f"{stages.get('compare', 0):.0f} | {study_total:.0f} |")
        tables.append((stem, study_table(root, study_rows, per_run)))
    print(f"| all | {len(rows)} | | | | | {total:.0f} ({total / 3600:.2f} h) |\n")
    print("## The rows, run by run\n")
    for stem, table in tables:
        print(f"### {stem}\n")
        print("\n".join(table) + "\n")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: study_tables.py DIR   (DIR: the output of cvd study LIST -o DIR)")
    main(sys.argv[1])
