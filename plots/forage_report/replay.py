"""Replay one episode of a forage trace: an animated GIF and a PNG of the trajectories.

    python3 -m forage_report replay TRACE_DIR [--episode E] [--out PREFIX] [--fps N]
        [--max-frames M] [--trail T] [--no-gif]

TRACE_DIR holds ``trace.csv`` (``episode,step,agent,role,x,y,action,collected,r_c,r_e,r_a,
reward``: a row per active agent at step 0, action ``none``, then one per step 1..steps)
and ``resources.csv`` (``episode,x,y``: the resources at the episode's start), as written
by ``forage simulate ... --trace DIR`` or by a run with ``run.trace_eval = K`` (its first K
evaluation episodes). The grid size is ``size`` under ``[env]`` in ``TRACE_DIR/config.toml``
(a run directory's config.toml works too) or, without one, the extent of the data. The
files are read by plots/forage_results (read_trace, read_resources, config_size).

Writes ``PREFIX.gif`` and ``PREFIX.png`` (default PREFIX: ``TRACE_DIR/replay-ep<E>``).
Agents are coloured and marked by role (leader: star, allies: triangles, adversaries:
hollow squares). Resources never regrow within an episode, so a resource at (x, y) is gone
from the first step at which an agent with ``collected = 1`` stands on (x, y); in the GIF it
fades out over a few frames, in the PNG the collected ones are drawn hollow and faint.
y grows downwards in the world (action ``up`` is y - 1), so the y axis points down.
The GIF shows at most --max-frames frames (steps are subsampled evenly, the first and the
last always kept); which resources are gone is computed at each shown step exactly.
Needs matplotlib and Pillow (Debian's python3-pil).
"""

import argparse
import math
import os
import sys

import numpy as np

import matplotlib.colors

import forage_results as R

from . import render
from . import roles as roles_mod

# Colour and marker per role (Okabe-Ito colours; markers keep the roles apart in grey).
ROLE_STYLE = {
    "leader": {"color": "#D55E00", "marker": "*", "ms": 15, "mfc": "#D55E00", "label": "leader (L)",
               "ls": "-", "lw": 2.2},
    "ally": {"color": "#0072B2", "marker": "^", "ms": 9, "mfc": "#0072B2", "label": "allies (A1-A4)",
             "ls": "-", "lw": 1.5},
    "adversary": {"color": "#000000", "marker": "s", "ms": 8, "mfc": "white",
                  "label": "adversaries (X1-X5)", "ls": (0, (3, 2)), "lw": 1.0},
}
TEAM_ROLES = ("leader", "ally")
RESOURCE_COLOR = "#009E73"
FADE_FRAMES = 4


def _style(role):
    return ROLE_STYLE.get(role, ROLE_STYLE["adversary"])


# ----------------------------------------------------------------------------- reading

def grid_size(trace_dir, rows, resources):
    """The grid side: config.toml's env.size, else 1 + the largest coordinate in the data."""
    s = R.config_size(trace_dir)
    if s:
        return s
    m = 0
    for r in rows:
        m = max(m, r["x"], r["y"])
    for xy in resources:
        m = max(m, xy[0], xy[1])
    return m + 1


# ------------------------------------------------------------------ episode structure

def episode_rows(rows, episode):
    return [r for r in rows if r["episode"] == episode]


def collection_steps(resources, rows):
    """{(x, y): step at which it was collected, or None} for the resources of one episode:
    the first step at which an agent with collected = 1 stands on (x, y). (Resources never
    regrow within an episode.) Also returns the collector's role per resource."""
    steps = {tuple(xy): None for xy in resources}
    by = {}
    for r in sorted(rows, key=lambda r: (r["step"], r["agent"])):
        if r["collected"] != 1:
            continue
        xy = (r["x"], r["y"])
        if xy in steps and steps[xy] is None:
            steps[xy] = r["step"]
            by[xy] = r["role"]
    return steps, by


def remaining_resources(resources, rows, t):
    """The resources (a sorted list of (x, y)) still on the grid after step t: those not
    collected at any step <= t."""
    steps, _ = collection_steps(resources, rows)
    return sorted(xy for xy, s in steps.items() if s is None or s > t)


def agent_paths(rows):
    """({agent: {step: (x, y)}}, {agent: role}) of one episode."""
    paths, role = {}, {}
    for r in rows:
        paths.setdefault(r["agent"], {})[r["step"]] = (r["x"], r["y"])
        role[r["agent"]] = r["role"]
    return paths, role


def agent_labels(role):
    """{agent: short label}: L, A1..A4 in id order, X1..X5 in id order."""
    out, na, nx = {}, 0, 0
    for a in sorted(role):
        if role[a] == "leader":
            out[a] = "L"
        elif role[a] == "ally":
            na += 1
            out[a] = "A%d" % na
        else:
            nx += 1
            out[a] = "X%d" % nx
    return out


