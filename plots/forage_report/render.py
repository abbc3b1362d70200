"""Output in one place: Markdown tables, CSV files, written atomically (a temporary file
renamed), and the figure style."""

import csv
import io
import math
import os
import zlib

import forage_results as R


def md_escape(s):
    return str(s).replace("|", "\\|")


def md_table(headers, rows):
    """A Markdown table: one header row, then one row per sequence of cells."""
    out = ["| " + " | ".join(md_escape(h) for h in headers) + " |",
           "|" + "---|" * len(headers)]
    out += ["| " + " | ".join(md_escape(c) for c in r) + " |" for r in rows]
    return "\n".join(out) + "\n"


def write_text(path, text):
    """Write text to path through a temporary file in the same directory, then rename."""
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    tmp = os.path.join(d, "." + os.path.basename(path) + ".tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def write_csv(path, fields, rows):
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n", extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow(r)
    write_text(path, buf.getvalue())


# ---- figures ------------------------------------------------------------------------
# Every figure module draws through these: one style, one way to save, one colour, marker
# and hatch per approach, error bars that say why where an interval is undefined.

class ByApproach(dict):
    """{approach: value} that answers an approach it does not list with fallback(name), so
    that a new approach never raises KeyError."""

    def __init__(self, values, fallback):
        super().__init__(values)
        self._fallback = fallback

    def __missing__(self, approach):
        return self._fallback(str(approach))


def _spare(options):
    return lambda name: options[zlib.crc32(name.encode()) % len(options)]


# Each approach's colour, marker and hatch from its row; an approach without one (an
# external team) gets a spare one, the same every time.
_ROWS = R.schema.SCHEMA.approaches  # config/approaches.h, through schema.json
APPROACH_COLOUR = ByApproach({a["name"]: a["colour"] for a in _ROWS},
                             _spare(("#D55E00", "#56B4E9", "#F0E442", "#444444")))
APPROACH_MARKER = ByApproach({a["name"]: a["marker"] for a in _ROWS}, _spare(("v", "P", "X", "h")))
APPROACH_HATCH = ByApproach({a["name"]: a["hatch"] for a in _ROWS},
                            _spare(("++", "oo", "--", "||")))

# External entries (teams trained outside forage) where a figure shows them beside forage's
# approaches: markers none of the approaches has, colours none of them has, taken in order.
EXTERNAL_MARKERS = ("*", "P", "X", "h", "p", "8")
EXTERNAL_COLOURS = ("#D55E00", "#444444", "#56B4E9", "#8C510A")
assert not set(EXTERNAL_MARKERS) & {a["marker"] for a in _ROWS}
assert not set(EXTERNAL_COLOURS) & {a["colour"] for a in _ROWS}


def tint(colour, amount=0.6):
    """colour (a "#rrggbb") mixed with white, amount of the way: a half fill."""
    rgb = [int(colour[i:i + 2], 16) for i in (1, 3, 5)]
    return "#" + "".join("%02x" % round(c + (255 - c) * amount) for c in rgb)


# The team and the greedy adversaries in the bar figures.
TEAM = dict(facecolor="white", edgecolor="black", hatch="////", label="team (leader + allies)")
ADV = dict(facecolor="0.65", edgecolor="black", hatch="....", label="adversaries (greedy)")
ERR = dict(ecolor="black", capsize=3, elinewidth=0.9, capthick=0.9, zorder=5)
SEED_MARK = dict(marker="o", s=10, facecolors="none", edgecolors="black", linewidths=0.6,
                 zorder=4)
GRID = dict(color="0.88", linewidth=0.6, zorder=0)


def style():
    """The one figure style (matplotlib rcParams)."""
    import matplotlib
    matplotlib.rcParams.update({
        "font.size": 9, "axes.titlesize": 9, "axes.labelsize": 9, "legend.fontsize": 8,
        "xtick.labelsize": 8, "ytick.labelsize": 8, "figure.titlesize": 10,
        "hatch.linewidth": 0.6, "axes.spines.top": False, "axes.spines.right": False,
        "legend.frameon": False, "savefig.dpi": 150, "figure.dpi": 100,
        "pdf.fonttype": 42, "svg.hashsalt": "forage"})


def pyplot():
    """matplotlib.pyplot on the Agg backend, in the style."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    style()
    return plt


def save(fig, out_prefix, formats=("png", "pdf"), tight=False, dpi=None):
    """OUT_PREFIX.png and .pdf, each written to a temporary file and renamed (a reader never
    sees half a figure); the PDF without a creation date, so the bytes repeat. Closes fig;
    returns the paths written."""
    import matplotlib.pyplot as plt
    d = os.path.dirname(os.path.abspath(out_prefix))
    os.makedirs(d, exist_ok=True)
    paths = []
    for ext in formats:
        path = out_prefix + "." + ext
        tmp = os.path.join(d, "." + os.path.basename(path) + ".tmp")
        kw = {"metadata": {"CreationDate": None}} if ext == "pdf" else {}
        if tight:
            kw["bbox_inches"] = "tight"
        if dpi:
            kw["dpi"] = dpi
        fig.savefig(tmp, format=ext, **kw)
        os.replace(tmp, path)
        paths.append(path)
    plt.close(fig)
    return paths


def seeds(n):
    """'n = 10 seeds' ('n = 5-10 seeds' for a range; a sequence of counts or one count)."""
    ns = sorted({int(x) for x in (n if hasattr(n, "__iter__") else [n])})
    if not ns:
        return "n = 0 seeds"
    if len(ns) == 1:
        return "n = %d seed%s" % (ns[0], "" if ns[0] == 1 else "s")
    return "n = %d-%d seeds" % (ns[0], ns[-1])


def why(ci, short=False):
    """The reason an interval is not drawn ('too few seeds\n(n = 2, need 3)'; short: 'too
    few seeds'), or '' when it is."""
    if ci.defined() and not ci.why:
        return ""
    if short:
        return "too few seeds" if ci.why.startswith("too few seeds") else (ci.why or "no CI")
    if ci.why.startswith("too few seeds ("):  # "too few seeds (2, need 3)"
        return "too few seeds\n(n = %s)" % ci.why[len("too few seeds ("):].rstrip(")")
    if ci.why.startswith("too few seeds"):
        return "too few seeds\n(n = %d)" % ci.n
    return ci.why or "no CI"


def ci_bars(ax, xs, cis, horizontal=False, note=True, fontsize=6.5, **kw):
    """Error bars of the intervals that are defined. Where one is not, no bar but its reason
    (too few seeds, unbounded), when note is set: upright at the foot of the axes under a
    vertical bar, beside the estimate of a horizontal one."""
    import matplotlib.transforms as mtransforms
    style_ = dict(ERR, **kw)
    for x, ci in zip(xs, cis):
        if ci.defined() and all(map(_finite, (ci.lo, ci.hi))):
            # An interval of no spread is est +- a rounding error: no negative bar.
            e = [[max(0.0, ci.est - ci.lo)], [max(0.0, ci.hi - ci.est)]]
            if horizontal:
                ax.errorbar(ci.est, x, xerr=e, fmt="none", **style_)
            else:
                ax.errorbar(x, ci.est, yerr=e, fmt="none", **style_)
        if not note or not why(ci) or (ci.defined() and ci.why == "no spread"):
            continue
        box = dict(facecolor="white", edgecolor="none", alpha=0.85, pad=1.0)
        if horizontal:
            if _finite(ci.est):
                ax.annotate(why(ci, short=True), (ci.est, x), xytext=(0, 5),
                            textcoords="offset points", ha="center", va="bottom",
                            fontsize=fontsize, color="0.25", zorder=6, bbox=box)
        else:
            t = mtransforms.blended_transform_factory(ax.transData, ax.transAxes)
            ax.text(x, 0.02, why(ci, short=True), transform=t, rotation=90, ha="center",
                    va="bottom", fontsize=fontsize, color="0.25", zorder=6, bbox=box)


def dodge(xs, apart):
    """Shifts that put every two of xs at least `apart` apart (a 1-D beeswarm): each run of
    points closer than that is spread evenly about its centre, in the order of xs (ties in
    their given order). xs and apart in one unit (a display's points)."""
    # One run a point, in order; two adjacent runs closer than apart merge, until none is.
    runs = [[i] for i in sorted(range(len(xs)), key=lambda i: xs[i])]
    centre = lambda run: sum(xs[i] for i in run) / len(run)
    half = lambda run: apart * (len(run) - 1) / 2.0
    merged = True
    while merged:
        merged = False
        for k in range(len(runs) - 1):
            a, b = runs[k], runs[k + 1]
            if (centre(b) - half(b)) - (centre(a) + half(a)) < apart - 1e-9:
                runs[k:k + 2] = [a + b]
                merged = True
                break
    shift = [0.0] * len(xs)
    for run in runs:
        for j, i in enumerate(run):
            shift[i] = centre(run) - half(run) + apart * j - xs[i]
    return shift


def zero_log_span(values, default_lo=6):
    """(lo, hi, x0) of a log axis over the positive values: its decades lo..hi, and x0, a
    decade below lo, where a 0 (which has no place on a log axis) is drawn."""
    nz = [v for v in values if v > 0]
    lo = math.floor(math.log10(min(nz))) if nz else default_lo
    hi = math.ceil(math.log10(max(nz))) if nz else lo + 1
    return lo, hi, 10.0 ** (lo - 1)


def zero_log_axis(ax, lo, hi):
    """The ticks of zero_log_span's axis ("0" at x0, then the decades) and the break (//)
    between the 0 and the first decade."""
    from matplotlib.ticker import FixedLocator, NullLocator
    ax.xaxis.set_major_locator(FixedLocator([10.0 ** (lo - 1)] + [10.0 ** d for d in range(lo, hi + 1)]))
    ax.xaxis.set_minor_locator(NullLocator())
    ax.set_xticklabels(["0"] + ["$10^{%d}$" % d for d in range(lo, hi + 1)])
    xbreak = 10.0 ** (lo - 0.5)
    ax.axvline(xbreak, color="0.6", linestyle=":", linewidth=0.8, zorder=0)
    ax.annotate("//", (xbreak, 0), xycoords=("data", "axes fraction"), ha="center",
                va="center", fontsize=10, annotation_clip=False,
                bbox=dict(facecolor="white", edgecolor="none", pad=0.5))  # the break mark


def _finite(v):
    return v is not None and v == v and abs(v) != float("inf")

