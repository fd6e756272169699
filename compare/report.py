"""cvd report: DIR/compare/metrics.json and the run's maps -> DIR/report.html.

One self-contained page: every chart is a PNG embedded as base64, no
scripts, fonts or styles from the network. Run as `python3 report.py DIR`
by `cvd report`, which has already checked that the inputs exist and parse.
"""
import html
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import cvd_io  # noqa: E402  (python/cvd_io, written beside this script by cvd)
from cvd_io import pages  # noqa: E402
from cvd_io.pages import fmt, png  # noqa: E402

RUN = sys.argv[1]
OUT = sys.argv[2] if len(sys.argv) > 2 else os.path.join(RUN, "report.html")
M = cvd_io.read_json(os.path.join(RUN, "compare", "metrics.json"))
LABELS = {"dem": "DEM (coarse-grained)", "fem": "FEM", "fem_lattice": "FEM cubic (lattice)",
          "fem_fitted": "FEM isotropic (fitted nu)"}
for k, v in M.get("fem_labels", {}).items():
    if k == "fem":
        LABELS[k] = "FEM " + ("isotropic" if v == "isotropic" else v)


def read_csv(rel):
    """RUN/rel as columns (cvd_io.read_csv), or None where the run has no such file."""
    path = os.path.join(RUN, rel)
    return cvd_io.read_csv(path) if os.path.exists(path) else None


def grid_of(a, b, v):
    """Reshape scattered values on a structured grid; None when not structured."""
    ua, ub = np.unique(np.round(a, 9)), np.unique(np.round(b, 9))
    if ua.size * ub.size != v.size:
        return None
    img = np.full((ub.size, ua.size), np.nan)
    ia = np.searchsorted(ua, np.round(a, 9))
    ib = np.searchsorted(ub, np.round(b, 9))
    img[ib, ia] = v
    return ua, ub, img


def draw_map(ax, a, b, v, vmin, vmax, title, cmap="viridis"):
    g = grid_of(a, b, v)
    if g is not None:
        ua, ub, img = g
        im = ax.imshow(img, origin="lower", extent=[ua[0], ua[-1], ub[0], ub[-1]], vmin=vmin, vmax=vmax,
                       cmap=cmap, aspect="equal")
    else:
        im = ax.tripcolor(a, b, v, vmin=vmin, vmax=vmax, cmap=cmap, shading="gouraud")
        ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    return im


def colour_limits(panels):
    """(vmin, vmax) over the panels' values, or None without panels."""
    panels = [p for p in panels if p is not None]
    if not panels:
        return None
    allv = np.concatenate([p[3] for p in panels])
    return float(np.nanmin(allv)), float(np.nanmax(allv))


def map_row(panels, label, unit="mg/d²", limits=None):
    """panels: list of (title, a, b, values); one colour scale for the row
    (its own, or `limits` to share another row's)."""
    panels = [p for p in panels if p is not None]
    if not panels:
        return None
    vmin, vmax = limits if limits else colour_limits(panels)
    fig, axes = plt.subplots(1, len(panels), figsize=(3.2 * len(panels) + 0.8, 3.3), squeeze=False)
    im = None
    for ax, (title, a, b, v) in zip(axes[0], panels):
        im = draw_map(ax, a, b, v, vmin, vmax, title)
        ax.set_xlabel("x [d]", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0][0].set_ylabel("y [d]", fontsize=8)
    cb = fig.colorbar(im, ax=list(axes[0]), shrink=0.85)
    cb.set_label(f"{label} [{unit}]", fontsize=8)
    return png(fig)


sections = []
scene = M.get("scene", {})

# ---- the verdict first (docs/model.md §10), then the evidence -------------
V = M.get("verdict")
if V:
    def misfit_row(kind):
        b = V.get(kind)
        return fmt(b["misfit"] * 100, 3) + " % (" + html.escape(b["continuum"]) + ")" if b else "–"
    sections.append(
        "<h2>Verdict</h2><p class='verdict'><b>" + html.escape(V["text"]) + "</b></p>"
        "<p>Measure: " + html.escape(V["measure"]) + "; elastic (isotropic, else anisotropic) within {:g} %, no continuum beyond {:g} %.</p>".format(
            100 * V["within"], 100 * V["fails"]) +
        "<table><tr><th>best isotropic</th><td>" + misfit_row("best_isotropic") + "</td></tr>"
        "<tr><th>best anisotropic</th><td>" + misfit_row("best_anisotropic") + "</td></tr>" +
        "".join(f"<tr><th>{html.escape(k)}</th><td>{fmt(v * 100, 3)} %</td></tr>"
                for k, v in sorted(V["misfits"].items(), key=lambda kv: kv[1])) + "</table>")
else:
    sections.append("<h2>Verdict</h2><p>No verdict: no continuum was compared with the DEM's base-force map.</p>")
plane = M.get("plane", {})
pname = plane.get("plane", "base")
files = M.get("files", {})

