"""Success per unit of compute: evaluation wins against training cost, with the Pareto
frontier (beyond the paper).

    python3 -m forage_report pareto --root results --out plots/out [--lr 0.001]
        [--compare-split 10,40] [--suites sharing,approaches,paper-lr]

The paper compares its approaches by wins alone; what each win costs is left out. Here
every approach (model sharing at the comparison split, MARL, centralised DQN, parameter
sharing where present) and every sharing split is one point: the team's evaluation wins
(mean over seeds, 95% t interval, forage_report.stats) against

  - the training CPU seconds of a run (cost.csv `train_cpu_s`, mean over the seeds made
    together with its t interval as a horizontal bar), on a linear axis broken (//) where a wide gap separates the
    points (MARL trains several times longer than the rest, which would otherwise squeeze
    the sharing splits into a corner), and
  - the bytes communicated in a training (cost.csv `bytes_shared + central_obs_bytes`, a
    count of the cost model, the same for every seed), on a log axis.

MARL and parameter sharing communicate nothing in the simulation, and 0 has no place on a
log axis: they are drawn at a tick marked "0" left of a break (//) in the log axis, and the
frontier starts from them. The Pareto frontier of each panel (the most wins at most that
cost) is the dashed staircase; filled markers are on it, hollow ones are dominated (another
point wins as many or more at no more cost, one of the two strictly). The legend states
each approach's seeds (n); an interval from fewer than stats.MIN_SEEDS seeds is not drawn ("no
CI" in the label).

External entries (teams trained outside forage, played by forage_env.evaluate on the same
evaluation worlds: forage_results.same_world) are drawn beside them at every learning rate
(they have none), each with a marker of its own, half-filled, labelled "<name> (external)",
with the same intervals (wins over seeds; their training CPU seconds and bytes as their
makers reported them in cost.csv, over all their seeds). They are on no frontier and move
none: the frontier is forage's runs'. An external run of another world is left out with a
note naming it.

Writes OUT/pareto.png and .pdf (the main learning rate; every other learning rate in the
root gets pareto_lr<lr>.png/.pdf), OUT/pareto.csv (one row per point and learning rate) and
OUT/pareto.md (the table of wins per CPU hour and per MB communicated, which
the claims report puts at the end of its report through report_section()). Runs are grouped
by their manifests' config through plots/forage_results, never by directory names. A root
without complete runs is a one-line error (exit 1).
"""

import argparse
import csv
import io
import math
import os
import sys

import numpy as np

import forage_results as R

from . import render
from . import stats as S

MB = 1e6  # bytes in a megabyte (decimal) for wins per MB
CSV_FIELDS = ("approach", "split", "lr", "seeds", "cpu_seeds", "wins_mean", "wins_lo", "wins_hi",
              "train_cpu_s_mean", "train_cpu_s_lo", "train_cpu_s_hi", "bytes",
              "wins_per_cpu_hour", "wins_per_mb", "frontier_cpu", "frontier_bytes")
# pareto.csv's columns after CSV_FIELDS when external entries are in it: 1 for an external
# entry (its lr empty: it has none; its costs as reported; no frontier) and the learning
# rate of the points it is shown beside.
EXTERNAL_FIELDS = ("external", "beside_lr")


# ------------------------------------------------------------------------------ points

def run_cost(run):
    """(train_cpu_s, bytes communicated) of one run from its cost.csv, or None."""
    c = run.cost
    if not c or c.get("train_cpu_s") is None or math.isnan(c["train_cpu_s"]):
        return None
    return c["train_cpu_s"], c.get("bytes_shared", 0.0) + c.get("central_obs_bytes", 0.0)


def point_groups(res, lr, split):
    """[(approach, runs)]: the approaches at the comparison split (sharing, MARL,
    centralised, shared-dqn where present), then the other sharing splits."""
    groups = list(res.approach_groups(lr, split))
    groups += [("sharing", res.groups[k]) for k in res.sharing_splits(lr)
               if (k.lifetimes, k.epl) != tuple(split)]
    return groups


def frontier(costs, wins):
    """Indices of the points on the Pareto frontier: no other point wins as many or more at
    no more cost, one of the two strictly (of exact ties in both, the first). NaN costs or
    wins are never on it."""
    order = sorted((i for i in range(len(costs))
                    if not (math.isnan(costs[i]) or math.isnan(wins[i]))),
                   key=lambda i: (costs[i], -wins[i], i))
    on, best = set(), -math.inf
    for i in order:
        if wins[i] > best:
            on.add(i)
            best = wins[i]
    return on


