"""What the chart pages share: compare/report.py (`cvd report`),
compare/study_report.py and compare/validity_report.py (`cvd study`).

A figure as an embedded PNG, numbers as the tables show them, the charts
both study pages draw (base profiles scaled by their maximum, a force
sweep's linear regime) and the writing of the finished page. Needs
matplotlib, which the reader package itself (cvd_io) does not import:
`from cvd_io import pages` after choosing the backend.
"""
import base64
import errno
import html
import io
import os
import sys

import matplotlib.pyplot as plt

from .tables import read_csv, scaled_by_maximum

# The style of the study pages (the report has its own, wider one).
STUDY_PAGE_STYLE = ("body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em}img{max-width:100%}"
                    "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:2px 8px;font-size:13px}")


def png(fig):
    """The figure as a data: URL of a PNG (closed afterwards)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def fmt(v, digits=4):
    """A table cell: "–" for a missing value, numbers to `digits` significant digits, text escaped."""
    if v is None:
        return "–"
    if isinstance(v, (int, float)):
        return f"{v:.{digits}g}"
    return html.escape(str(v))


def scaled_profile(path):
    """(r, value / max |value|) of a profile table, or None where the file is
    missing or the profile is all zero."""
    if not os.path.isfile(path):
        return None
    profile = read_csv(path)
    shape = scaled_by_maximum(profile["value"])
    return None if shape is None else (profile["r"], shape)


def scaled_profiles_figure(curves, title=None):
    """One axes of profiles scaled by their maximum, coloured in order along
    viridis; curves: [(r, scaled values, label)]."""
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    cmap = plt.get_cmap("viridis")
    for k, (r, shape, label) in enumerate(curves):
        ax.plot(r, shape, color=cmap(k / max(1, len(curves) - 1)), label=label)
    ax.set_xlabel("r [d]")
    ax.set_ylabel("profile / its maximum")
    if title:
        ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return fig


def mark_linear_regime(ax, lin, colour):
    """A force sweep's linear regime (study.json "linear_regime" of a source):
    its force range shaded, its mean F_B/F_app dashed across it."""
    if not lin:
        return
    ax.axvspan(lin["force_lo"], lin["force_hi"], color=colour, alpha=0.08)
    ax.hlines(lin["mean_ratio"], lin["force_lo"], lin["force_hi"], colors=None if colour is None else [colour],
              linestyles="--", lw=1)


def linear_regime_text(lin):
    """A table cell for a linear regime, "none" where the sweep has none."""
    if not lin:
        return "none"
    return "{} to {} mg ({} runs), mean F_B/F_app {}".format(fmt(lin["force_lo"]), fmt(lin["force_hi"]), lin["runs"],
                                                             fmt(lin["mean_ratio"]))


def write_page(out, page):
    """Writes the page through a temporary name. A failure is named with its
    cause in words and exits 3 (the page was not written)."""
    tmp = out + ".tmp"
    try:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(page)
        os.replace(tmp, out)
    except OSError as e:
        cause = {errno.ENOSPC: "the disk is full (ENOSPC)", errno.EDQUOT: "the disk quota is used up (EDQUOT)",
                 errno.EFBIG: "the file would exceed the size limit (EFBIG)"}.get(e.errno, e.strerror)
        print(f"error: {tmp}: cannot write: {cause}", file=sys.stderr)
        try:
            os.remove(tmp)
        except OSError:
            pass
        sys.exit(3)