def choose_frames(steps, max_frames):
    """The steps to show: all of them when there are at most max_frames, else max_frames
    evenly spaced ones, the first and last always included."""
    steps = sorted(set(steps))
    if max_frames is None or max_frames <= 0 or len(steps) <= max_frames:
        return steps
    if max_frames == 1:
        return [steps[-1]]
    idx = np.unique(np.round(np.linspace(0, len(steps) - 1, max_frames)).astype(int))
    return [steps[i] for i in idx]


class Episode:
    """Everything the renderers need about one episode."""

    def __init__(self, trace_dir, episode=None):
        self.trace_dir = trace_dir
        rows = R.read_trace(trace_dir)
        if not rows:
            raise SystemExit("replay: %s/trace.csv has no rows" % trace_dir)
        eps = sorted({r["episode"] for r in rows})
        self.episode = eps[0] if episode is None else episode
        if self.episode not in eps:
            raise SystemExit("replay: episode %d not in the trace (episodes %s)" % (
                self.episode, ", ".join(str(e) for e in eps)))
        self.rows = episode_rows(rows, self.episode)
        self.resources = R.read_resources(trace_dir).get(self.episode, [])
        self.size = grid_size(trace_dir, self.rows, self.resources)
        self.paths, self.role = agent_paths(self.rows)
        self.labels = agent_labels(self.role)
        self.roles_line = self._emergent_roles()
        self.steps = sorted({r["step"] for r in self.rows})
        self.coll_step, self.coll_by = collection_steps(self.resources, self.rows)
        self.res_xy = np.array(sorted(self.coll_step), dtype=float).reshape(-1, 2)
        self.res_step = np.array([math.inf if self.coll_step[tuple(xy)] is None
                                  else self.coll_step[tuple(xy)] for xy in sorted(self.coll_step)],
                                 dtype=float)

    def _emergent_roles(self):
        """Tags the run's explorer and disruptor (forage_report.roles, evaluation phase of the
        roles.csv beside the trace) on their labels; returns a line for the title, or ""
        when there is no roles.csv (a trace of `forage simulate`)."""
        x = roles_mod.role_index(R.read_roles(self.trace_dir) or [], "eval")
        if not x:
            return ""
        parts = []
        for kind, share in (("explorer", "Ra"), ("disruptor", "Re")):
            a, pts = x[kind + "_agent"], x[kind + "_index_pts"]
            if a is None or a not in self.labels or pts is None or math.isnan(pts):
                parts.append("no %s" % kind)
                continue
            holds = pts > roles_mod.CLAIM_PP
            if holds:
                self.labels[a] += " " + kind
            parts.append("%s %s: %s share +%.1f pts over the next agent%s" % (
                kind, self.labels[a].split()[0], share, pts, "" if holds else " (not above 10: no role)"))
        return "evaluation roles (roles.csv): " + ";\n".join(parts)

    def collected_by(self, t):
        """(team, adversaries) resources collected at steps <= t."""
        team = adv = 0
        for xy, s in self.coll_step.items():
            if s is not None and s <= t:
                if self.coll_by[xy] in TEAM_ROLES:
                    team += 1
                else:
                    adv += 1
        return team, adv


# ----------------------------------------------------------------------------- drawing

def _axes(ax, size):
    ax.set_xlim(-0.5, size - 0.5)
    ax.set_ylim(size - 0.5, -0.5)  # y grows downwards
    ax.set_aspect("equal")
    ax.set_xlabel("x (cell)")
    ax.set_ylabel("y (cell; action 'up' is y - 1)")
    ax.tick_params(labelsize=7)


def _legend(ax, with_resources=True):
    from matplotlib.lines import Line2D
    h = []
    for role in ("leader", "ally", "adversary"):
        s = ROLE_STYLE[role]
        h.append(Line2D([], [], color=s["color"], marker=s["marker"], mfc=s["mfc"], ms=s["ms"] * 0.7,
                        ls=s["ls"], lw=s["lw"], label=s["label"]))
    if with_resources:
        h.append(Line2D([], [], color=RESOURCE_COLOR, marker="o", ls="", ms=4, label="resource"))
        h.append(Line2D([], [], color="0.6", marker="o", mfc="none", ls="", ms=4,
                        label="resource, collected"))
    ax.legend(handles=h, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)


def _marker_size(size):
    """Resource dot area (points^2) that fits the grid."""
    return max(2.0, min(30.0, 3000.0 / size ** 2 * 4))