def _point(approach, used, w, cpu, b, lr, external=False):
    """One point's dict from its runs' wins, CPU seconds and bytes."""
    wc, cc = S.mean_ci(np.array(w)), S.mean_ci(np.array(cpu))
    nbytes = float(np.mean(b))
    key = used[0].key
    return {
        "approach": approach, "split": key.split() or "", "lr": None if external else lr,
        "beside_lr": lr, "external": int(external), "seeds": len(used), "cpu_seeds": len(cpu),
        "label": key.label().replace(" x ", "x"), "runs": used,
        "wins_ci": wc, "cpu_ci": cc,
        "wins_mean": wc.est, "wins_lo": wc.lo, "wins_hi": wc.hi,
        "train_cpu_s_mean": cc.est, "train_cpu_s_lo": cc.lo, "train_cpu_s_hi": cc.hi,
        "bytes": nbytes,
        # Ratios of the means over seeds (the cost of the average win).
        "wins_per_cpu_hour": wc.est / (cc.est / 3600.0) if cc.est > 0 else math.nan,
        "wins_per_mb": wc.est / (nbytes / MB) if nbytes > 0 else math.nan,
        "eval_episodes": max(r.eval_episodes for r in used),
    }


def _costed(runs, notes, what="the Pareto points"):
    """(runs, wins, (CPU s, bytes)) of the runs with both an evaluation and cost.csv; the
    others are left out with a note in notes."""
    used, w, c = [], [], []
    for r in runs:
        ew, rc = R.eval_wins(r), run_cost(r)
        if ew is None or rc is None:
            if notes is not None:
                notes.append("%s: no %s, left out of %s" % (
                    r.path, "evaluation" if ew is None else "cost.csv train_cpu_s", what))
            continue
        used.append(r)
        w.append(ew[0])
        c.append(rc)
    return used, w, c


def external_points(res, lr, notes=None):
    """One dict per external entry (points()' keys; `external` 1, `lr` None, `beside_lr`
    lr), shown beside the points at lr: wins over its seeds and its training CPU seconds
    and bytes as reported in its cost.csv, over all its seeds (not made together with
    forage's runs, nor on its machine); on no frontier (frontier_* None)."""
    out = []
    for key, runs in res.external_entries():
        used, w, c = _costed(runs, notes, "the Pareto points (external)")
        if not used:
            continue
        p = _point(key.approach, used, w, [x[0] for x in c], [x[1] for x in c], lr, True)
        p["frontier_cpu"] = p["frontier_bytes"] = None
        out.append(p)
    return out


def points(res, lr, split, notes=None):
    """One dict per point at a learning rate (CSV_FIELDS, plus `label`, `runs` and the CIs
    `wins_ci`, `cpu_ci`). A seed counts when it has both its evaluation and cost.csv; a
    seed without cost.csv is left out with a note in `notes`. The external entries are
    external_points()'s, not these."""
    out = []
    groups = point_groups(res, lr, split)
    # CPU seconds compared between points come from runs made together: one CPU model and
    # the seeds every point has on it (seed suites add seeds later, maybe on other hardware).
    timed = {id(r) for g in R.common_seeds(runs for _, runs in groups) for r in g}
    for approach, runs in groups:
        used, w, cpu, b = [], [], [], []
        for r in runs:
            ew, c = R.eval_wins(r), run_cost(r)
            if ew is None or c is None:
                if notes is not None:
                    notes.append("%s: no %s, left out of the Pareto points" % (
                        r.path, "evaluation" if ew is None else "cost.csv train_cpu_s"))
                continue
            used.append(r)
            w.append(ew[0])
            if id(r) in timed:
                cpu.append(c[0])
            b.append(c[1])
        if not used:
            continue
        out.append(_point(approach, used, w, cpu, b, lr))
    on_cpu = frontier([p["train_cpu_s_mean"] for p in out], [p["wins_mean"] for p in out])
    on_bytes = frontier([p["bytes"] for p in out], [p["wins_mean"] for p in out])
    for i, p in enumerate(out):
        p["frontier_cpu"] = int(i in on_cpu)
        p["frontier_bytes"] = int(i in on_bytes)
    return out


