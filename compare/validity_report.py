"""cvd study over a list of studies: DIR/validity.json -> DIR/validity.html.

One self-contained page (docs/comparison.md, "The validity map"): the
verdict of every run (its compare/metrics.json `verdict`) in a table with
the counts per verdict class, then the charts: the DEM's misfit against each
continuum against the box side for each friction (box.n sweeps), F_B/F_app
against F (force sweeps, linear regime shaded), the shape class and the
four-fold amplitude against the box side (box.n sweeps), the friction
sweep's base profiles scaled by their maximum (contact.mu sweeps) and the
verdict classes over (L, mu). A chart without data says so. Run as
`python3 validity_report.py DIR OUT` by `cvd study`.
"""
import html
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

import cvd_io  # noqa: E402  (python/cvd_io, written beside this script by cvd)
from cvd_io import pages  # noqa: E402
from cvd_io.pages import png  # noqa: E402

DIR, OUT = sys.argv[1], sys.argv[2]
V = cvd_io.read_json(os.path.join(DIR, "validity.json"))
ROWS = V.get("rows", [])
STUDIES = V.get("studies", [])
# The continua of the verdicts' misfits in a fixed order (for their colours)
# and the names cvd reports them by (compare/verdict.cpp continuum_label).
CONTINUA = ["boussinesq", "layer", "fem", "fem_lattice", "fem_fitted", "fitted_isotropic", "fitted_cubic"]
LABELS = V.get("continuum_labels", {})
CLASS_COLOURS = {"isotropic": "tab:green", "anisotropic": "tab:blue", "approximate": "tab:orange",
                 "none": "tab:red", "no verdict": "0.6"}
SHAPES = ["one-peak", "two-peak", "four-fold"]
NO_VERDICT = "no verdict recorded"


def fmt(v, digits=4):
    """As the study pages show values, but integers whole and booleans in lower case."""
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, int):
        return str(v)
    return pages.fmt(v, digits)


def continuum_colour(name):
    """The same colour for a continuum in every panel."""
    return plt.get_cmap("tab10")(CONTINUA.index(name) if name in CONTINUA else len(CONTINUA))


def plural(n, one, many):
    return f"{n} {one if n == 1 else many}"


def number(v):
    return v if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def verdict_class(row):
    v = row.get("verdict")
    return v.get("class", "no verdict") if isinstance(v, dict) else "no verdict"


def side(row):
    return number((row.get("box") or {}).get("lx"))


def side_axis(ax):
    """A log axis of box sides with plain numbers at the reference study's sides."""
    ax.set_xscale("log")
    ax.set_xticks([10, 12, 15, 20, 30, 40, 60, 100])
    ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())


sections = []  # (title, image data or None, note)


def chart(title, fig, note=""):
    sections.append((title, png(fig), note))


def absent(title, why):
    sections.append((title, None, why))


mus = sorted({row["mu"] for row in ROWS if number(row.get("mu")) is not None})
mu_colour = {mu: plt.get_cmap("coolwarm")(k / max(1, len(mus) - 1)) for k, mu in enumerate(mus)}
size_rows = [r for r in ROWS if r.get("sweep") == "box.n" and side(r) is not None]

# 1. Misfit of the DEM against each continuum against L, one panel per friction.
title = "misfit of the DEM against each continuum against the box side L (box.n sweeps)"
with_misfits = [r for r in size_rows if isinstance(r.get("verdict"), dict) and r["verdict"].get("misfits")]
if with_misfits:
    panel_mus = sorted({r["mu"] for r in with_misfits})
    fig, axes = plt.subplots(1, len(panel_mus), figsize=(5.0 * len(panel_mus), 3.6), squeeze=False)
    for ax, mu in zip(axes[0], panel_mus):
        rows = sorted((r for r in with_misfits if r["mu"] == mu), key=side)
        names = sorted({c for r in rows for c in r["verdict"]["misfits"]},
                       key=lambda c: CONTINUA.index(c) if c in CONTINUA else len(CONTINUA))
        for c in names:
            pts = [(side(r), r["verdict"]["misfits"][c]) for r in rows if number(r["verdict"]["misfits"].get(c))]
            if pts:
                ax.plot(*zip(*pts), marker="o", color=continuum_colour(c), label=LABELS.get(c, c))
        v = rows[0]["verdict"]
        for key, style in (("within", "--"), ("fails", ":")):
            if number(v.get(key)) is not None:
                ax.axhline(v[key], color="k", ls=style, lw=0.8)
        side_axis(ax)
        ax.set_yscale("log")
        ax.set_xlabel("L = box side lx [d]")
        ax.set_ylabel("relative L2 misfit")
        ax.set_title(f"mu = {fmt(mu)} (dashed: within, dotted: fails)", fontsize=9)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.tight_layout()
    chart(title, fig, html.escape(with_misfits[0]["verdict"].get("measure", "")))
