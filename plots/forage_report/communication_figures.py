"""The communication study's figures (plots/out/communication/), drawn from
communication.cell_rows (no file is read here):

    channel   model sharing's win rate per seed over the channel: precision x loss, and
              the sparse shares (top_fraction), each cell's mean with its 95% t interval
    bytes     the same cells' mean win rate against the bytes a training episode sends
              (log scale), beside the approaches with perfect robots (limits/*,none), with
              the Pareto frontier of all of them
    limits    each approach's win rate per seed with perfect robots, sensor noise and
              actuator failure

A cell without runs is left out; a figure without any cell is not drawn."""

import math
import os

import numpy as np

from . import pareto, render

EXPLORATORY = "exploratory (docs/communication-plan.md)"
# Colours and markers no approach has (render's rows), so the approaches drawn beside the
# channel's cells are told apart from them.
LOSS_COLOURS = {"loss-0": "#000000", "loss-0.25": "#56B4E9", "loss-0.5": "#D55E00"}
PRECISION_MARKERS = {"fp32": "h", "fp16": "p", "int8": "v"}
SPARSE_MARKER, SPARSE_COLOUR = "X", "0.35"
# The bytes figure's markers (points squared) and the least distance between two of them
# (points): more than a marker's and a cap's width, so no bar hides behind another.
MARKER_AREA, POINTS_APART = 36, 8


def _jitter(n, width):
    return np.linspace(-width, width, n) if n > 1 else np.zeros(n)


def _strip(ax, xs, rows, colours):
    """Per row at its x: the seeds (open markers), the mean (a bar) and its interval."""
    for x, r, c in zip(xs, rows, colours):
        v = np.sort(r["values"])
        ax.scatter(x + _jitter(len(v), 0.16), v, s=12, facecolors="white", edgecolors=c,
                   linewidths=0.9, zorder=4)
        ci = r["win"]
        if not math.isnan(ci.est):
            ax.plot([x - 0.28, x + 0.28], [ci.est] * 2, color="black", linewidth=1.5, zorder=5)
        render.ci_bars(ax, [x + 0.3], [ci], capsize=3)


def _axes_common(ax, labels):
    ax.axhline(50, color="black", linestyle="--", linewidth=0.8, zorder=1)
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(labels)
    ax.set_xlim(-0.6, len(labels) - 0.4)
    ax.set_ylim(-3, 103)
    ax.grid(axis="y", **render.GRID)
    ax.set_axisbelow(True)


def _label(r, name):
    return "%s\n(n=%d)" % (name, r["n"])


def progress(st, families):
    """A title line while one of families is undecided, what it lacks ("" once every one is
    decided): a figure of a study still running says so."""
    states = {f: st.families.get(f, "not run") for f in families}
    lack = {f: v for f, v in states.items() if v != "decided"}
    if not lack:
        return ""
    if all(v.startswith("in progress: ") for v in lack.values()):
        return "in progress, no verdict yet: %s\n" % "; ".join(
            "%s %s" % (f, v[len("in progress: "):]) for f, v in lack.items())
    return "no verdict: %s\n" % "; ".join("%s %s" % (f, v) for f, v in lack.items())


def draw_channel(rows, prefix, note=""):
    plt = render.pyplot()
    ch = [r for r in rows if r["cell"].startswith("channel/") and r["n"]]
    sp = [r for r in rows if r["cell"].startswith("sparse/") and r["n"]]
    panels = [p for p in (ch, sp) if p]
    fig, axes = plt.subplots(1, len(panels), figsize=(max(1.0 * sum(len(p) for p in panels) + 2.4, 8.4), 4.6),
                             sharey=True, squeeze=False,
                             gridspec_kw={"width_ratios": [len(p) for p in panels]})
    for ax, p in zip(axes[0], panels):
        if p is ch:
            parts = [r["cell"].split("/", 1)[1].split(",") for r in p]
            colours = [LOSS_COLOURS.get(loss, "0.3") for _, loss in parts]
            labels = [_label(r, "%s\n%s" % tuple(pt)) for r, pt in zip(p, parts)]
            ax.set_title("precision x loss (10 x 40)")
        else:
            colours = ["0.25"] * len(p)
            labels = [_label(r, r["cell"].split("/", 1)[1]) for r in p]
            ax.set_title("sparse shares: top fraction\n(fp32, no loss)")
        _strip(ax, range(len(p)), p, colours)
        _axes_common(ax, labels)
        ax.tick_params(axis="x", labelsize=7)
    axes[0][0].set_ylabel("evaluation episodes won by the team (%)")
    fig.suptitle("Model sharing over a limited channel, %s\n%sone marker per seed; bar: mean "
                 "over seeds with its 95%% t CI (right of the seeds); dashed: half the episodes"
                 % (EXPLORATORY, note))
    fig.tight_layout()
    return render.save(fig, prefix)