def rows(res, lrs, split, notes=None):
    """points() at each learning rate of lrs present in the root, in that order, each
    followed by the external entries (external_points(), the same at every learning rate;
    their notes once)."""
    out = []
    for i, lr in enumerate(x for x in lrs if res.has_lr(x)):
        lr_in_root = next(x for x in res.lrs() if np.isclose(x, lr))
        pts = points(res, lr_in_root, split, notes)
        if pts:
            out += pts + external_points(res, lr_in_root, notes if i == 0 else None)
    return out


def _beside(p, lr):
    """Whether point p is shown at learning rate lr (an external entry at every one)."""
    return np.isclose(p["beside_lr"], lr)


# ------------------------------------------------------------------------------ tables

def write_csv(path, pts):
    """pareto.csv: CSV_FIELDS, and EXTERNAL_FIELDS when an external entry is among pts."""
    fields = CSV_FIELDS + (EXTERNAL_FIELDS if any(p.get("external") for p in pts) else ())
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(fields)
    for p in pts:
        w.writerow([R.csv_cell(p.get(k)) for k in fields])
    render.write_text(path, buf.getvalue())


def _num(v, digits):
    return "-" if v is None or math.isnan(v) else ("{:,.%df}" % digits).format(v)


def _sig(v):
    return "-" if v is None or math.isnan(v) else "%.3g" % v


def table_lines(pts):
    """The markdown table of the points: wins, CPU, bytes, wins per CPU hour and per MB."""
    L = ["| approach | split | lr | seeds | wins [95% CI] | training CPU s [95% CI] | bytes "
         "communicated | wins per CPU hour | wins per MB | on the frontier |",
         "|---|---|---|---|---|---|---|---|---|---|"]
    for p in pts:
        front = [n for n, k in (("CPU", "frontier_cpu"), ("bytes", "frontier_bytes")) if p[k]]
        seeds = str(p["seeds"]) if p["seeds"] == p["cpu_seeds"] else "%d (CPU: %d)" % (
            p["seeds"], p["cpu_seeds"])
        if p.get("external"):
            L.append("| %s | - | none (beside %g) | %s | %s | %s (reported) | %s (reported) | "
                     "%s | %s | - (external) |" % (
                         render.md_escape(p["label"]), p["beside_lr"], seeds, p["wins_ci"].fmt(1),
                         p["cpu_ci"].fmt(1), _num(p["bytes"], 0),
                         _num(p["wins_per_cpu_hour"], 0), _sig(p["wins_per_mb"])))
            continue
        L.append("| %s | %s | %g | %s | %s | %s | %s | %s | %s | %s |" % (
            R.APPROACH_SHORT.get(p["approach"], p["approach"]), p["split"] or "-", p["lr"],
            seeds, p["wins_ci"].fmt(1), p["cpu_ci"].fmt(1), _num(p["bytes"], 0),
            _num(p["wins_per_cpu_hour"], 0), _sig(p["wins_per_mb"]),
            ", ".join(front) or "-"))
    return L


EXPLAIN = ("Wins = the team's evaluation wins (episodes where it collects more than the "
           "adversaries, of E), mean over seeds; intervals: 95%% t intervals over seeds "
           "(forage_report.stats; none from fewer than %d seeds); training CPU s = cost.csv train_cpu_s, mean "
           "over the runs made together (one CPU model, the seeds every point has on it; their "
           "count in brackets where it is fewer), since CPU time depends on the hardware; bytes "
           "communicated = bytes_shared + central_obs_bytes (the cost model's count, equal for "
           "every seed). Wins per CPU hour = mean wins / (mean CPU s / 3600) and wins per MB = "
           "mean wins / (bytes / 10^6): ratios of the means over seeds; `-` where nothing is "
           "communicated (MARL, parameter sharing). On the frontier: no other point at that "
           "learning rate wins as many or more at no more cost (CPU, or bytes), one of the "
           "two strictly (of exact ties, the first listed). CPU time depends on the "
           "machine and its load; bytes do not. Figure: `pareto.png` (forage_report pareto)."
           % S.MIN_SEEDS)


EXPLAIN_EXTERNAL = ("External entries (`<name> (external)`: teams trained outside forage and "
                    "played by forage_env.evaluate on the same evaluation worlds, exploratory, "
                    "part of no claim) are listed after the points of every learning rate "
                    "(they have none): their wins with the same intervals; their training CPU s "
                    "and bytes as their makers reported them in cost.csv (`reported`: measured "
                    "elsewhere, on another machine maybe, over all their seeds, not made "
                    "together with forage's runs); they are on no frontier and move none.")