else:
    absent(title, "No run of a box.n sweep with a recorded verdict: no misfits to draw.")

# 2. F_B/F_app against F, one line per force sweep, its DEM linear regime shaded.
title = "F_B/F_app of the DEM against the applied force F (force sweeps)"
force_studies = [s for s in STUDIES if s.get("sweep") == "load.force"]
force_lines = []
for s in force_studies:
    pts = sorted((r["force"], r["fb_over_applied"]) for r in ROWS if r.get("study") == s["study"]
                 and number(r.get("force")) and number(r.get("fb_over_applied")) is not None)
    if pts:
        force_lines.append((s, pts))
if force_lines:
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for k, (s, pts) in enumerate(force_lines):
        c = plt.get_cmap("tab10")(k % 10)
        one = next(r for r in ROWS if r.get("study") == s["study"])
        ax.plot(*zip(*pts), marker="o", color=c,
                label="{} (mu = {}, L = {} d)".format(s["study"], fmt(one.get("mu")), fmt(side(one), 3)))
        pages.mark_linear_regime(ax, (s.get("linear_regime") or {}).get("dem"), c)
    ax.set_xscale("log")
    ax.set_xlabel("F [mg]")
    ax.set_ylabel("F_B / F_app (DEM)")
    ax.set_title("shaded: the DEM's linear regime of each sweep", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    chart(title, fig)
else:
    absent(title, "No force sweep (sweep = load.force) in this list.")

# 3. Shape class and four-fold amplitude against the box side.
title = "shape class and four-fold amplitude of the DEM base map against the box side (box.n sweeps)"
shaped = [r for r in size_rows if r.get("shape_class") in SHAPES or number(r.get("four_fold_amplitude")) is not None]
if shaped:
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10.0, 3.6))
    for mu in sorted({r["mu"] for r in shaped}):
        rows = sorted((r for r in shaped if r["mu"] == mu), key=side)
        cls = [(side(r), SHAPES.index(r["shape_class"])) for r in rows if r.get("shape_class") in SHAPES]
        amp = [(side(r), r["four_fold_amplitude"]) for r in rows if number(r.get("four_fold_amplitude")) is not None]
        if cls:
            a1.plot(*zip(*cls), marker="o", color=mu_colour.get(mu), label=f"mu = {fmt(mu)}")
        if amp:
            a2.plot(*zip(*amp), marker="o", color=mu_colour.get(mu), label=f"mu = {fmt(mu)}")
    thresholds = {r["four_fold_threshold"] for r in shaped if number(r.get("four_fold_threshold")) is not None}
    for t in thresholds:
        a2.axhline(t, color="k", ls="--", lw=0.8)
    a1.set_yticks(range(len(SHAPES)))
    a1.set_yticklabels(SHAPES)
    a1.set_ylim(-0.5, len(SHAPES) - 0.5)
    for ax, label in ((a1, "shape class"), (a2, "four-fold amplitude A4 (dashed: threshold)")):
        ax.set_xlabel("box side lx [d]")
        ax.set_title(label, fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    chart(title, fig)
else:
    absent(title, "No run of a box.n sweep with a shape class: nothing to draw.")

# 4. The friction sweep's base profiles scaled by their maximum.
title = "friction sweep: DEM base profiles scaled by their maximum (contact.mu sweeps)"
friction_rows = [r for r in ROWS if r.get("sweep") == "contact.mu"]
curves = []
for r in friction_rows:
    scaled = pages.scaled_profile(os.path.join(DIR, r["profile"])) if r.get("profile") else None
    if scaled:
        curves.append((*scaled, "{}: mu = {}, L = {} d".format(r["study"], fmt(r.get("mu")), fmt(side(r), 3))))
if curves:
    chart(title, pages.scaled_profiles_figure(curves))
else:
    absent(title, "No friction sweep (sweep = contact.mu) with DEM profiles in this list.")

# 5. The verdict classes over (L, mu): every run with both; runs at the same
# (L, mu) side by side.
title = "verdict classes over the box side L and the friction mu"
mapped = [r for r in ROWS if isinstance(r.get("verdict"), dict) and side(r) and number(r.get("mu")) is not None]
if mapped:
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    placed = {}
    seen = set()
    for r in mapped:
        key = (round(side(r), 3), r["mu"])
        k = placed.get(key, 0)
        placed[key] = k + 1
        cls = verdict_class(r)
        # alternate left and right of the point, a few per cent apart on the log axis
        shift = 1.04 ** ((k + 1) // 2 * (1 if k % 2 else -1))
        ax.scatter([side(r) * shift], [r["mu"]], color=CLASS_COLOURS.get(cls, "k"), s=40, edgecolors="k",
                   linewidths=0.4, label=cls if cls not in seen else None)
        seen.add(cls)
    side_axis(ax)
    ax.set_xlabel("L = box side lx [d]")
    ax.set_ylabel("mu (particle friction)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    chart(title, fig, "Runs at the same (L, mu) (other forces, layers or bases) sit side by side.")
else:
    absent(title, "No run with a recorded verdict: no classes to map.")


def box_text(row):
    b = row.get("box") or {}
    lx, ly = number(b.get("lx")), number(b.get("ly"))
    if lx is None:
        return "–"
    text = fmt(lx, 3) if ly is None or abs(ly - lx) < 1e-9 else f"{fmt(lx, 3)} × {fmt(ly, 3)}"
    return text + (f", {b['layers']} layers" if b.get("layers") is not None else "")


def verdict_text(row):
    v = row.get("verdict")
    return html.escape(v.get("text", "")) if isinstance(v, dict) else NO_VERDICT


table = "".join(
    "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
    "<td style='background:{}'>{}</td><td>{}</td></tr>".format(
        html.escape(r.get("run", "")), fmt(r.get("scene")), box_text(r), fmt(r.get("mu")), fmt(r.get("force")),
        fmt(r.get("particles")), matplotlib.colors.to_hex(CLASS_COLOURS.get(verdict_class(r), "w"), keep_alpha=False)
        + "40", html.escape(verdict_class(r)), verdict_text(r))
    for r in ROWS)
counts = "".join(f"<li>{html.escape(k)}: {plural(n, 'run', 'runs')}</li>"
                 for k, n in sorted(V.get("counts", {}).items()))
thresholds = next((r["verdict"] for r in ROWS if isinstance(r.get("verdict"), dict)), None)
threshold_text = ("Verdicts from the thresholds within {} and fails {} of each run's compare.verdict_within and "
                  "verdict_fails: {}.".format(fmt(thresholds.get("within")), fmt(thresholds.get("fails")),
                                              html.escape(thresholds.get("measure", "")))
                  if thresholds else "No run has a recorded verdict (" + NO_VERDICT + " in its metrics.json).")
lin_rows = ""
for s in force_studies:
    lin_rows += "<tr><td>{}</td><td>{}</td></tr>".format(
        html.escape(s["study"]), pages.linear_regime_text((s.get("linear_regime") or {}).get("dem")))
lin_section = ("<h2>Linear regime of the force sweeps (DEM)</h2><p>{}, tolerance as each study gives it.</p>"
               "<table><tr><th>study</th><th>linear regime</th></tr>{}</table>").format(
    html.escape(force_studies[0].get("definition", "")), lin_rows) if force_studies else ""
charts = "".join("<h2>{}</h2>{}{}".format(
    html.escape(t), f"<img alt='{html.escape(t)}' src='{img}'>" if img else "",
    f"<p class='{'note' if img else 'absent'}'>{note}</p>" if note else "") for t, img, note in sections)
metric_rows = "".join(
    "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>".format(
        html.escape(r.get("run", "")), fmt(r.get("value")), fmt(r.get("fb_over_applied")),
        fmt(r.get("width_ratio") if r.get("width_ratio") is not None else r.get("width_ratio_formula")),
        fmt(r.get("shape_class")), fmt(r.get("dip")), fmt(r.get("four_fold_amplitude")),
        fmt((r.get("verdict") or {}).get("best", {}).get("continuum") if isinstance(r.get("verdict"), dict) else None))
    for r in ROWS)
# Listed studies that failed: named first, so that no reader takes the map for the whole list.
failed = "".join("<p class='absent'>Not in this map: {} failed: {}</p>".format(html.escape(f.get("file", "")),
                                                                             html.escape(f.get("reason", "")))
                 for f in V.get("failed_studies", []))
page = ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>cvd validity map</title>"
        "<style>{style}.absent{{color:#a00}}</style></head>"
        "<body><h1>cvd validity map: {name}</h1>{failed}<p>{nstudies}, {nruns}. {thr}</p>"
        "<h2>Verdicts</h2><table><tr><th>run</th><th>scene</th><th>L [d]</th><th>mu</th><th>F [mg]</th>"
        "<th>particles</th><th>class</th><th>verdict</th></tr>{table}</table>"
        "<h2>Runs per verdict class</h2><ul>{counts}</ul>{charts}{lin}"
        "<h2>The DEM's numbers per run</h2><table><tr><th>run</th><th>swept value</th><th>F_B/F_app</th>"
        "<th>width ratio</th><th>shape</th><th>dip</th><th>four-fold A4</th><th>best continuum</th></tr>"
        "{metric_rows}</table></body></html>").format(
    style=pages.STUDY_PAGE_STYLE, name=html.escape(os.path.basename(str(V.get("list_file", "")))), nstudies=plural(len(STUDIES), "study", "studies"), nruns=plural(len(ROWS), "run", "runs"),
    failed=failed, thr=threshold_text, table=table, counts=counts, charts=charts, lin=lin_section, metric_rows=metric_rows)
pages.write_page(OUT, page)