def bytes_points(rows):
    """The bytes figure's points: the channel and sparse cells, the approaches with perfect
    robots (limits/<approach>,none) and another study's (confirmatory/<approach>), each
    {label, kind, bytes (per training episode, mean), win (CI), n}; sparse/top-1 and
    limits/sharing-10x40,none are channel/fp32,loss-0."""
    pts = []
    for r in rows:
        cell, n = r["cell"], r["n"]
        b = r["bytes_per_episode"][~np.isnan(r["bytes_per_episode"])] if n else []
        if not n or not len(b) or math.isnan(r["win"].est) or cell in SHARED:
            continue
        short = cell.split("/", 1)[1]
        if cell.startswith("channel/"):
            kind, label = "channel", short.replace(",", ", ")
        elif cell.startswith("sparse/"):
            kind, label = "sparse", short
        elif cell.startswith("limits/") and short.endswith(",none"):
            kind, label = "approach", short.split(",")[0]
        elif cell.startswith("confirmatory/"):
            kind, label = "reference", short
        else:
            continue
        pts.append({"cell": cell, "kind": kind, "label": label, "bytes": float(np.mean(b)),
                    "win": r["win"], "n": n, "seeds": r.get("seeds", [])})
    return pts


def frontier(pts):
    """The cells on the Pareto frontier of wins against bytes (pareto.frontier's rule)."""
    on = pareto.frontier([p["bytes"] for p in pts], [p["win"].est for p in pts])
    return {pts[i]["cell"] for i in on}


def _marker(p):
    if p["kind"] == "channel":
        prec, loss = p["label"].split(", ")
        return PRECISION_MARKERS.get(prec, "o"), LOSS_COLOURS.get(loss, "0.3")
    if p["kind"] == "sparse":
        return SPARSE_MARKER, SPARSE_COLOUR
    a = "sharing" if p["label"].startswith("sharing") else p["label"]
    return render.APPROACH_MARKER[a], render.APPROACH_COLOUR[a]


def _short(p, most):
    """The suffix ' (n = k)' for a cell with fewer seeds than the most (a study in
    progress): the title's range cannot tie an n to a cell."""
    return " (n = %d)" % p["n"] if p["n"] < most else ""


def _legend(p, most):
    if p["kind"] == "reference":  # another study's seeds: its n and seeds in its own label
        s = p["seeds"]
        return "%s, perfect robots\n(confirmatory study, n = %d,\nseeds %d-%d)" % (
            p["label"], p["n"], min(s), max(s))
    if p["kind"] == "sparse":  # one entry for every k: each k's n is in its annotation
        return "sparse (fp32, no loss)"
    label = p["label"] if p["kind"] == "channel" else "%s, perfect robots" % p["label"]
    return label + _short(p, most)


def _apart(ax, fig, xs):
    """A transform per point: the data's, shifted on the display so that no two markers are
    closer than POINTS_APART (render.dodge): the losses of one precision send the same bytes
    (a lost share was sent), and a sparse share may send about what int8 does."""
    from matplotlib.transforms import ScaledTranslation
    lo, hi = (math.log10(v) for v in ax.get_xlim())
    per_decade = fig.get_figwidth() * 72.0 * ax.get_position().width / (hi - lo)
    shifts = render.dodge([math.log10(x) * per_decade for x in xs], POINTS_APART)
    return [ax.transData + ScaledTranslation(dx / 72.0, 0, fig.dpi_scale_trans) for dx in shifts]


