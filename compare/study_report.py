"""cvd study: DIR/study.json (a sweep of one scene key) -> DIR/study.html.

One self-contained page: each per-run metric (F_B/F_app, width, width ratio,
dip, misfit against the like Boussinesq) against the swept value for the DEM
and each FEM variant, the DEM base profiles overlaid scaled by their maximum,
and the table of the runs. A force sweep (load.force) also gets F_B/F_app
against F_app with the linear regime of each source marked. A seed ensemble
(study.json "ensembles") gets per value the mean of each metric with its
standard deviation as error bars, the mean DEM profiles with their spread,
and a table of every misfit's mean, sd and standard error (n stated). Run as
`python3 study_report.py DIR OUT` by `cvd study`.
"""
import html
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import cvd_io  # noqa: E402  (python/cvd_io, written beside this script by cvd)
from cvd_io.pages import fmt, png  # noqa: E402
from cvd_io import pages  # noqa: E402

DIR, OUT = sys.argv[1], sys.argv[2]
S = cvd_io.read_json(os.path.join(DIR, "study.json"))
LABELS = {"dem": "DEM (coarse-grained)", "fem": "FEM", "fem_lattice": "FEM cubic (lattice)",
          "fem_fitted": "FEM isotropic (fitted nu)"}
COLOURS = {"dem": "k", "fem": "tab:blue", "fem_lattice": "tab:green", "fem_fitted": "tab:orange"}


runs = S.get("runs", [])
SWEEP = S.get("sweep", "load.force")
RUN_KEYS = ("dir", "force", "value", "metrics", "profile", "seconds", "dem_route_reason", "verdict", "seed",
            "reused_from")
ENSEMBLES = S.get("ensembles", [])


