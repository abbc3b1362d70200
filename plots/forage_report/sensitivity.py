"""Figures of the reward-weight and mutation-sigma sensitivity suites.

    python3 -m forage_report sensitivity --root results --out plots/out/sensitivity [--seeds 0,1,2]

Reads every complete model-sharing run under the root (suites/sensitivity.toml and
suites/sensitivity-sigma.toml write them, but runs are found by their config, not by suite
or cell names): copies (same config_sha256) count once, and only the largest family of
runs equal in everything but the reward weights we (reward.w_adversary), wa
(reward.w_ally), the mutation sigma and the seed is used (so the paper's other splits or
the quick suite in the same root are left out). The paper's sharing 10 x 40 cell is in
that family (it is the default cell), so ``--seeds`` restricts the seeds to those of the
sensitivity suites when the paper results share the root.

Per run: the explorer index of forage_report.roles (highest Ra share among the team agents
minus the second highest, points; ``--phase`` train (default: the training rewards, as
the paper's Fig. 3) or eval), the evaluation success count (episodes the team out-collects
the adversaries) and the team's mean resources per evaluation episode. Per cell: the mean
over seeds; the paper's role claim is marked where the explorer index is > 10 points in a
majority (more than half) of the cell's seeds.

Figures (PNG and PDF in --out):

* ``weights_explorer_index``, ``weights_successes``, ``weights_team_resources``: heatmaps
  over (we, wa) at the default sigma (``--sigma``, 0.01), the claim cells outlined;
* ``sigma_explorer_index``, ``sigma_successes``, ``sigma_team_resources``: against sigma
  at the default weights (``--we``, ``--wa``, 0.5 each), a marker per seed and the mean;
  the mean marker is filled where the claim holds.

and ``sensitivity.csv``: one row per cell with the means, the per-seed values and the
verdict. A figure without data (fewer than two cells on its axes) is skipped with a note.
"""

import argparse
import csv
import math
import os

import numpy as np

import forage_results as R

from . import render, roles

DEFAULT_WE, DEFAULT_WA, DEFAULT_SIGMA = 0.5, 0.5, 0.01  # SPEC's defaults
CMAP = "cividis"  # lightness rises monotonically: readable printed in grey

# Keys that tell the sensitivity cells apart (or are output only); everything else must be
# equal for runs to be compared.
_FREE_KEYS = (("reward", "w_adversary"), ("reward", "w_ally"), ("mutation", "sigma"),
              ("run", "seeds"), ("run", "trace_eval"), ("run", "save_models"))

QUANTITIES = (
    ("explorer_index", "explorer index (points)",
     "explorer index: top Ra share minus the next, points (%s rewards)"),
    ("successes", "evaluation successes (episodes)",
     "evaluation successes (team out-collects the adversaries), out of %d"),
    ("team_resources", "team resources / eval episode", "team resources per evaluation episode"),
)


class Point:
    """One run's numbers."""

    __slots__ = ("we", "wa", "sigma", "seed", "index", "agent", "successes", "eval_n",
                 "team_resources", "path")

    def __repr__(self):
        return "Point(we=%g wa=%g sigma=%g seed=%s index=%.3g)" % (
            self.we, self.wa, self.sigma, self.seed, self.index)


def load_points(root, seeds=None, phase="train", quiet=False):
    """The Points of the sensitivity family under root (see the module doc)."""
    unique, notes, _ = R.unique_runs(root)
    # Same config_sha256 means the same approach and seed, so filtering the deduplicated
    # runs keeps the runs filtering first would.
    runs = [r for r in unique
            if r.approach == "sharing" and (seeds is None or r.seed in seeds)]
    chosen = sorted(R.largest_family(runs, _FREE_KEYS), key=lambda r: r.path)
    if not chosen:
        if not quiet:
            R.note("no complete model-sharing runs under %s" % root)
        return []
    if len(runs) > len(chosen):
        notes.append("%d sharing run(s) with other settings (split, world, learning rate...) left "
                     "out; %d used" % (len(runs) - len(chosen), len(chosen)))
    pts = []
    for r in chosen:
        p = Point()
        p.we = float(r.config.get("reward", {}).get("w_adversary", math.nan))
        p.wa = float(r.config.get("reward", {}).get("w_ally", math.nan))
        p.sigma = float(r.config.get("mutation", {}).get("sigma", math.nan))
        p.seed = r.seed
        p.path = r.path
        p.agent, p.index = roles.explorer_index(r.path, phase)
        w = R.eval_wins(r)
        p.successes, p.eval_n = (w[0], w[2]) if w else (math.nan, 0)
        e = r.eval
        p.team_resources = (float(np.mean(e["team_resources"]))
                            if e is not None and "team_resources" in e and len(e["team_resources"])
                            else math.nan)
        if math.isnan(p.index):
            notes.append("%s: no %s role index (roles.csv missing?)" % (r.path, phase))
        pts.append(p)
    if not quiet:
        for n in notes:
            R.note(n)
    return pts


