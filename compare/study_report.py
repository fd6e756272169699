"""cvd study: DIR/study.json (a force sweep) -> DIR/study.html.

One self-contained page: F_B/F_app against F_app for the DEM and each FEM
variant, the linear regime of each marked, and the table of the runs. Run as
`python3 study_report.py DIR OUT` by `cvd study`.
"""
import base64
import html
import io
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DIR, OUT = sys.argv[1], sys.argv[2]
S = json.load(open(os.path.join(DIR, "study.json")))
LABELS = {"dem": "DEM (coarse-grained)", "fem": "FEM", "fem_lattice": "FEM cubic (lattice)",
          "fem_fitted": "FEM isotropic (fitted nu)"}
COLOURS = {"dem": "k", "fem": "tab:blue", "fem_lattice": "tab:green", "fem_fitted": "tab:orange"}


def fmt(v, digits=4):
    if v is None:
        return "–"
    if isinstance(v, (int, float)):
        return f"{v:.{digits}g}"
    return html.escape(str(v))


runs = S.get("runs", [])
sources = sorted({k for r in runs for k in r if k not in ("dir", "force")}, key=lambda k: (k != "dem", k))
fig, ax = plt.subplots(figsize=(6.4, 4.0))
for src in sources:
    pts = [(r["force"], r[src]) for r in runs if src in r]
    if not pts:
        continue
    f, ratio = zip(*pts)
    c = COLOURS.get(src, None)
    ax.plot(f, ratio, marker="o", color=c, label=LABELS.get(src, src))
    lin = S.get("linear_regime", {}).get(src)
    if lin:
        ax.axvspan(lin["force_lo"], lin["force_hi"], color=c, alpha=0.08)
        ax.hlines(lin["mean_ratio"], lin["force_lo"], lin["force_hi"], colors=c, linestyles="--", lw=1)
ax.set_xscale("log")
ax.set_xlabel("F_app [mg]")
ax.set_ylabel("F_B / F_app")
ax.set_title("force sweep: shaded, the linear regime (F_B/F_app within 1 + {})".format(fmt(S.get("tolerance"))),
             fontsize=9)
ax.grid(alpha=0.3)
ax.legend(fontsize=8)
buf = io.BytesIO()
fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
plt.close(fig)
img = "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")

head = "<tr><th>F_app [mg]</th><th>run</th>" + "".join(f"<th>{html.escape(LABELS.get(s, s))} F_B/F_app</th>" for s in sources) + "</tr>"
body = "".join("<tr><td>{}</td><td>{}</td>{}</tr>".format(
    fmt(r["force"]), html.escape(os.path.basename(r["dir"])), "".join(f"<td>{fmt(r.get(s))}</td>" for s in sources))
    for r in runs)
lin_rows = ""
for src in sources:
    lin = S.get("linear_regime", {}).get(src)
    lin_rows += "<tr><td>{}</td><td>{}</td></tr>".format(
        html.escape(LABELS.get(src, src)),
        "none" if not lin else "{} to {} mg ({} runs), mean F_B/F_app {}".format(
            fmt(lin["force_lo"]), fmt(lin["force_hi"]), lin["runs"], fmt(lin["mean_ratio"])))
page = ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>cvd study: {name}</title>"
        "<style>body{{font-family:sans-serif;max-width:1000px;margin:1em auto;padding:0 1em}}"
        "table{{border-collapse:collapse}}td,th{{border:1px solid #bbb;padding:2px 8px;font-size:13px}}</style></head>"
        "<body><h1>cvd study: {name}</h1><p>Force sweep of one scene (DEM route: {route}). F_B is the Boussinesq force "
        "fitted to each run's map (physics.md §8); {definition}.</p><img alt='sweep' src='{img}'>"
        "<h2>Linear regime</h2><table>{lin}</table><h2>Runs</h2><table>{head}{body}</table></body></html>").format(
    name=html.escape(str(S.get("scene", ""))), route=html.escape(str(S.get("route", ""))),
    definition=html.escape(S.get("definition", "")), img=img, lin=lin_rows, head=head, body=body)
tmp = OUT + ".tmp"
with open(tmp, "w", encoding="utf-8") as f:
    f.write(page)
os.replace(tmp, OUT)