# ---- scene and derived numbers --------------------------------------------
rows = [("name", scene.get("name")), ("scene file", scene.get("source")), ("particles", scene.get("particles")),
        ("box", "{} x {} lattice constants, {} layers: {} d x {} d".format(
            scene.get("box", {}).get("nx"), scene.get("box", {}).get("ny"), scene.get("box", {}).get("layers"),
            fmt(scene.get("box", {}).get("lx")), fmt(scene.get("box", {}).get("ly")))),
        ("load", "{} mg on {} top particle(s)".format(fmt(scene.get("load_force")), scene.get("load_particles"))),
        ("load height (top centres)", fmt(scene.get("top_centre_height")) + " d"),
        ("friction mu (particles / base)", "{} / {}".format(fmt(scene.get("mu")), fmt(scene.get("mu_base")))),
        ("k_n, k_t", "{} / {} mg/d".format(fmt(scene.get("kn")), fmt(scene.get("kt")))),
        ("t_c (pair), e (pair), dt", "{} / {} / {}".format(fmt(scene.get("t_c_pair")), fmt(scene.get("restitution_pair")),
                                                          fmt(scene.get("dt")))),
        ("CG kernel omega", fmt(scene.get("cg_omega")) + " d"),
        ("FEM nu (scene) / fitted nu", "{} / {}".format(fmt(scene.get("fem_nu")), fmt(scene.get("fitted_nu"))) +
         ("; FEM with the fitted nu skipped: " + M["fem_fitted"]["skipped_because"]
          if M.get("fem_fitted", {}).get("skipped_because") else "")),
        ("map plane, depth below the load", "{} at z = {} d, depth {} d".format(pname, fmt(plane.get("z")),
                                                                            fmt(plane.get("depth")))),
        ("Boussinesq FWHM at that depth", fmt(plane.get("fwhm_boussinesq_formula")) + " d")]
sections.append("<h2>Scene</h2><table>" + "".join(
    f"<tr><th>{html.escape(k)}</th><td>{html.escape(v) if isinstance(v, str) else fmt(v)}</td></tr>" for k, v in rows) + "</table>")

# ---- sigma_zz maps ----------------------------------------------------------
def stress_panel(rel, title, column="s_zz"):
    t = read_csv(rel)
    return None if t is None else (title, t["x"], t["y"], t[column])


ref = read_csv(f"compare/reference_{pname}.csv")
panels = [stress_panel(f"cg/{pname}.csv", LABELS["dem"])]
for v in ("fem", "fem_lattice", "fem_fitted"):
    panels.append(stress_panel(f"{v}/{pname}.csv", LABELS[v]))
if ref is not None:
    panels.append(("Boussinesq, coarse-grained", ref["x"], ref["y"], ref["boussinesq_cg"]))
    panels.append(("Boussinesq (point)", ref["x"], ref["y"], ref["boussinesq"]))
    if "layer_cg" in ref:
        panels.append(("Layer on rigid base, coarse-grained", ref["x"], ref["y"], ref["layer_cg"]))
img = map_row(panels, "σ_zz response")
html_maps = f'<h2>σ_zz on the {html.escape(pname)} plane</h2><p>One colour scale for all panels.</p><img alt="maps" src="{img}">' if img else ""

bf = read_csv("cg/base_force.csv")
bref = read_csv("compare/reference_base_force.csv")
bsm = read_csv("compare/base_force_fem_smoothed.csv")
# Like with like: every partner smoothed with the DEM base-force map's own
# in-plane kernel (mirrored at the walls); the raw fields in a second row.
panels = [None if bf is None else ("DEM base force / area", bf["x"], bf["y"], bf["f_z"])]
for v in ("fem", "fem_lattice", "fem_fitted"):
    if bsm is not None and v in bsm:
        panels.append((LABELS[v] + " (smoothed)", bsm["x"], bsm["y"], bsm[v]))
if bref is not None and "boussinesq_cg" in bref:
    panels.append(("Boussinesq (smoothed)", bref["x"], bref["y"], bref["boussinesq_cg"]))
    panels.append(("Layer on rigid base (smoothed)", bref["x"], bref["y"], bref["layer_cg"]))
img = map_row(panels, "base normal stress")
base_limits = colour_limits(panels)


def fitted_panels():
    """The solids fitted in the box (cvd fit, fit/base_force_fitted.csv) beside
    the DEM and the lattice FEM: the fit's discretisation and the mixed check's."""
    fm = read_csv("fit/base_force_fitted.csv")
    fit = M.get("fitted_in_box") or {}
    if fm is None or not fit:
        return []
    iso, cub = fit.get("isotropic") or {}, fit.get("cubic") or {}
    elements = (fit.get("box") or {}).get("elements", "fit's")
    names = {"isotropic": "nu = " + fmt(iso.get("nu"), 3),
             "cubic": "C12/C11 = {}, C44/C11 = {}".format(fmt(cub.get("C12_over_C11"), 3), fmt(cub.get("C44_over_C11"), 3))}
    out = [None if bf is None else ("DEM base force / area", bf["x"], bf["y"], bf["f_z"])]
    if bsm is not None and "fem_lattice" in bsm:
        out.append((LABELS["fem_lattice"] + " (smoothed)", bsm["x"], bsm["y"], bsm["fem_lattice"]))
    for kind, solid in (("isotropic", iso), ("cubic", cub)):
        if kind in fm:
            out.append(("FEM {} fitted, {}\n{}\nmisfit {}".format(kind, elements, names[kind], fmt(solid.get("misfit"), 3)),
                        fm["x"], fm["y"], fm[kind]))
        check = solid.get("mixed_check") or {}
        if kind + "_mixed" in fm:
            polished = check.get("polished")
            if polished:
                ratios = ("nu = " + fmt(polished.get("nu"), 3) if kind == "isotropic" else
                          "C12/C11 = {}, C44/C11 = {}".format(fmt(polished.get("C12_over_C11"), 3),
                                                              fmt(polished.get("C44_over_C11"), 3)))
                title = "FEM {} polished, Q2-Q1 mixed\n{}\nmisfit {}".format(kind, ratios, fmt(polished.get("misfit"), 3))
            else:
                title = "FEM {} fitted, Q2-Q1 mixed\n{}\nmisfit {}".format(kind, names[kind], fmt(check.get("misfit"), 3))
            out.append((title, fm["x"], fm["y"], fm[kind + "_mixed"]))
    return out