def _close(a, b):
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)


class Cell:
    """The runs of one (we, wa, sigma)."""

    def __init__(self, we, wa, sigma, pts):
        self.we, self.wa, self.sigma = we, wa, sigma
        self.pts = sorted(pts, key=lambda p: (p.seed if p.seed is not None else -1))
        self.seeds = [p.seed for p in self.pts]
        self.values = {
            "explorer_index": np.array([p.index for p in self.pts], dtype=float),
            "successes": np.array([p.successes for p in self.pts], dtype=float),
            "team_resources": np.array([p.team_resources for p in self.pts], dtype=float),
        }
        idx = self.values["explorer_index"]
        self.n_index = int(np.sum(~np.isnan(idx)))
        self.claim_seeds = int(np.sum(idx[~np.isnan(idx)] > roles.CLAIM_PP))
        self.eval_n = max([p.eval_n for p in self.pts] or [0])

    def mean(self, q):
        v = self.values[q]
        v = v[~np.isnan(v)]
        return float(v.mean()) if len(v) else math.nan

    def holds(self):
        """The paper's role claim in this cell: index > 10 points in more than half of the
        seeds with an index."""
        return self.n_index > 0 and 2 * self.claim_seeds > self.n_index

    def verdict(self):
        if self.n_index == 0:
            return roles.NO_DATA
        return roles.HOLDS if self.holds() else roles.NOT_HOLDS


def group_cells(points):
    """{(we, wa, sigma): Cell}."""
    groups = {}
    for p in points:
        key = None
        for k in groups:
            if _close(k[0], p.we) and _close(k[1], p.wa) and _close(k[2], p.sigma):
                key = k
                break
        groups.setdefault(key or (p.we, p.wa, p.sigma), []).append(p)
    return {k: Cell(k[0], k[1], k[2], v) for k, v in groups.items()}


def weight_grid(cells, sigma=DEFAULT_SIGMA):
    """(we values, wa values, {(i_we, j_wa): Cell}) of the cells at this sigma."""
    at = [c for c in cells.values() if _close(c.sigma, sigma)]
    wes = sorted({c.we for c in at})
    was = sorted({c.wa for c in at})
    grid = {(wes.index(c.we), was.index(c.wa)): c for c in at}
    return wes, was, grid


def sigma_line(cells, we=DEFAULT_WE, wa=DEFAULT_WA):
    """The cells at these weights, sorted by sigma."""
    return sorted((c for c in cells.values() if _close(c.we, we) and _close(c.wa, wa)),
                  key=lambda c: c.sigma)


# ----------------------------------------------------------------------------- figures

def _save(fig, out, name):
    return render.save(fig, os.path.join(out, name), tight=True, dpi=130)


def _fmt_num(v, q):
    if math.isnan(v):
        return "no data"
    return "%.1f" % v