def render_png(ep, path, dpi=130):
    plt = render.pyplot()
    size = ep.size
    fig, ax = plt.subplots(figsize=(7.0, 5.6))
    _axes(ax, size)
    last = ep.steps[-1]
    ms = _marker_size(size)
    gone = ep.res_step <= last
    if len(ep.res_xy):
        ax.scatter(ep.res_xy[~gone, 0], ep.res_xy[~gone, 1], s=ms, c=RESOURCE_COLOR, lw=0, zorder=1)
        ax.scatter(ep.res_xy[gone, 0], ep.res_xy[gone, 1], s=ms, facecolors="none",
                   edgecolors="0.6", lw=0.6, zorder=1)
    for a in sorted(ep.paths, key=lambda a: (a not in ep.role or ep.role[a] == "adversary", a)):
        s = _style(ep.role[a])
        pts = [ep.paths[a][t] for t in sorted(ep.paths[a])]
        xs = [p[0] for p in pts]
        ys = [p[1] for p in pts]
        z = 2 if ep.role[a] == "adversary" else 3
        ax.plot(xs, ys, color=s["color"], ls=s["ls"], lw=s["lw"], alpha=0.8, zorder=z)
        ax.plot(xs[0], ys[0], "o", color=s["color"], mfc="white", ms=4, zorder=z + 1)
        ax.plot(xs[-1], ys[-1], marker=s["marker"], color=s["color"], mfc=s["mfc"], ms=s["ms"] * 0.8,
                mew=1.2, ls="", zorder=z + 2)
        ax.annotate(ep.labels[a], (xs[-1], ys[-1]), xytext=(4, 4), textcoords="offset points",
                    fontsize=7, color=s["color"], zorder=z + 3)
    team, adv = ep.collected_by(last)
    ax.set_title("episode %d, steps 0-%d: trajectories (o start, marker end)\n"
                 "collected: team %d, adversaries %d, left %d of %d%s"
                 % (ep.episode, last, team, adv, int(np.sum(~gone)), len(ep.res_xy),
                    "\n" + ep.roles_line if ep.roles_line else ""), fontsize=9)
    _legend(ax)
    base = path[:-len(".png")] if path.endswith(".png") else path
    return render.save(fig, base, formats=("png",), tight=True, dpi=dpi)[0]


def _palette():
    """A fixed GIF palette (an array of RGB rows): a grey ramp and every drawing colour
    blended towards white and black. Each frame is mapped onto it exactly (nearest colour,
    no dithering), so colours stay the same from frame to frame and thin lines keep their
    role colour."""
    cols = [(int(round(255 * g)),) * 3 for g in np.linspace(0, 1, 40)]
    bases = [ROLE_STYLE["leader"]["color"], ROLE_STYLE["ally"]["color"], RESOURCE_COLOR]
    for b in bases:
        rgb = np.array(matplotlib.colors.to_rgb(b))
        for t in np.linspace(0, 1, 48, endpoint=False):
            cols.append(tuple(int(round(255 * v)) for v in rgb + (1 - rgb) * t))
        for t in np.linspace(0, 0.7, 12)[1:]:
            cols.append(tuple(int(round(255 * v)) for v in rgb * (1 - t)))
    # blends of the two team colours (overlapping lines)
    o, bl = (np.array(matplotlib.colors.to_rgb(ROLE_STYLE[r]["color"])) for r in ("leader", "ally"))
    for t in np.linspace(0.2, 0.8, 4):
        cols.append(tuple(int(round(255 * v)) for v in o * t + bl * (1 - t)))
    return np.array(cols[:256], dtype=np.int32)


def _to_palette(rgb, pal):
    """An RGB PIL image mapped exactly onto the palette (nearest colour, no dithering)."""
    from PIL import Image

    a = np.asarray(rgb, dtype=np.int32)
    packed = (a[..., 0] << 16) | (a[..., 1] << 8) | a[..., 2]
    uniq, inv = np.unique(packed.ravel(), return_inverse=True)
    u = np.stack([(uniq >> 16) & 255, (uniq >> 8) & 255, uniq & 255], axis=1)
    d = ((u[:, None, :] - pal[None, :, :]) ** 2).sum(axis=2)
    idx = d.argmin(axis=1).astype(np.uint8)[inv].reshape(packed.shape)
    im = Image.fromarray(idx, mode="P")
    flat = pal.ravel().tolist()
    im.putpalette(flat + [255] * (768 - len(flat)))
    return im


def _writer(fps):
    from matplotlib.animation import PillowWriter

    pal = _palette()

    class PaletteWriter(PillowWriter):
        def grab_frame(self, **savefig_kwargs):
            super().grab_frame(**savefig_kwargs)
            self._frames[-1] = _to_palette(self._frames[-1].convert("RGB"), pal)

    return PaletteWriter(fps=fps)