img_fitted = map_row(fitted_panels(), "base normal stress", limits=base_limits)
raw = []
for v in ("fem", "fem_lattice", "fem_fitted"):
    t = read_csv(f"{v}/base_traction.csv")
    raw.append(None if t is None else (LABELS[v] + " (nodal)", t["x"], t["y"], t["t_z"]))
if bref is not None:
    raw.append(("Boussinesq (point)", bref["x"], bref["y"], bref["boussinesq"]))
    raw.append(("Layer on rigid base (point)", bref["x"], bref["y"], bref["layer"]))
img_raw = map_row(raw, "base normal stress")
if img:
    html_maps += f'<h2>Base force maps</h2><p>Smoothed: the FEM\'s nodal reactions and the analytic base stresses, smoothed with the DEM base-force map\'s own in-plane kernel (mirrored at the walls), on the DEM map\'s points. One colour scale.</p><img alt="base maps" src="{img}">'
if img_raw:
    html_maps += f'<p>The same partners unsmoothed: not like with like to the DEM map.</p><img alt="base maps, raw" src="{img_raw}">'
if img_fitted:
    html_maps += ("<h2>Fitted solids' base force maps</h2><p>The isotropic and cubic solids fitted in the box (cvd fit): "
                  "their FEM reactions smoothed with the DEM base-force map's kernel on its points, in the fit's "
                  "discretisation and re-solved in the mixed formulation (the locking check), beside the DEM and the "
                  "lattice FEM. The colour scale of the base force maps above.</p>"
                  f'<img alt="fitted base maps" src="{img_fitted}">')
sections.append(html_maps)

# ---- profiles -----------------------------------------------------------------
def profile_plot(prefix, names, title):
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    styles = {"dem": dict(marker="o", ms=3, lw=0, color="k"), "boussinesq": dict(ls="--", color="tab:red"),
              "fem": dict(ls=":", color="tab:blue"), "fem_smoothed": dict(ls="-", color="tab:blue"),
              "fem_lattice": dict(ls=":", color="tab:green"), "fem_lattice_smoothed": dict(ls="-", color="tab:green"),
              "boussinesq_cg": dict(ls="-", color="tab:red"), "layer": dict(ls=":", color="tab:purple"),
              "layer_cg": dict(ls="-", color="tab:purple")}
    any_line = False
    for key, label in names:
        t = read_csv(f"compare/{prefix}_{key}.csv")
        if t is None:
            continue
        any_line = True
        ax.plot(t["r"], t["value"], label=label, **styles.get(key, {}))
    if not any_line:
        plt.close(fig)
        return None
    ax.set_xlabel("r [d]")
    ax.set_ylabel("circular average [mg/d²]")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return png(fig)


names = [("dem", LABELS["dem"])] + [(v, LABELS[v]) for v in ("fem", "fem_lattice", "fem_fitted")] + \
        [(v + "_smoothed", LABELS[v] + (", CG kernel (3-D)" if "smoothed_3d" in plane.get("sources", {}).get(v, {})
                                        else ", smoothed in plane")) for v in ("fem", "fem_lattice", "fem_fitted")] + \
        [("boussinesq_cg", "Boussinesq, coarse-grained"), ("boussinesq", "Boussinesq (point)"),
         ("layer_cg", "layer on rigid base, coarse-grained (" + M.get("settings", {}).get("layer_base", "") + ")"),
         ("layer", "layer on rigid base, point field (" + M.get("settings", {}).get("layer_base", "") + ")")]
img1 = profile_plot(f"profile_{pname}", names, f"σ_zz profiles, {pname} plane")
names_b = [("dem", "DEM base force / area")] + \
          [(v + "_smoothed", LABELS[v] + " reactions, DEM base kernel") for v in ("fem", "fem_lattice", "fem_fitted")] + \
          [("boussinesq_cg", "Boussinesq, DEM base kernel"), ("layer_cg", "layer on rigid base, DEM base kernel")] + \
          [(v, LABELS[v] + " base traction (nodal, not like with like)") for v in ("fem", "fem_lattice", "fem_fitted")] + \
          [("layer", "layer on rigid base, point field (not like with like)")]
img2 = profile_plot("profile_base_force", names_b, "base force profiles")
sections.append("<h2>Profiles</h2>" + "".join(f'<img alt="profiles" src="{i}">' for i in (img1, img2) if i))

# ---- table of widths, forces, misfits ------------------------------------------
width_notes = set()


def width_cell(d):
    """The width ratio; where it is undefined, the ratio at the lower level
    the metrics give instead (width_at_fraction) and a footnote why."""
    if d.get("width_ratio") is not None or "width_at_fraction" not in d:
        return fmt(d.get("width_ratio"))
    wf = d["width_at_fraction"]
    width_notes.add("FWHM ratio undefined where " + d.get("width_ratio_null_because", "") +
                    "; the ratio of the full widths at {} of the maximum is given instead.".format(fmt(wf.get("fraction"))))
    return "– ({} at {} max)".format(fmt(wf.get("width_ratio")), fmt(wf.get("fraction")))