def heatmap(wes, was, grid, q, title, out, name, phase):
    """One heatmap over (we, wa); returns the written paths."""
    plt = render.pyplot()
    from matplotlib.patches import Rectangle
    z = np.full((len(was), len(wes)), np.nan)
    for (i, j), c in grid.items():
        z[j, i] = c.mean(q)
    fig, ax = plt.subplots(figsize=(5.6, 4.8))
    cmap = plt.get_cmap(CMAP).copy()
    cmap.set_bad("white")
    finite = z[~np.isnan(z)]
    vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if q in ("explorer_index", "successes"):
        vmin = min(vmin, 0.0)  # counts and points from zero, so colours compare across figures
    if vmax <= vmin:
        vmax = vmin + 1.0
    im = ax.imshow(np.ma.masked_invalid(z), origin="lower", cmap=cmap, vmin=vmin, vmax=vmax,
                   aspect="auto")
    for j in range(len(was)):
        for i in range(len(wes)):
            c = grid.get((i, j))
            v = z[j, i]
            if c is None:
                ax.text(i, j, "no runs", ha="center", va="center", fontsize=8, color="0.4")
                continue
            dark = not math.isnan(v) and (v - vmin) / (vmax - vmin) < 0.55
            col = "white" if dark else "black"
            lines = [_fmt_num(v, q)]
            if q == "explorer_index":
                lines.append("%d/%d seeds" % (c.claim_seeds, c.n_index))
            else:
                lines.append("n = %d" % len(c.pts))
            ax.text(i, j, "\n".join(lines), ha="center", va="center", fontsize=8, color=col,
                    fontweight="bold" if c.holds() else "normal")
            if c.holds():
                # A black outer and a white inner frame: visible on light and dark cells.
                ax.add_patch(Rectangle((i - 0.5, j - 0.5), 1, 1, fill=False, lw=4.0,
                                       edgecolor="black", zorder=3))
                ax.add_patch(Rectangle((i - 0.44, j - 0.44), 0.88, 0.88, fill=False, lw=1.5,
                                       edgecolor="white", zorder=4))
    ax.set_xticks(range(len(wes)))
    ax.set_xticklabels(["%g" % w for w in wes])
    ax.set_yticks(range(len(was)))
    ax.set_yticklabels(["%g" % w for w in was])
    ax.set_xlabel("w_adversary (we): weight of Re, collecting near adversaries")
    ax.set_ylabel("w_ally (wa): weight of Ra, collecting far from the team")
    ax.set_title(title, fontsize=10)
    cb = fig.colorbar(im, ax=ax)
    cb.set_label(dict((a, b) for a, b, _ in QUANTITIES)[q])
    if q == "explorer_index" and vmin < roles.CLAIM_PP < vmax:
        cb.ax.axhline(roles.CLAIM_PP, color="white", lw=2)
        cb.ax.axhline(roles.CLAIM_PP, color="black", lw=0.8, ls="--")
    note = ("framed, bold: explorer index > %g points in a majority of seeds (the paper's role "
            "claim, %s rewards)" % (roles.CLAIM_PP, phase))
    if q == "explorer_index":
        note += "\nk/n seeds: seeds whose index is > %g points" % roles.CLAIM_PP
    ax.text(0.0, -0.14, note, transform=ax.transAxes, fontsize=7, va="top")
    return _save(fig, out, name)


def sigma_plot(line, q, title, out, name):
    plt = render.pyplot()
    fig, ax = plt.subplots(figsize=(5.6, 4.0))
    xs = [c.sigma for c in line]
    means = [c.mean(q) for c in line]
    ax.plot(xs, means, "-", color="black", lw=1.2, zorder=2)
    first_seed = first_hold = first_open = True
    for c in line:
        v = c.values[q]
        # Per-seed markers, spread a little in log-x so equal values stay visible.
        k = len(v)
        offs = (np.arange(k) - (k - 1) / 2.0) * 0.04
        for off, y in zip(offs, v):
            if math.isnan(y):
                continue
            ax.plot(c.sigma * 10 ** off, y, "x", color="0.45", ms=6, mew=1.3, zorder=5,
                    label="one seed" if first_seed else None)
            first_seed = False
        m = c.mean(q)
        if math.isnan(m):
            continue
        if c.holds():
            ax.plot(c.sigma, m, "s", mfc="black", mec="black", ms=8, zorder=4,
                    label="mean; role claim holds" if first_hold else None)
            first_hold = False
        else:
            ax.plot(c.sigma, m, "o", mfc="white", mec="black", mew=1.5, ms=8, zorder=4,
                    label="mean; role claim does not hold" if first_open else None)
            first_open = False
    if q == "explorer_index":
        ax.axhline(roles.CLAIM_PP, ls="--", color="0.3", lw=1,
                   label="the paper's test (%g points)" % roles.CLAIM_PP)
    ax.set_xscale("log")
    ax.set_xticks(xs)
    ax.set_xticklabels(["%g" % x for x in xs])
    ax.minorticks_off()
    ax.set_xlabel("mutation sigma (std dev of the noise added at a sharing)")
    ax.set_ylabel(dict((a, b) for a, b, _ in QUANTITIES)[q])
    ax.set_title(title, fontsize=10)
    ax.grid(True, color="0.85", lw=0.6)
    ax.legend(fontsize=7, loc="best")
    return _save(fig, out, name)