def left_out_lines(res):
    """The external runs load_root left out (another world), one line each, or []."""
    if not res.external_left_out:
        return []
    return ["External runs left out (another world than the runs shown):", ""] + [
        "- %s: %s" % (path, render.md_escape(why)) for path, why in res.external_left_out] + [""]


def report_section(res, lrs, split, heading="## Success per unit of compute (beyond the paper)"):
    """The lines of the report's section on wins per CPU hour and per MB (claims.md's last
    section and pareto.md): the approaches at the comparison split and every sharing split,
    at each learning rate of lrs present in the root, each with the external entries."""
    pts = rows(res, lrs, split)
    L = [heading, "", "Beyond the paper: not a claim of the paper. Comparison split for the "
         "approaches: %d x %d." % tuple(split), ""]
    if not pts:
        return L + ["No runs with both an evaluation and cost.csv: no data.", ""] + \
            left_out_lines(res)
    ext = [EXPLAIN_EXTERNAL, ""] if any(p["external"] for p in pts) else []
    return L + [EXPLAIN, ""] + ext + table_lines(pts) + [""] + left_out_lines(res)


# ------------------------------------------------------------------------------ figure

def _place_labels(ax, fig, xy, labels, boxes):
    """Label each point at the nearest of a ring of offsets whose text stays inside the axes
    and overlaps no label placed before it, no marker and, if it can, none of `boxes` (the
    error bars, data rectangles (x0, y0, x1, y1)); a label away from its point gets a thin
    leader line. When no offset of the ring is free (crowded points), a farther ring, where
    the text alone must be free (its leader may cross); the first offset when nothing is
    free."""
    from matplotlib.text import Text
    r = fig.canvas.get_renderer()

    def ring(dists):
        out = []
        for dist in dists:
            for ang in (30, -30, 150, -150, 90, -90, 0, 180, 60, -60, 120, -120):
                dx, dy = dist * math.cos(math.radians(ang)), dist * math.sin(math.radians(ang))
                ha = "left" if dx > 1 else "right" if dx < -1 else "center"
                va = "bottom" if dy > 1 else "top" if dy < -1 else "center"
                out.append((dx, dy, ha, va, dist > 7))
        return out

    offsets, farther = ring((7, 16, 28, 42, 58)), ring((76, 96, 118, 142))
    frame = ax.get_window_extent(r)

    def rects(data_boxes, grow):
        out = []
        for x0, y0, x1, y1 in data_boxes:
            (a, b), (c, d) = ax.transData.transform([(x0, y0), (x1, y1)])
            out.append((min(a, c) - grow, min(b, d) - grow, max(a, c) + grow, max(b, d) + grow))
        return out

    bars = rects(boxes, 1.5)
    marks = rects([(x, y, x, y) for x, y in xy], 5.0)
    placed = []

    def free(bb, avoid):
        inside = bb.x0 >= frame.x0 and bb.x1 <= frame.x1 and bb.y0 >= frame.y0 and \
            bb.y1 <= frame.y1
        return inside and not any(bb.overlaps(o) for o in placed) and not any(
            bb.x0 <= c and a <= bb.x1 and bb.y0 <= d and b <= bb.y1 for a, b, c, d in avoid)

    def put(lab, x, y, off):
        dx, dy, ha, va, lead = off
        return ax.annotate(lab, (x, y), xytext=(dx, dy), textcoords="offset points", ha=ha,
                           va=va, fontsize=7.5, zorder=6, arrowprops=dict(
                               arrowstyle="-", color="0.5", linewidth=0.5, shrinkA=0,
                               shrinkB=4) if lead else None)

    for (x, y), lab in zip(xy, labels):
        chosen = None
        for offs, avoid in ((offsets, marks + bars), (offsets, marks), (farther, marks + bars),
                            (farther, marks)):
            for off in offs:
                t = put(lab, x, y, off)
                bb = t.get_window_extent(r)  # places it; with its leader line
                if offs is farther:  # the text alone
                    bb = Text.get_window_extent(t, r)
                bb = bb.expanded(1.04, 1.1)
                if free(bb, avoid):
                    chosen = bb
                    break
                t.remove()
            if chosen is not None:
                break
        if chosen is None:
            chosen = put(lab, x, y, offsets[0]).get_window_extent(r)
        placed.append(chosen)