images = []
if SWEEP == "load.force":
    sources = sorted({k for r in runs for k in r if k not in RUN_KEYS}, key=lambda k: (k != "dem", k))
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for src in sources:
        pts = [(r["force"], r[src]) for r in runs if src in r]
        if not pts:
            continue
        f, ratio = zip(*pts)
        c = COLOURS.get(src, None)
        ax.plot(f, ratio, marker="o", color=c, label=LABELS.get(src, src))
        pages.mark_linear_regime(ax, S.get("linear_regime", {}).get(src), c)
    ax.set_xscale("log")
    ax.set_xlabel("F_app [mg]")
    ax.set_ylabel("F_B / F_app")
    ax.set_title("force sweep: shaded, the linear regime (F_B/F_app within 1 + {})".format(fmt(S.get("tolerance"))),
                 fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    images.append(("F_B/F_app against F_app", png(fig)))


# The swept value on the x axis: numbers as they are, anything else by its index.
values = [r.get("value") for r in runs]
numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
xs = values if numeric else list(range(len(values)))
metric_sources = sorted({k for r in runs for k in r.get("metrics", {})}, key=lambda k: (k != "dem", k))


def like_misfit(m):
    mis = m.get("misfit", {})
    return (mis.get("boussinesq_cg") or mis.get("boussinesq") or {}).get("relative_l2")


METRICS = [("F_B / F_app", lambda m: m.get("fitted_force_over_applied")),
           ("width (FWHM) [d]", lambda m: m.get("fwhm")),
           ("width ratio (to Boussinesq)", lambda m: m.get("width_ratio") if m.get("width_ratio") is not None
            else m.get("width_ratio_formula")),
           ("central dip", lambda m: m.get("dip")),
           ("misfit to Boussinesq (rel. L2)", like_misfit)]


def metric_panels(items, xs, values, numeric, value_of, draw):
    """One panel per metric against the swept value: for each source, the
    points (x, value_of(get(item's metrics))) that are not None, drawn by
    draw(ax, points, colour, label). items: study.json's runs or ensembles."""
    fig, axes = plt.subplots(1, len(METRICS), figsize=(3.0 * len(METRICS), 3.0))
    for ax, (label, get) in zip(axes, METRICS):
        for src in metric_sources:
            pts = [(x, value_of(get(it["metrics"][src]))) for x, it in zip(xs, items) if src in it.get("metrics", {})]
            pts = [(x, v) for x, v in pts if v is not None]
            if pts:
                draw(ax, pts, COLOURS.get(src), LABELS.get(src, src))
        if not numeric:
            ax.set_xticks(xs)
            ax.set_xticklabels([str(v) for v in values], fontsize=7)
        ax.set_xlabel(SWEEP, fontsize=8)
        ax.set_title(label, fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return fig


if runs and metric_sources:
    fig = metric_panels(runs, xs, values, numeric, lambda v: v,
                        lambda ax, pts, c, label: ax.plot(*zip(*pts), marker="o", color=c, label=label))
    images.append(("metrics against " + SWEEP, png(fig)))

    # Base profiles of the DEM, each scaled by its own maximum (the friction sweep's view).
    curves = []
    for k, r in enumerate(runs):
        scaled = pages.scaled_profile(os.path.join(DIR, r["profile"])) if r.get("profile") else None
        if scaled:
            curves.append((*scaled, f"{SWEEP} = {values[k]}"))
    fig = pages.scaled_profiles_figure(curves, "DEM base profiles scaled by their maximum")
    images.append(("DEM profiles scaled by their maximum", png(fig)))


def spread(v):
    """An ensemble's {mean, sd, sem, n}, or None."""
    return v if isinstance(v, dict) and "mean" in v else None


ens_section = ""
if ENSEMBLES and metric_sources:
    evalues = [e.get("value") for e in ENSEMBLES]
    enumeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in evalues)
    exs = evalues if enumeric else list(range(len(evalues)))
    n = ENSEMBLES[0].get("n")
    fig = metric_panels(ENSEMBLES, exs, evalues, enumeric, spread,
                        lambda ax, pts, c, label: ax.errorbar(
                            [x for x, _ in pts], [v["mean"] for _, v in pts], yerr=[v["sd"] for _, v in pts],
                            marker="o", capsize=3, color=c, label=label))
    images.append((f"ensemble means against {SWEEP} (error bars: standard deviation over {n} seeds)", png(fig)))

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    cmap = plt.get_cmap("viridis")
    for k, e in enumerate(ENSEMBLES):
        path = os.path.join(DIR, e.get("profile_mean", ""))
        if not e.get("profile_mean") or not os.path.isfile(path):
            continue
        table = cvd_io.read_csv(path)
        rr, mm, sd = table["r"].tolist(), table["mean"].tolist(), table["sd"].tolist()
        top = max((abs(v) for v in mm), default=0.0)
        if top > 0:
            c = cmap(k / max(1, len(ENSEMBLES) - 1))
            ax.plot(rr, [v / top for v in mm], color=c, label=f"{SWEEP} = {evalues[k]}")
            ax.fill_between(rr, [(v - d) / top for v, d in zip(mm, sd)], [(v + d) / top for v, d in zip(mm, sd)],
                            color=c, alpha=0.15)
    ax.set_xlabel("r [d]")
    ax.set_ylabel("mean profile / its maximum")
    ax.set_title(f"DEM base profiles, mean over {n} seeds (band: standard deviation)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    images.append(("ensemble mean DEM profiles", png(fig)))

    def cell(v):
        v = spread(v)
        return "<td>–</td>" if v is None else "<td>{} ± {} (sem {}, n = {})</td>".format(
            fmt(v["mean"]), fmt(v["sd"], 2), fmt(v["sem"], 2), v["n"])

    erows = ""
    for e in ENSEMBLES:
        for src in metric_sources:
            m = e.get("metrics", {}).get(src)
            if not m:
                continue
            for mname, mis in sorted((m.get("misfit") or {}).items()):
                for measure, v in sorted(mis.items()):
                    erows += "<tr><td>{}</td><td>{}</td><td>{} ({})</td>{}</tr>".format(
                        fmt(e.get("value")), html.escape(LABELS.get(src, src)), html.escape(mname),
                        html.escape(measure), cell(v))
    ens_section = ("<h2>Seed ensembles</h2><p>Each value ran once per seed ({} seeds: {}; seed keys {}). "
                   "Mean ± standard deviation, the standard error of the mean and n.</p>"
                   "<table><tr><th>{}</th><th>source</th><th>misfit</th><th>mean ± sd</th></tr>{}</table>").format(
        n, ", ".join(str(x) for x in ENSEMBLES[0].get("seeds", [])),
        ", ".join(html.escape(k) for k in ENSEMBLES[0].get("seed_keys", [])), html.escape(SWEEP), erows)

mhead = "<tr><th>{}</th><th>run</th><th>source</th>{}</tr>".format(
    html.escape(SWEEP), "".join(f"<th>{html.escape(label)}</th>" for label, _ in METRICS) + "<th>shape</th>")
mbody = "".join("<tr><td>{}</td><td>{}</td><td>{}</td>{}<td>{}</td></tr>".format(
    fmt(r.get("value")), html.escape(os.path.relpath(r["dir"], DIR) if "seed" in r else os.path.basename(r["dir"])),
    html.escape(LABELS.get(src, src)),
    "".join(f"<td>{fmt(get(r['metrics'][src]))}</td>" for _, get in METRICS),
    fmt(r["metrics"][src].get("shape_class")))
    for r in runs for src in metric_sources if src in r.get("metrics", {}))
lin_rows = ""
if SWEEP == "load.force":
    for src in sources:
        lin_rows += "<tr><td>{}</td><td>{}</td></tr>".format(
            html.escape(LABELS.get(src, src)), pages.linear_regime_text(S.get("linear_regime", {}).get(src)))
# Each run's verdict (docs/model.md §10), first.
verdict_rows = "".join("<tr><td>{}</td><td>{}</td><td>{}</td></tr>".format(
    fmt(r.get("value", r.get("force"))), html.escape(os.path.basename(r["dir"])),
    html.escape(r["verdict"]["text"]) if r.get("verdict") else "no verdict recorded") for r in runs)
verdicts = "<h2>Verdicts</h2><table><tr><th>{}</th><th>run</th><th>verdict</th></tr>{}</table>".format(
    html.escape(SWEEP), verdict_rows)
imgs = verdicts + "".join(f"<h2>{html.escape(t)}</h2><img alt='{html.escape(t)}' src='{i}'>" for t, i in images)
lin_section = "<h2>Linear regime</h2><p>{}.</p><table>{}</table>".format(
    html.escape(S.get("definition", "")), lin_rows) if SWEEP == "load.force" else ""
page = ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>cvd study: {name}</title>"
        "<style>{style}</style></head>"
        "<body><h1>cvd study: {name}</h1><p>Sweep of {sweep} over one scene (DEM route: {route}). F_B is the "
        "Boussinesq force fitted to each run's map, the width the profile's full width at half maximum, the dip "
        "the central dip of a two-peak profile (docs/model.md §8).</p>{imgs}{lin}{ens}"
        "<h2>Runs</h2><table>{mhead}{mbody}</table></body></html>").format(
    style=pages.STUDY_PAGE_STYLE, name=html.escape(str(S.get("scene", ""))), sweep=html.escape(SWEEP), route=html.escape(str(S.get("route", ""))),
    imgs=imgs, lin=lin_section, ens=ens_section, mhead=mhead, mbody=mbody)
pages.write_page(OUT, page)