def write_summary(cells, path):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    cols = ["w_adversary", "w_ally", "sigma", "seeds", "explorer_index_mean_pts",
            "explorer_index_per_seed", "explorer_agent_per_seed", "seeds_index_gt_10",
            "paper_role_claim", "eval_episodes", "successes_mean", "successes_per_seed",
            "team_resources_mean", "team_resources_per_seed"]

    def j(xs):
        return " ".join("" if (isinstance(x, float) and math.isnan(x)) else "%.4g" % x for x in xs)

    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for k in sorted(cells, key=lambda k: (k[2], k[0], k[1])):
            c = cells[k]
            w.writerow(["%g" % c.we, "%g" % c.wa, "%g" % c.sigma, " ".join(str(s) for s in c.seeds),
                        "%.4g" % c.mean("explorer_index"), j(c.values["explorer_index"]),
                        " ".join("" if p.agent is None else str(p.agent) for p in c.pts),
                        c.claim_seeds, c.verdict(), c.eval_n, "%.4g" % c.mean("successes"),
                        j(c.values["successes"]), "%.4g" % c.mean("team_resources"),
                        j(c.values["team_resources"])])


def _title(long, q, phase, eval_n):
    if q == "explorer_index":
        return long % phase
    if q == "successes":
        return long % eval_n
    return long


def draw(root, out, seeds=None, phase="train", we=DEFAULT_WE, wa=DEFAULT_WA, sigma=DEFAULT_SIGMA):
    """Every figure that has data; returns the paths written."""
    pts = load_points(root, seeds=seeds, phase=phase)
    written = []
    if not pts:
        R.note("no sensitivity runs under %s: nothing drawn" % root)
        return written
    cells = group_cells(pts)
    os.makedirs(out, exist_ok=True)
    summary = os.path.join(out, "sensitivity.csv")
    write_summary(cells, summary)
    written.append(summary)
    n_seeds = sorted({len(c.pts) for c in cells.values()})
    seeds_txt = "/".join(str(n) for n in n_seeds)
    wes, was, grid = weight_grid(cells, sigma)
    if len(grid) >= 2:
        for q, _, long in QUANTITIES:
            head = _title(long, q, phase, max(c.eval_n for c in grid.values()))
            title = "%s\nsharing, sigma %g, mean over %s seeds" % (head, sigma, seeds_txt)
            written += heatmap(wes, was, grid, q, title, out, "weights_" + q, phase)
    else:
        R.note("fewer than two (we, wa) cells at sigma %g: weight heatmaps skipped" % sigma)
    line = sigma_line(cells, we, wa)
    if len(line) >= 2:
        for q, _, long in QUANTITIES:
            head = _title(long, q, phase, max(c.eval_n for c in line))
            title = "%s\nsharing, we = %g, wa = %g; mean over %s seeds" % (
                head, we, wa, "/".join(str(n) for n in sorted({len(c.pts) for c in line})))
            written += sigma_plot(line, q, title, out, "sigma_" + q)
    else:
        R.note("fewer than two sigma values at we = %g, wa = %g: sigma figures skipped" % (we, wa))
    return written


def add_arguments(p):
    p.add_argument("--root", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--seeds", help="comma-separated seeds to use (default: every seed)")
    p.add_argument("--phase", choices=roles.PHASES, default="train",
                   help="which roles.csv phase the explorer index comes from")
    p.add_argument("--we", type=float, default=DEFAULT_WE, help="weights of the sigma figures")
    p.add_argument("--wa", type=float, default=DEFAULT_WA)
    p.add_argument("--sigma", type=float, default=DEFAULT_SIGMA, help="sigma of the heatmaps")


def run(a):
    seeds = None if not a.seeds else {int(s) for s in a.seeds.split(",") if s.strip()}
    written = draw(a.root, a.out, seeds=seeds, phase=a.phase, we=a.we, wa=a.wa, sigma=a.sigma)
    for p in written:
        print(p)
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="forage_report sensitivity", description=__doc__.split("\n")[0])
    add_arguments(p)
    return run(p.parse_args(argv))