def _boxes(pts, xs, xlo=None, xhi=None):
    """The data rectangles a label must not cover: each point's vertical CI, its horizontal
    CI (when given) and the point itself."""
    out = []
    for i, p in enumerate(pts):
        y, x = p["wins_mean"], xs[i]
        lo, hi = (p["wins_lo"], p["wins_hi"]) if p["wins_ci"].defined() else (y, y)
        out.append((x, lo, x, hi))
        if xlo is not None and not (math.isnan(xlo[i]) or math.isnan(xhi[i])):
            out.append((xlo[i], y, xhi[i], y))
    return out


def external_marks(pts):
    """{external approach: (marker, colour)}: one of render.EXTERNAL_MARKERS each, in the
    order of their names, so that no two external entries of a figure share a marker and
    none shares one with forage's approaches."""
    names = sorted({p["approach"] for p in pts if p.get("external")})
    return {a: (render.EXTERNAL_MARKERS[i % len(render.EXTERNAL_MARKERS)],
                render.EXTERNAL_COLOURS[i % len(render.EXTERNAL_COLOURS)])
            for i, a in enumerate(names)}


def _mark(p, marks, on):
    """scatter's keywords of point p: its approach's marker, filled when on the frontier,
    hollow when dominated; an external entry's own marker, half-filled (on no frontier)."""
    if p.get("external"):
        m, c = marks[p["approach"]]
        return dict(marker=m, s=70 if m == "*" else 44, facecolors=render.tint(c),
                    edgecolors=c, linewidths=1.2)
    c = render.APPROACH_COLOUR[p["approach"]]
    return dict(marker=render.APPROACH_MARKER[p["approach"]], s=36,
                facecolors=c if on else "white", edgecolors=c, linewidths=1.2)


def _draw_points(ax, pts, xs, xerr, key):
    """Markers with CIs (filled: on the frontier) and the sharing splits joined in order of
    sharing frequency; the external entries with their own markers (external_marks)."""
    marks = external_marks(pts)
    sh = sorted((i for i, p in enumerate(pts) if p["approach"] == "sharing"
                 and not p.get("external")),
                key=lambda i: (pts[i]["runs"][0].key.lifetimes or 0))
    if len(sh) > 1:
        ax.plot([xs[i] for i in sh], [pts[i]["wins_mean"] for i in sh], color="0.7",
                linewidth=0.7, zorder=1, label="model sharing, splits in order of frequency")
    for i, p in enumerate(pts):
        on = p[key]
        bar = dict(ecolor="black", elinewidth=0.8, capsize=2.5, capthick=0.8, zorder=3)
        render.ci_bars(ax, [xs[i]], [p["wins_ci"]], note=False, **bar)
        if xerr is not None and p["cpu_ci"].defined():
            ax.errorbar(xs[i], p["wins_mean"], xerr=np.array([xerr[i]]).T, fmt="none", **bar)
        ax.scatter([xs[i]], [p["wins_mean"]], zorder=5, **_mark(p, marks, on))


def _stairs(pts, xs, key, x_right):
    """(x, y) of the frontier's staircase: from each frontier point (by cost) across to the
    next, up to its wins, and on to x_right; ([], []) without a frontier."""
    f = sorted((i for i, p in enumerate(pts) if p[key] and not p.get("external")),
               key=lambda i: xs[i])
    sx, sy = [], []
    for i in f:
        if sx:
            sx.append(xs[i])
            sy.append(sy[-1])
        sx.append(xs[i])
        sy.append(pts[i]["wins_mean"])
    if sx:
        sx.append(x_right)
        sy.append(sy[-1])
    return sx, sy


def _stair_boxes(pts, xs, key, x_right):
    """The staircase's segments as data rectangles (x0, y0, x1, y1) a label should not
    cover."""
    sx, sy = _stairs(pts, xs, key, x_right)
    return [(sx[i], sy[i], sx[i + 1], sy[i + 1]) for i in range(len(sx) - 1)]


def _staircase(ax, pts, xs, key, x_right):
    """The frontier: from each frontier point (by cost) across to the next, up to its wins,
    and on to x_right (most wins at most that cost)."""
    sx, sy = _stairs(pts, xs, key, x_right)
    if not sx:
        return
    ax.plot(sx, sy, color="black", linestyle="--", linewidth=1.0, zorder=2,
            label="Pareto frontier: most wins at most that cost")