def row(label, d):
    mis = d.get("misfit", {})
    like = mis.get(d.get("reference"), {}) if isinstance(mis, dict) else {}
    return ("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>".format(
        html.escape(label), html.escape(d.get("reference", "")), fmt(d.get("fwhm")), fmt(d.get("fwhm_reference")),
        width_cell(d), fmt(d.get("fitted_force")), fmt(d.get("fitted_force_over_applied")),
        html.escape(d.get("shape", {}).get("class", "")) + (" (dip {})".format(fmt(d["shape"]["dip"], 3)) if d.get("shape", {}).get("dip") else ""),
        "{} / {}".format(fmt(like.get("relative_l2"), 3), fmt(like.get("relative_max"), 3)) if like else "–"))


head = ("<tr><th>field</th><th>like reference</th><th>FWHM [d]</th><th>reference FWHM [d]</th><th>width ratio</th>"
        "<th>F_B [mg]</th><th>F_B / F_app</th><th>shape</th><th>misfit L2 / max</th></tr>")
body = "".join(row(LABELS.get(k, k) + f" ({pname})", v) for k, v in plane.get("sources", {}).items())
for k, v in M.get("base_force", {}).get("sources", {}).items():
    if k == "dem":
        body += row(LABELS[k] + " (base force)", v)
        if "point_references" in v:
            body += row(LABELS[k] + " (base force) against the point field, not like with like", v["point_references"])
    else:
        if "smoothed" in v:
            body += row(LABELS.get(k, k) + " (base reactions, DEM base kernel)", v["smoothed"])
        body += row(LABELS.get(k, k) + " (base traction, nodal)", v)
extra = ""
for k, v in plane.get("sources", {}).items():
    if "dem_profile_misfit" in v and v["dem_profile_misfit"]:
        extra += "<tr><td>DEM vs {}</td><td>{} / {}</td></tr>".format(
            html.escape(LABELS.get(k, k)), fmt(v["dem_profile_misfit"]["relative_l2"], 3),
            fmt(v["dem_profile_misfit"]["relative_max"], 3))
    for key, how in (("smoothed_3d", "averaged with the CG kernel in 3-D"), ("smoothed_in_plane", "smoothed in plane only")):
        sm = v.get(key, {})
        if sm and sm.get("dem_misfit"):
            extra += "<tr><td>DEM vs {} {} (map)</td><td>{} / {}</td></tr>".format(
                html.escape(LABELS.get(k, k)), how, fmt(sm["dem_misfit"]["relative_l2"], 3), fmt(sm["dem_misfit"]["relative_max"], 3))
for k, v in M.get("base_force", {}).get("sources", {}).items():
    sm = v.get("smoothed", {})
    for key, how in (("dem_misfit", "base reactions, DEM base kernel (map)"),
                     ("dem_profile_misfit", "base reactions, DEM base kernel (profile)")):
        if sm.get(key):
            extra += "<tr><td>DEM base force vs {} {}</td><td>{} / {}</td></tr>".format(
                html.escape(LABELS.get(k, k)), how, fmt(sm[key]["relative_l2"], 3), fmt(sm[key]["relative_max"], 3))
    if k != "dem" and v.get("dem_profile_misfit"):
        extra += "<tr><td>DEM base force vs {} base traction, nodal (profile, not like with like)</td><td>{} / {}</td></tr>".format(
            html.escape(LABELS.get(k, k)), fmt(v["dem_profile_misfit"]["relative_l2"], 3), fmt(v["dem_profile_misfit"]["relative_max"], 3))
bdm = M.get("base_force", {}).get("sources", {}).get("dem", {}).get("misfit", {})
if bdm.get("layer_cg"):
    extra += "<tr><td>DEM base force vs layer on rigid base, DEM base kernel (map)</td><td>{} / {}</td></tr>".format(
        fmt(bdm["layer_cg"]["relative_l2"], 3), fmt(bdm["layer_cg"]["relative_max"], 3))
dem_mis = plane.get("sources", {}).get("dem", {}).get("misfit", {})
for key, how in (("layer_cg", "layer on rigid base, coarse-grained (map)"), ("layer_point", "layer on rigid base, point field (map, not like with like)")):
    if dem_mis.get(key):
        extra += "<tr><td>DEM vs {}</td><td>{} / {}</td></tr>".format(
            how, fmt(dem_mis[key]["relative_l2"], 3), fmt(dem_mis[key]["relative_max"], 3))
disp = "".join("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>".format(
    html.escape(LABELS.get(k, k)), fmt(v.get("nu")), fmt(v.get("shear_modulus")), fmt(v.get("relative_residual"), 3))
    for k, v in M.get("displacement", {}).items() if isinstance(v, dict) and "nu" in v and "shear_modulus" in v
    and k != "boussinesq_arrows_from")
sections.append("<h2>Widths, fitted forces, misfits</h2><table>" + head + body + "</table>" +
                "".join("<p>" + html.escape(n) + "</p>" for n in sorted(width_notes)) +
                ("<h3>DEM against FEM and the layer (profiles / maps)</h3><table><tr><th>pair</th><th>misfit L2 / max</th></tr>" + extra + "</table>" if extra else "") +
                ("<h3>Effective elastic constants fitted to the central-slice displacements</h3><table><tr><th>field</th><th>nu</th><th>G [mg/d²]</th><th>relative residual</th></tr>" + disp + "</table>" if disp else ""))