def draw_bytes(rows, prefix, note=""):
    """Wins against the bytes a training episode sends (log), the approaches that send
    nothing at a "0" left of a break, and the Pareto frontier of all the points."""
    plt = render.pyplot()
    pts = bytes_points(rows)
    if not pts:
        return []
    lo, hi, x0 = render.zero_log_span([p["bytes"] for p in pts], default_lo=3)  # x0: "0 bytes"
    on = frontier(pts)
    fig, ax = plt.subplots(figsize=(10.0, 4.8))
    ax.set_xscale("log")
    ax.set_xlim(10.0 ** (lo - 1.5), 10.0 ** (hi + 0.3))
    xs = [p["bytes"] if p["bytes"] > 0 else x0 for p in pts]
    own = [p["n"] for p in pts if p["kind"] != "reference"]
    most, seen = max(own, default=0), set()
    for p, x, at in zip(pts, xs, _apart(ax, fig, xs)):
        marker, colour = _marker(p)
        label = _legend(p, most)
        ax.errorbar([x], [p["win"].est], yerr=np.array(p["win"].err()).reshape(2, 1), fmt="none",
                    transform=at, **render.ERR)
        # Beneath its bar, and hollow off the frontier: an interval narrower than the
        # marker still shows.
        ax.scatter([x], [p["win"].est], s=MARKER_AREA, marker=marker, linewidths=1.2, zorder=4,
                   facecolors=colour if p["cell"] in on else "none", edgecolors=colour,
                   label=None if label in seen else label, transform=at)
        seen.add(label)
        if p["kind"] == "sparse":
            # Above its bar's top and ending left of it: neither the bar nor the channel
            # cells, which send more bytes (to the right), cross the label.
            top = p["win"].hi if p["win"].defined() else p["win"].est
            ax.annotate(p["label"] + _short(p, most), (x, top), xycoords=at, xytext=(-3, 3),
                        textcoords="offset points", ha="right", va="bottom", fontsize=6.5,
                        color="0.25")
    front = sorted((p for p in pts if p["cell"] in on), key=lambda p: p["bytes"])
    fx = [p["bytes"] if p["bytes"] > 0 else x0 for p in front] + [10.0 ** (hi + 0.3)]
    ys = [p["win"].est for p in front]
    ax.step(fx, ys + ys[-1:], where="post", color="0.4", linestyle="--", linewidth=0.9,
            zorder=2, label="Pareto frontier")
    render.zero_log_axis(ax, lo, hi)
    ax.set_ylim(-3, 103)
    ax.axhline(50, color="black", linestyle=":", linewidth=0.7, zorder=1)
    ax.set_xlabel("bytes sent per training episode (mean; log): (cost.csv bytes_shared +\n"
                  "central_obs_bytes) / training episodes; left of // : 0 bytes, nothing sent")
    ax.set_ylabel("evaluation episodes won (%, mean with 95% t CI)")
    ax.set_title("Wins against the bytes sent, %s a cell, %s\n%sfilled: on the Pareto "
                 "frontier (drawn at the bytes); points closer than a marker are drawn side by "
                 "side" % (render.seeds(own), EXPLORATORY, note))
    ax.grid(**render.GRID)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    fig.tight_layout()
    return render.save(fig, prefix)


def draw_limits(rows, prefix, note=""):
    plt = render.pyplot()
    mine = [r for r in rows if r["cell"].startswith("limits/") and r["n"]]
    approaches = list(dict.fromkeys(r["cell"].split("/", 1)[1].split(",")[0] for r in mine))
    fig, axes = plt.subplots(1, len(approaches), figsize=(max(2.3 * len(approaches) + 1.2, 8.4), 4.4),
                             sharey=True, squeeze=False)
    for ax, a in zip(axes[0], approaches):
        p = [r for r in mine if r["cell"].split("/", 1)[1].split(",")[0] == a]
        approach = "sharing" if a.startswith("sharing") else a
        _strip(ax, range(len(p)), p, [render.APPROACH_COLOUR[approach]] * len(p))
        _axes_common(ax, [_label(r, r["cell"].split(",", 1)[1]) for r in p])
        ax.set_title(a)
        ax.tick_params(axis="x", labelsize=7)
    axes[0][0].set_ylabel("evaluation episodes won by the team (%)")
    fig.suptitle("Limited robots (limits apply to the team and the adversaries), %s\n%sone "
                 "marker per seed; bar: mean with its 95%% t CI; dashed: half the episodes"
                 % (EXPLORATORY, note))
    fig.tight_layout()
    return render.save(fig, prefix)


# The cells that are channel/fp32,loss-0's runs under other names: a suite whose only
# cell with runs is one of them has not run.
SHARED = ("sparse/top-1", "limits/sharing-10x40,none")


def ran(rows, prefix):
    """The rows of the suite's cells (cell names starting with prefix), or [] when none but
    a shared perfect cell has runs."""
    mine = [r for r in rows if r["cell"].startswith(prefix)]
    return mine if any(r["n"] and r["cell"] not in SHARED for r in mine) else []


def draw(plan, st, rows, out, reference=()):
    """Every figure with data under out; returns the paths written. reference: rows of
    another study's cells (communication.reference_rows) for the bytes figure."""
    written = []
    channel = ran(rows, "channel/") + ran(rows, "sparse/")
    limits = ran(rows, "limits/")
    if channel:
        written += draw_channel(channel, os.path.join(out, "channel"), progress(st, ["channel"]))
        written += draw_bytes(channel + limits + list(reference), os.path.join(out, "bytes"),
                              progress(st, ["channel"] + (["limits"] if limits else [])))
    if limits:
        written += draw_limits(limits, os.path.join(out, "limits"), progress(st, ["limits"]))
    return written