def cpu_break(pts, share=0.4):
    """((lo, a), (b, hi)): the two ranges of a broken CPU axis, split at the widest gap
    between the points' CI extents when that gap is over `share` of the whole span on a log
    scale (MARL trains several times longer than the rest); None when no gap is that wide."""
    ext = sorted((p["train_cpu_s_lo"], p["train_cpu_s_hi"]) if p["cpu_ci"].defined()
                 else (p["train_cpu_s_mean"],) * 2 for p in pts)
    start = ext[0][0]
    # An extent reaching 0 or below (an external entry's reported CPU seconds, none, or
    # its interval) has no place on the log scale the gaps are measured on: it starts at
    # the smallest positive extent there, and the first range at its own start.
    least = min((v for e in ext for v in e if v > 0), default=None)
    if least is None:
        return None
    ext = sorted((max(a, least), max(b, least)) for a, b in ext)
    lo, hi = ext[0][0], max(e[1] for e in ext)
    if not (lo > 0 and hi > lo):
        return None
    best, reach = None, ext[0][1]
    for e_lo, e_hi in ext[1:]:
        if e_lo > reach and (best is None or e_lo / reach > best[1] / best[0]):
            best = (reach, e_lo)
        reach = max(reach, e_hi)
    if best is None or math.log(best[1] / best[0]) < share * math.log(hi / lo):
        return None
    return (min(lo, start), best[0]), (best[1], hi)


def _lims(lo, hi, frac, least):
    pad = max(frac * (hi - lo), least * hi)
    return lo - pad, hi + pad