# ---- displacement field of the central slice ----------------------------------
def arrows(ax, t, title):
    """Quiver of (u_x, u_z) on about 20 x 20 points; arrows longer than the
    90th percentile (next to the load point) are drawn at that length."""
    x, z, ux, uz = t["x"], t["z"], t["u_x"], t["u_z"]
    ux_unique, z_unique = np.unique(np.round(x, 9)), np.unique(np.round(z, 9))
    sx = max(1, ux_unique.size // 20)
    sz = max(1, z_unique.size // 20)
    keep_x = set(ux_unique[::sx])
    keep_z = set(z_unique[::sz])
    sel = np.array([(round(a, 9) in keep_x) and (round(b, 9) in keep_z) for a, b in zip(x, z)])
    # Scattered points (the DEM's particles, whose settled coordinates all
    # differ) are few enough to draw every one; thinning is for grids.
    scattered = x.size <= 1000
    if not sel.any() or scattered:
        sel[:] = True
    mag = np.hypot(ux, uz)
    cap = np.nanpercentile(mag[sel], 90) if sel.any() else 1.0
    cap = cap if cap > 0 else 1.0
    f = np.where(mag > cap, cap / np.maximum(mag, 1e-300), 1.0)
    if scattered:  # mean distance between the drawn points
        spacing = max(np.sqrt(np.ptp(x) * np.ptp(z) / max(1, x.size)), 1e-9)
    else:
        spacing = max(np.ptp(x) / max(1, len(keep_x)), 1e-9)
    q = ax.quiver(x[sel], z[sel], (ux * f)[sel], (uz * f)[sel], mag[sel], angles="xy", scale_units="xy",
                  scale=cap / (0.9 * spacing), cmap="viridis", width=0.004)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("x [d]", fontsize=8)
    ax.set_ylabel("z [d]", fontsize=8)
    return q


panels = []
dem_rel = "cg/slice_y0_displacement.csv"
if not os.path.exists(os.path.join(RUN, dem_rel)):
    dem_rel = "compare/dem_slice_displacement.csv"
for key, rel, label in (("dem", dem_rel, "DEM (particles, |y| < a/2)"), ("fem", "fem/slice_y0_displacement.csv", LABELS["fem"]),
                        ("fem_lattice", "fem_lattice/slice_y0_displacement.csv", LABELS["fem_lattice"]),
                        ("bous", "compare/slice_y0_boussinesq_displacement.csv", "Boussinesq (fitted nu, G)")):
    t = read_csv(rel)
    if t is not None:
        panels.append((label, t))
if panels:
    fig, axes = plt.subplots(1, len(panels), figsize=(4.0 * len(panels), 3.6), squeeze=False)
    for ax, (label, t) in zip(axes[0], panels):
        arrows(ax, t, label)
    sections.append('<h2>Displacement on the central slice y = 0</h2><img alt="displacement" src="{}">'.format(png(fig)))

# ---- side walls ----------------------------------------------------------------
side_imgs = []
for side in ("side_xlo", "side_xhi", "side_ylo", "side_yhi"):
    panels = []
    for key, rel in (("dem", f"cg/{side}.csv"), ("fem", f"fem/{side}.csv"), ("fem_lattice", f"fem_lattice/{side}.csv")):
        t = read_csv(rel)
        if t is not None:
            a = t["y"] if side in ("side_xlo", "side_xhi") else t["x"]
            panels.append((LABELS[key], a, t["z"], 0.5 * (t["s_xx"] + t["s_yy"])))
    r = read_csv(f"compare/reference_{side}.csv")
    if r is not None:
        panels.append(("Boussinesq, coarse-grained", r["a"], r["z"], r["boussinesq_cg"]))
        panels.append(("Boussinesq (point)", r["a"], r["z"], r["boussinesq"]))
    if len(panels) > 1:
        img = map_row(panels, f"(σ_xx+σ_yy)/2 on {side}")
        if img:
            side_imgs.append(f'<h3>{side}</h3><img alt="{side}" src="{img}">')
# The walls' loads measured without smoothing (stage summaries) beside the
# maps' wall-normal component: the check that the maps carry the wall contacts.
wall_rows = ""
for side, w in M.get("side_walls", {}).items():
    for key in ("dem", "fem", "fem_lattice", "fem_fitted"):
        d = w.get(key)
        if not isinstance(d, dict):
            continue
        load = d.get("wall_contact_load") or d.get("support_reaction_load") or {}
        wall_rows += "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>".format(
            html.escape(side), html.escape(LABELS.get(key, key)), fmt(d.get("mean_normal_stress"), 3),
            fmt(d.get("smoothed_3d", {}).get("mean_normal_stress"), 3), fmt(load.get("normal_per_area"), 3),
            fmt(load.get("vertical_over_applied"), 3))
if wall_rows:
    side_imgs.append("<h3>Wall loads</h3><p>Mean wall-normal stress of the map, and the wall's whole normal force per "
                     "area (side x load height) summed without smoothing: the DEM's wall contact forces (response), "
                     "the FEM's support reaction. Compression positive.</p><table><tr><th>wall</th><th>field</th>"
                     "<th>map mean σ_nn</th><th>CG-kernel map mean σ_nn</th><th>wall force / area</th>"
                     "<th>vertical wall force / F_app</th></tr>" + wall_rows + "</table>")
if side_imgs:
    sections.append("<h2>Side-wall normal stress</h2>" + "".join(side_imgs))

def routes_section(path):
    """Static routes: accuracy against time, from DIR/bench/routes_vs_dynamics.csv
    (bench/static/routes_vs_dynamics.py -o DIR/bench); '' when there is none.
    A CSV with l2_vs_quasistatic (the quasi-static reference, load ramped) gets
    a second panel and both misfits in each cell; older CSVs show one."""
    import csv
    if not os.path.exists(path):
        return ""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return ""
    goal = 1e-3
    routes = ("dynamics", "linear", "minimiser", "auto")
    markers = {"dynamics": "D", "linear": "s", "minimiser": "o", "auto": "^"}

    def num(r, key):
        v = r.get(key)
        return float("nan") if v in (None, "") else float(v)

    quasi = any(num(r, "l2_vs_quasistatic") == num(r, "l2_vs_quasistatic") for r in rows)
    # Against each reference the other is drawn too: their distance is the path dependence.
    panels = [("l2_misfit", "the protocol reference (sudden load)", {**markers, "quasistatic": "*"})]
    if quasi:
        panels.append(("l2_vs_quasistatic", "the quasi-static reference (ramped load)", {**markers, "reference": "P"}))
    names = {"dynamics": "dynamics (default tolerances)", "quasistatic": "quasi-static dynamics",
             "reference": "protocol dynamics"}
    forces = sorted({float(r["force"]) for r in rows})
    colours = dict(zip(forces, plt.cm.viridis(np.linspace(0, 1, max(2, len(forces)))[:len(forces)])))
    fig, axes = plt.subplots(1, len(panels), figsize=(7.0 * len(panels), 4.8), sharey=True, squeeze=False)
    for ax, (key, against, shown) in zip(axes[0], panels):
        for r in rows:
            if r["route"] not in shown:
                continue
            f, err, t = float(r["force"]), num(r, key), max(float(r["response_s"]), 1e-3)
            failed = r["fell_back"] not in ("True", "False")  # no answer at all: drawn at the top
            if err != err and not failed:
                continue  # no such reference for this force
            err = 1.0 if failed else max(err, 1e-9)
            c = colours[f]
            ax.loglog(t, err, shown[r["route"]], ms=7, color=c, mfc=c if float(r["mu"]) > 0 else "none")
            if err > goal or r["fell_back"] != "False":  # a failure: ringed in red
                ax.loglog(t, err, "o", ms=13, mfc="none", color="red", lw=0.8)
        for route, m in shown.items():
            if route in markers or any(r["route"] == route for r in rows):
                ax.plot([], [], m, color="k", mfc="none", label=names.get(route, route))
        for f in forces:
            ax.plot([], [], "o", color=colours[f], label=f"F = {f:g} mg")
        ax.plot([], [], "o", ms=10, mfc="none", color="red", label=f"above {goal:g}, fell back (failed: at 1)")
        ax.axhline(goal, color="grey", ls=":")
        ax.set_xlabel("response wall time [s] (one thread; the shared settle not included)")
        ax.set_title(f"against {against}", fontsize=9)
        ax.legend(fontsize=7, ncol=2)
    axes[0][0].set_ylabel("rel. L2 misfit of the base map")
    fig.suptitle("filled: mu = 1, open: mu = 0; references: damped dynamics at tolerances scaled with F", fontsize=9)
    img = png(fig)

    def misfit_text(err):
        text = f"{err:.2e}"
        return f"<b>{text}</b>" if not err <= goal else text

    head = ("<tr><th>box n</th><th>mu</th><th>F [mg]</th><th>settle</th><th>reference response</th>" +
            ("<th>quasi-static response</th><th>path: reference vs quasi-static</th>" if quasi else "") +
            "".join(f"<th>{r}</th>" for r in routes) + "</tr>")
    body = ""
    keys = sorted({(int(r["n"]), float(r["mu"]), float(r["force"])) for r in rows})
    for key in keys:
        sel = {r["route"]: r for r in rows if (int(r["n"]), float(r["mu"]), float(r["force"])) == key}
        any_row = next(iter(sel.values()))
        ref, qs = sel.get("reference"), sel.get("quasistatic")
        cells = ""
        for route in routes:
            r = sel.get(route)
            if r is None:
                cells += "<td>–</td>"
                continue
            err, err_qs = num(r, "l2_misfit"), num(r, "l2_vs_quasistatic")
            fell = {"True": " fell back", "False": ""}.get(r["fell_back"], "")
            when = f" ({float(r['response_s']):.3g} s)"
            if err != err:
                cells += f"<td><b>failed{when}</b></td>"
            elif not quasi:
                text = f"{err:.2e}{when}{fell}"
                cells += f"<td>{'<b>' + text + '</b>' if not err <= goal or fell else text}</td>"
            else:  # each misfit bold above the goal; the whole cell when it fell back
                text = misfit_text(err) + " / " + ("–" if err_qs != err_qs else misfit_text(err_qs)) + when + fell
                cells += f"<td>{'<b>' + text + '</b>' if fell else text}</td>"
        extra = ""
        if quasi:
            path_err = float("nan") if ref is None else num(ref, "l2_vs_quasistatic")
            extra = (f"<td>{'–' if qs is None else format(float(qs['response_s']), '.3g') + ' s'}</td>"
                     f"<td>{'–' if path_err != path_err else format(path_err, '.2e')}</td>")
        body += (f"<tr><td>{key[0]}</td><td>{key[1]:g}</td><td>{key[2]:g}</td>"
                 f"<td>{html.escape(any_row['settle_route'])} {float(any_row['settle_s']):.3g} s</td>"
                 f"<td>{'–' if ref is None else format(float(ref['response_s']), '.3g') + ' s'}</td>{extra}{cells}</tr>")
    both = (" Where a force has a quasi-static reference (the same dynamics with the load ramped over "
            "load.ramp_steps steps, the path the static routes follow by construction), each cell shows the "
            "misfit against the protocol reference / against the quasi-static one, and the path column their "
            "distance: how much the sudden load of docs/model.md §5 changes the answer.") if quasi else ""
    return ("<h2>Static routes: accuracy against time</h2>"
            f"<p>From {html.escape(os.path.relpath(path, RUN))}: each box and friction settled once, every route's "
            "response from that state; misfit of the base sigma_zz response map against the reference (bold: above "
            f"{goal:g} or fell back to dynamics), response wall time in brackets.{both}</p>"
            f'<img alt="static routes" src="{img}"><table>{head}{body}</table>')


sections.append(routes_section(os.path.join(RUN, "bench", "routes_vs_dynamics.csv")))

# ---- FEM constants and anisotropy ----------------------------------------------
def constants_section():
    """Which elastic constants each FEM variant solved with, and why (the lattice's kt)."""
    rows = ""
    for stage, c in M.get("fem_constants", {}).items():
        lat = c.get("lattice", {})
        why = lat.get("kt_reason", "")
        if lat:
            why = "k_n = {}, k_t used = {} (contact law's k_t = {}), Zener ratio {}: {}".format(
                fmt(lat.get("kn")), fmt(lat.get("kt")), fmt(lat.get("contact_kt")), fmt(lat.get("zener_ratio")), why)
        rows += "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>".format(
            html.escape(LABELS.get(stage, stage)), html.escape(str(c.get("material", ""))), fmt(c.get("C11")),
            fmt(c.get("C12")), fmt(c.get("C44")), html.escape(why))
    if not rows:
        return ""
    return ("<h2>Elastic constants of the FEM variants</h2><table><tr><th>variant</th><th>material</th>"
            "<th>C11 [mg/d²]</th><th>C12</th><th>C44</th><th>why</th></tr>" + rows + "</table>")


def anisotropy_section():
    """Shape class and the four-fold amplitude A4 of each map; the DEM base map's
    profiles along the axes and the diagonals beside its circular average."""
    rows = ""

    def add(label, d):
        nonlocal rows
        a = d.get("anisotropy")
        if not a:
            return
        rows += "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{} d ({})</td></tr>".format(
            html.escape(label), html.escape(d.get("shape", {}).get("class", "")), fmt(a.get("amplitude"), 3),
            fmt(a.get("signed_cos4"), 3), html.escape(str(a.get("maxima_along", ""))), fmt(a.get("circle_radius"), 3),
            html.escape(str(a.get("circle_chosen_as", ""))))

    for k, v in M.get("base_force", {}).get("sources", {}).items():
        if k == "dem":
            add(LABELS[k] + " (base force)", v)
        elif "smoothed" in v:
            add(LABELS.get(k, k) + " (base reactions, DEM base kernel)", v["smoothed"])
    for k, v in plane.get("sources", {}).items():
        if k == "dem":
            add(LABELS[k] + f" ({pname})", v)
        elif "smoothed_3d" in v:
            add(LABELS.get(k, k) + f" ({pname}, CG kernel 3-D)", v["smoothed_3d"])
    if not rows:
        return ""
    imgs = []
    for prefix, title in (("profile_base_force_dem", "DEM base force"),
                          ("profile_base_force_fem_lattice_smoothed", LABELS["fem_lattice"] + " base reactions, DEM base kernel"),
                          ("profile_base_force_fem_smoothed", LABELS["fem"] + " base reactions, DEM base kernel")):
        circ = read_csv(f"compare/{prefix}.csv")
        if circ is None:
            continue
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
        ax.plot(circ["r"], circ["value"], "k-", lw=2, label="circular average")
        for suffix, label, style in (("_along_x", "along x", dict(color="tab:blue")),
                                     ("_along_y", "along y", dict(color="tab:blue", ls="--")),
                                     ("_along_diagonal", "along x = y", dict(color="tab:orange")),
                                     ("_along_antidiagonal", "along x = -y", dict(color="tab:orange", ls="--"))):
            t = read_csv(f"compare/{prefix}{suffix}.csv")
            if t is not None:
                ax.plot(t["r"], t["value"], label=label, **style)
        ax.set_xlabel("distance from the load axis [d]")
        ax.set_ylabel("base normal stress [mg/d²]")
        ax.set_title(title, fontsize=10)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        imgs.append(png(fig))
    thr = M.get("settings", {}).get("four_fold_threshold")
    return ("<h2>Anisotropy</h2><p>A4: the cos 4θ amplitude relative to the mean on the circle of the largest "
            "response (the circular profile's maximum off the axis; for a one-peak map where it falls to half); "
            "signed: positive with the maxima on the axes, negative on the diagonals. Four-fold: the maximum off "
            "the axis and A4 at least {}.</p><table><tr><th>map</th><th>shape</th><th>A4</th><th>signed cos 4θ</th>"
            "<th>maxima along</th><th>circle</th></tr>{}</table>{}").format(
        fmt(thr), rows, "".join(f'<img alt="directional profiles" src="{i}">' for i in imgs))


def fitted_section():
    """The isotropic and cubic solids fitted in the box (cvd fit), beside the half-space nu."""
    f = M.get("fitted_in_box")
    if not f:
        return ""
    rows = ""
    iso, cub, hs = f.get("isotropic"), f.get("cubic"), f.get("half_space_nu")
    if iso:
        rows += "<tr><td>isotropic</td><td>nu = {}, E = {}</td><td>{}</td><td>{} / {}</td><td>nu in [{}, {}]{}</td><td>{}</td></tr>".format(
            fmt(iso.get("nu")), fmt(iso.get("E")), fmt(iso.get("misfit"), 3), fmt(iso.get("base_misfit"), 3),
            fmt(iso.get("displacement_misfit"), 3), fmt((iso.get("within_10_percent") or [None, None])[0], 3),
            fmt((iso.get("within_10_percent") or [None, None])[1], 3),
            "".join(" (" + html.escape(iso[k]) + ")" for k in ("at_range_end", "locking") if iso.get(k)), iso.get("solves"))
    if cub:
        hr = cub.get("within_10_percent_half_range") or [None, None]
        rows += "<tr><td>cubic</td><td>C11 = {}, C12/C11 = {}, C44/C11 = {}, Zener {}</td><td>{}</td><td>{} / {}</td><td>± {} / ± {}</td><td>{}</td></tr>".format(
            fmt(cub.get("C11")), fmt(cub.get("C12_over_C11")), fmt(cub.get("C44_over_C11")), fmt(cub.get("zener_ratio")),
            fmt(cub.get("misfit"), 3), fmt(cub.get("base_misfit"), 3), fmt(cub.get("displacement_misfit"), 3),
            fmt(hr[0], 3), fmt(hr[1], 3) + "".join(" (" + html.escape(cub[k]) + ")" for k in ("at_range_end", "locking") if cub.get(k)),
            cub.get("solves"))
    checks = "".join("<li>{}: {}</li>".format(k, html.escape(str(((f.get(k) or {}).get("mixed_check") or {}).get("text"))))
                     for k in ("isotropic", "cubic") if ((f.get(k) or {}).get("mixed_check") or {}).get("text"))
    note = ("<p>Locking check: each best solid re-solved in the mixed formulation (Taylor-Hood Q2-Q1) on the same "
            "mesh, against the fit's own +10 % flatness band:</p><ul>" + checks + "</ul>") if checks else ""
    if hs:
        note += "<p>Secondary: the half-space fit of the slice displacements gives nu = {} (biased in a confined box).</p>".format(fmt(hs.get("nu")))
    return ("<h2>Constants fitted in the box</h2><p>FEM solves of this box in the loop; " + html.escape(str(f.get("definition", ""))) +
            "; mesh: " + html.escape(str(f.get("mesh", ""))) +
            ("; " + html.escape(str(f["formulation"])) if f.get("formulation") else "") + ".</p><table><tr><th>solid</th><th>best constants [mg/d²]</th><th>misfit</th>"
            "<th>base / displacement misfit</th><th>range within +10% misfit</th><th>solves</th></tr>" + rows + "</table>" + note)


sections.append(constants_section())
sections.append(fitted_section())
sections.append(anisotropy_section())

# ---- times and versions ---------------------------------------------------------
t = M.get("timings_seconds", {})
sections.append("<h2>Time of each stage</h2><table>" + "".join(
    f"<tr><th>{html.escape(k)}</th><td>{fmt(v)} s</td></tr>" for k, v in t.items()) + "</table>")
versions = dict(M.get("versions", {}))
versions["python"] = sys.version.split()[0]
versions["matplotlib"] = matplotlib.__version__
versions["numpy"] = np.__version__
sections.append("<h2>Versions</h2><table>" + "".join(
    f"<tr><th>{html.escape(k)}</th><td>{html.escape(str(v))}</td></tr>" for k, v in versions.items()) + "</table>")

STYLE = ("body{font-family:sans-serif;max-width:1400px;margin:1em auto;padding:0 1em;color:#222}"
         "table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #bbb;padding:2px 8px;font-size:13px;text-align:left}"
         "img{max-width:100%;display:block;margin:.5em 0}h2{border-bottom:1px solid #ccc}")
page = ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>cvd report: {}</title><style>{}</style></head>"
        "<body data-images-loaded='pending'><h1>cvd report: {}</h1><p>Continuum (FEM, Boussinesq, layer) against discrete (DEM) response. "
        "Stresses compression positive, in mg/d²; lengths in d.</p>{}"
        # For headless checks: records whether every embedded image decoded.
        "<script>window.addEventListener('load',function(){{var ok=Array.prototype.every.call(document.images,"
        "function(i){{return i.complete&&i.naturalWidth>0;}});document.body.setAttribute('data-images-loaded',"
        "ok?'all':'missing');}});</script></body></html>").format(
    html.escape(str(scene.get("name", ""))), STYLE, html.escape(str(scene.get("name", ""))), "".join(sections))
pages.write_page(OUT, page)