def render_gif(ep, path, fps=8, max_frames=120, trail=8, dpi=80):
    from matplotlib.animation import FuncAnimation

    frames = choose_frames(ep.steps, max_frames)
    stride = max(1, (ep.steps[-1] - ep.steps[0]) // max(1, len(frames) - 1)) if len(frames) > 1 else 1
    fade = FADE_FRAMES * stride  # steps over which a collected resource fades out
    plt = render.pyplot()
    size = ep.size
    fig, ax = plt.subplots(figsize=(6.6, 5.0))
    fig.subplots_adjust(left=0.09, right=0.68, bottom=0.1, top=0.88)
    _axes(ax, size)
    _legend(ax)
    ms = _marker_size(size)
    res = ax.scatter(ep.res_xy[:, 0], ep.res_xy[:, 1], s=ms, c=RESOURCE_COLOR, lw=0, zorder=1)
    base = np.array(matplotlib.colors.to_rgba(RESOURCE_COLOR))
    agents = sorted(ep.paths)
    trails, heads, tags = {}, {}, {}
    for a in agents:
        s = _style(ep.role[a])
        z = 2 if ep.role[a] == "adversary" else 3
        trails[a], = ax.plot([], [], color=s["color"], ls=s["ls"], lw=s["lw"], zorder=z)
        heads[a], = ax.plot([], [], marker=s["marker"], color=s["color"], mfc=s["mfc"],
                            ms=s["ms"] * 0.8, mew=1.2, ls="", zorder=z + 2)
        tags[a] = ax.text(0, 0, ep.labels[a], fontsize=6, color=s["color"], zorder=z + 3)
    title = ax.set_title("", fontsize=9)

    def update(t):
        # Resources: present (full), collected within `fade` steps (fading), gone (hidden).
        age = t - ep.res_step  # < 0: not yet collected (inf steps are never collected)
        alpha = np.where(age < 0, 1.0, np.clip(1.0 - (age + 1) / float(fade + 1), 0.0, 1.0))
        cols = np.tile(base, (len(alpha), 1))
        cols[:, 3] = alpha
        fading = (age >= 0) & (alpha > 0)
        cols[fading, :3] = (0.6, 0.6, 0.6)
        if len(alpha):
            res.set_facecolors(cols)
            res.set_sizes(np.where(age < 0, ms, ms * (1.0 + 2.0 * alpha)))
        for a in agents:
            p = ep.paths[a]
            seen = [k for k in sorted(p) if t - trail <= k <= t]
            if not seen or t not in p:
                trails[a].set_data([], [])
                heads[a].set_data([], [])
                tags[a].set_visible(False)
                continue
            trails[a].set_data([p[k][0] for k in seen], [p[k][1] for k in seen])
            heads[a].set_data([p[t][0]], [p[t][1]])
            tags[a].set_position((p[t][0] + 0.012 * size, p[t][1] - 0.012 * size))
            tags[a].set_visible(True)
        team, adv = ep.collected_by(t)
        title.set_text("episode %d, step %d / %d\ncollected: team %d, adversaries %d"
                       % (ep.episode, t, ep.steps[-1], team, adv))
        return []

    anim = FuncAnimation(fig, update, frames=frames, blit=False)
    anim.save(path, writer=_writer(fps), dpi=dpi)
    plt.close(fig)
    return path


def add_arguments(p):
    p.add_argument("trace_dir", help="directory with trace.csv, resources.csv (config.toml)")
    p.add_argument("--episode", type=int, help="episode to show (default: the first)")
    p.add_argument("--out", help="output prefix (default TRACE_DIR/replay-ep<E>)")
    p.add_argument("--fps", type=int, default=8, help="GIF frames per second (default 8)")
    p.add_argument("--max-frames", type=int, default=120,
                   help="at most this many GIF frames; steps are subsampled (default 120)")
    p.add_argument("--trail", type=int, default=8, help="steps of trail behind each agent")
    p.add_argument("--no-gif", action="store_true", help="only the PNG")


def run(a):
    if not R.has_trace(a.trace_dir):
        print("replay: no trace.csv in %s" % a.trace_dir, file=sys.stderr)
        return 2
    ep = Episode(a.trace_dir, a.episode)
    prefix = a.out or os.path.join(a.trace_dir, "replay-ep%d" % ep.episode)
    if os.path.dirname(prefix):
        os.makedirs(os.path.dirname(prefix), exist_ok=True)
    print(render_png(ep, prefix + ".png"))
    if not a.no_gif:
        import importlib.util
        if importlib.util.find_spec("PIL") is None:
            print("replay: Pillow is missing (apt-get install python3-pil): GIF not written",
                  file=sys.stderr)
            return 1
        print(render_gif(ep, prefix + ".gif", fps=a.fps, max_frames=a.max_frames, trail=a.trail))
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="forage_report replay", description=__doc__.split("\n")[0])
    add_arguments(p)
    return run(p.parse_args(argv))