def draw(pts, out, name, title):
    """pareto.png/.pdf (name) of one learning rate's points; returns the files written."""
    plt = render.pyplot()
    from matplotlib.lines import Line2D
    from matplotlib.ticker import FixedLocator

    ours = [p for p in pts if not p.get("external")]
    # External entries: a line more in the title and under the CPU axis.
    fig = plt.figure(figsize=(13.0, 5.8 if len(ours) == len(pts) else 6.3))
    outer = fig.add_gridspec(1, 2, left=0.06, right=0.985, wspace=0.12,
                             **(dict(bottom=0.22, top=0.84) if len(ours) == len(pts)
                                else dict(bottom=0.25, top=0.81)))
    wins = [p["wins_mean"] for p in pts]
    eps = sorted({p["eval_episodes"] for p in pts})
    ymin = min(p["wins_lo"] if p["wins_ci"].defined() else p["wins_mean"] for p in pts)
    ymax = max(p["wins_hi"] if p["wins_ci"].defined() else p["wins_mean"] for p in pts)
    ypad = 0.12 * (ymax - ymin) if ymax > ymin else 1.0
    # At least a tenth of the episodes tall, so that a difference of a win or two does not
    # look large; wins are never negative, so the axis stops just below 0 when they reach it.
    top = max(ymax + ypad, max(ymin - ypad, 0.0) + max(eps) / 10.0)
    ylim = (ymin - ypad if ymin - ypad >= 0 else -0.04 * top, top)

    # Panel 1: CPU seconds, linear; broken where a wide gap separates the points, so the
    # sharing splits, close together, are not squeezed into a corner by MARL.
    xs = [p["train_cpu_s_mean"] for p in pts]
    xerr = [p["cpu_ci"].err() for p in pts]
    xlo = [p["train_cpu_s_lo"] if p["cpu_ci"].defined() else p["train_cpu_s_mean"] for p in pts]
    xhi = [p["train_cpu_s_hi"] if p["cpu_ci"].defined() else p["train_cpu_s_mean"] for p in pts]
    brk = cpu_break(pts)
    if brk:
        inner = outer[0].subgridspec(1, 2, width_ratios=(3.2, 1), wspace=0.06)
        cpu_axes = [fig.add_subplot(inner[0]), None]
        cpu_axes[1] = fig.add_subplot(inner[1], sharey=cpu_axes[0])
        ranges = [_lims(*brk[0], 0.1, 0.02), _lims(*brk[1], 0.6, 0.02)]
    else:
        cpu_axes = [fig.add_subplot(outer[0])]
        ranges = [_lims(min(xlo), max(xhi), 0.1, 0.02)]
    x_right = ranges[-1][1]
    for ax, rng in zip(cpu_axes, ranges):
        _draw_points(ax, pts, xs, xerr, "frontier_cpu")
        _staircase(ax, pts, xs, "frontier_cpu", x_right)
        ax.set_xlim(*rng)
        ax.set_ylim(*ylim)
        if brk:  # no tick label at the break, where the two parts' labels would touch
            w = rng[1] - rng[0]
            keep = [t for t in ax.get_xticks() if rng[0] + 0.04 * w <= t <= rng[1] - 0.1 * w]
            ax.xaxis.set_major_locator(FixedLocator(keep))
    if brk:  # the break: the spines between the two parts hidden, // on the x axis
        left, right = cpu_axes
        right.spines["left"].set_visible(False)
        right.tick_params(axis="y", left=False, labelleft=False)
        for ax, at in ((left, 1.0), (right, 0.0)):
            ax.annotate("//", (at, 0), xycoords="axes fraction", ha="center", va="center",
                        fontsize=10, annotation_clip=False,
                        bbox=dict(facecolor="white", edgecolor="none", pad=0.5))
    a1 = cpu_axes[0]
    a1.set_ylabel("evaluation episodes won by the team (of %s)" % "/".join(map(str, eps)))
    # The label and title centred under and over both parts of a broken axis.
    p0, p1 = cpu_axes[0].get_position(), cpu_axes[-1].get_position()
    mid = ((p0.x0 + p1.x1) / 2 - p0.x0) / p0.width
    a1.set_xlabel("training CPU seconds per run (cost.csv train_cpu_s; mean, 95%% t CI, %s "
                  "made together)" % render.seeds([p["cpu_seeds"] for p in ours]) +
                  ("\nexternal entries: as their makers reported, over all their seeds"
                   if len(ours) < len(pts) else "") +
                  ("\n// : the axis is broken between %.3g and %.3g s" % (
                      ranges[0][1], ranges[1][0]) if brk else ""))
    a1.xaxis.set_label_coords(mid, -0.07)
    a1.set_title("wins against training CPU time", x=mid)

    # Panel 2: bytes, log, with the zero-byte points left of a break in the axis.
    a2 = fig.add_subplot(outer[1], sharey=a1)
    lo_dec, hi_dec, x0 = render.zero_log_span([p["bytes"] for p in pts])  # x0: "0 bytes"
    xb = [p["bytes"] if p["bytes"] > 0 else x0 for p in pts]
    a2.set_xscale("log")
    _draw_points(a2, pts, xb, None, "frontier_bytes")
    x_right2 = 10.0 ** (hi_dec + 0.35)
    a2.set_xlim(10.0 ** (lo_dec - 1.5), x_right2)
    _staircase(a2, pts, xb, "frontier_bytes", x_right2)
    render.zero_log_axis(a2, lo_dec, hi_dec)
    a2.set_xlabel("bytes communicated per training (cost.csv bytes_shared + central_obs_bytes;"
                  " log)\nleft of // : 0 bytes, nothing communicated (0 has no place on a log "
                  "axis)")
    a2.xaxis.set_label_coords(0.5, -0.07)
    a2.set_title("wins against bytes communicated")
    a2.tick_params(labelleft=True)
    for ax in cpu_axes + [a2]:
        ax.grid(color="0.9", linewidth=0.5, zorder=0)
        ax.set_axisbelow(True)

    fig.suptitle("%s\nwins: mean over seeds, 95%% t CI (n in the legend); filled: on the Pareto "
                 "frontier, hollow: dominated (another point wins as many or more at no more "
                 "cost)%s" % (title, "\nhalf-filled: external entries (trained outside forage; "
                              "exploratory, part of no claim), on no frontier"
                              if len(ours) < len(pts) else ""))
    present = [a for a in R.APPROACH_ORDER if any(p["approach"] == a for p in ours)]
    present += sorted({p["approach"] for p in ours} - set(present))
    handles = [Line2D([], [], marker=render.APPROACH_MARKER[a], linestyle="none",
                      markerfacecolor="white", markeredgecolor=render.APPROACH_COLOUR[a],
                      label="%s (%s)" % (R.APPROACH_SHORT.get(a, a), render.seeds(
                          [p["seeds"] for p in ours if p["approach"] == a])))
               for a in present]
    for a, (m, c) in external_marks(pts).items():
        handles.append(Line2D([], [], marker=m, linestyle="none", markersize=9 if m == "*" else 7,
                              markerfacecolor=render.tint(c), markeredgecolor=c,
                              label="%s (external; %s; CPU s, bytes reported)" % (
                                  a, render.seeds([p["seeds"] for p in pts
                                                   if p["approach"] == a and p["external"]]))))
    h, l = a1.get_legend_handles_labels()
    fig.legend(handles + h, [x.get_label() for x in handles] + l, loc="lower center",
               ncol=math.ceil((len(handles) + len(h)) / 2), bbox_to_anchor=(0.5, 0.0))
    # Labels last, when the layout is fixed; each part of a broken axis its own points.
    labels = [p["label"] + ("" if p["wins_ci"].defined() else " (no CI)") for p in pts]
    boxes, boxes2 = _boxes(pts, xs, xlo, xhi), _boxes(pts, xb)
    if len(ours) < len(pts):
        # External entries widen the axes and crowd forage's points: their labels keep off
        # the frontier's staircase too, where they can (a figure without them is as it was).
        boxes += _stair_boxes(pts, xs, "frontier_cpu", x_right)
        boxes2 += _stair_boxes(pts, xb, "frontier_bytes", x_right2)
    for ax, (r0, r1) in zip(cpu_axes, ranges):
        idx = [i for i in range(len(pts)) if r0 <= xs[i] <= r1]
        _place_labels(ax, fig, [(xs[i], wins[i]) for i in idx], [labels[i] for i in idx],
                      boxes)
    _place_labels(a2, fig, list(zip(xb, wins)), labels, boxes2)
    return render.save(fig, os.path.join(out, name))


# ------------------------------------------------------------------------------ driver

def make(root, out, lr=0.001, split=(10, 40), suites=None):
    """Write the figures, pareto.csv and pareto.md; returns the files written. Raises
    ResultsError when the root has no complete runs or none with a cost at all."""
    R.check_root(root)
    res = R.load_root(root, suites=suites)
    if not res.runs:
        raise R.ResultsError("results root %s has no complete runs%s" % (
            root, " of suites %s" % ",".join(sorted(suites)) if suites else ""))
    lrs = res.lrs()
    if not res.has_lr(lr):
        R.note("no runs at the main learning rate %g; figures for %s only"
               % (lr, ", ".join("%g" % x for x in lrs)))
    order = [x for x in lrs if np.isclose(x, lr)] + [x for x in lrs if not np.isclose(x, lr)]
    notes = []
    pts = rows(res, order, split, notes)
    for n in notes:
        R.note(n)
    if not pts:
        raise R.ResultsError("results root %s: no run has both an evaluation and cost.csv"
                             % root)
    os.makedirs(out, exist_ok=True)
    written = []
    for this_lr in order:
        p = [x for x in pts if _beside(x, this_lr)]
        if not p:
            continue
        sfx = "" if np.isclose(this_lr, lr) else "_lr%g" % this_lr
        written += draw(p, out, "pareto" + sfx, "Success per unit of compute (beyond the paper):"
                        " learning rate %g, approaches at the sharing split %d x %d"
                        % ((this_lr,) + tuple(split)))
    write_csv(os.path.join(out, "pareto.csv"), pts)
    written.append(os.path.join(out, "pareto.csv"))
    render.write_text(os.path.join(out, "pareto.md"), "\n".join(report_section(
        res, order, split, heading="# Success per unit of compute (beyond the paper)")))
    written.append(os.path.join(out, "pareto.md"))
    return written


def add_arguments(p):
    p.add_argument("--root", required=True, help="results root (suite/cell/seed-k dirs)")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--lr", type=float, default=0.001, help="main learning rate (default 0.001)")
    p.add_argument("--compare-split", default="10,40",
                   help="sharing split L,E of the approach comparison (default 10,40)")
    p.add_argument("--suites", help="comma-separated suite names: only their runs (default: all)")


def run(a):
    try:
        written = make(a.root, a.out, a.lr, R.parse_split(a.compare_split),
                       R.parse_suites(a.suites))
    except R.ResultsError as e:
        print("error: %s" % e, file=sys.stderr)
        return 1
    for w in written:
        print(w)
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="forage_report pareto", description=__doc__.split("\n\n")[0])
    add_arguments(p)
    return run(p.parse_args(argv))
