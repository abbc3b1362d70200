"""The plan's power analysis: for every hypothesis of every claim, the seeds per cell that
reach the plan's power at its alternative, at the Bonferroni level alpha / m (m the
hypotheses of the family: Holm rejects at least what Bonferroni does, so this is a floor
on its power). Returns rows; docs/confirmatory-plan.md is their table."""

import numpy as np

import forage_results as R

from . import plan as planmod
from . import power as P


def _var(spread, part):
    """Per-cell planning variances of a part's measure: spread[measure] is one variance
    for every cell or a {cell: variance} mapping."""
    v = spread[part.measure]
    if isinstance(v, dict):
        return np.array([v[c.removesuffix(planmod.TUNED)] for c in part.cells])
    return np.full(len(part.cells), float(v))


def _iut(powers):
    """Power of an intersection-union test from its parts' powers (a lower bound)."""
    return max(0.0, 1.0 - sum(1.0 - p for p in powers))


def _greater(claim, spread, alpha, n):
    """(power of H_holds, power of H_fails) of a "greater" claim at n seeds per cell."""
    k = len(claim.parts)
    holds, fails = [], []
    for j, part in enumerate(claim.parts):
        v, w = _var(spread, part), np.array(part.weights)
        alt = claim.margin if claim.margin > 0 else claim.alternative[part.measure]
        alt = alt[j] if isinstance(alt, list) else alt
        holds.append(P.power_greater(alt, v, w, n, alpha))
        # H_fails at the claim's null (margin > 0: no effect) or alt below the threshold.
        below = claim.margin if claim.margin > 0 else alt
        fails.append(P.power_greater(below, v, -w, n, alpha / k))
    return _iut(holds), max(fails)


def _within(claim, spread, alpha, n):
    k = len(claim.parts)
    holds, fails = [], []
    for part in claim.parts:
        v = _var(spread, part)
        if claim.kind == "ratio_within":
            lo, hi = claim.band
            r_in, r_out = claim.alternative["step_ratio_holds"], claim.alternative["step_ratio_fails"]
            mean_b = claim.alternative.get("den_mean", 1.0)
            w_hi, w_lo = planmod.ratio_contrasts(part, claim.band)
            # at ratio r the contrast a - c b is (r - c) mean_b
            p_hi = P.power_greater((hi - r_in) * mean_b, v, -w_hi, n, alpha)
            p_lo = P.power_greater((r_in - lo) * mean_b, v, w_lo, n, alpha)
            holds.append(_iut([p_hi, p_lo]))
            fails.append(P.power_greater((r_out - hi) * mean_b, v, w_hi, n, alpha / (2 * k)))
        else:
            w, delta = np.array(part.weights), claim.band[1]
            holds.append(P.power_tost(0.0, delta, v, w, n, alpha))
            fails.append(P.power_greater(delta, v, w, n, alpha / (2 * k)))
    return _iut(holds), max(fails)


def power_at(claim, spread, alpha, n):
    fn = _greater if claim.kind == "greater" else _within
    return fn(claim, spread, alpha, n)


def size(plan, spread, families=("primary",), n_max=400):
    """Rows (claim, hypothesis, level, seeds per cell needed) for the claims of the given
    families, m = twice the claims of the family."""
    rows = []
    target = float(plan.raw["plan"]["power"])
    alpha0 = 1.0 - plan.level
    for fam in families:
        claims = plan.family(fam)
        alpha = alpha0 / (2 * len(claims))
        for c in claims:
            for h, name in ((0, "holds"), (1, "fails")):
                need = P.seeds_for(lambda n: power_at(c, spread, alpha, n)[h] , target, 3, n_max)
                timing = any(plan.cells[x.removesuffix(planmod.TUNED)].suite == "timing"
                             for x in c.cells())
                rows.append({"family": fam, "claim": c.id, "hypothesis": name,
                             "alpha": alpha, "seeds": need, "timing": timing})
    return rows


def _episode_scores(run):
    """Per evaluation episode of a run: {measure: array}."""
    team, adv = R.eval_per_agent(run)
    return {"win_rate": 100.0 * (team > adv), "lead": team - adv, "collection": team}


def pilot_spread(res, lr, episodes, confidence=0.8):
    """Planning variances of a seed's score at `episodes` evaluation episodes, from a
    pilot (forage_results.Results) at one learning rate: for each outcome measure, the
    upper `confidence` bound of the pooled seed-to-seed variance (evaluation noise taken
    out) plus the largest mean within-seed episode variance over `episodes`. Returns
    (spread, rows) with rows per cell for the report."""
    seed_v, dof, ep_v, rows = {}, [], {}, []
    for key in sorted(res.keys(), key=lambda k: k.sort_key()):
        if not R.runs._isclose(key.lr, lr):
            continue
        runs = res.get(key.approach, key.lr, (key.lifetimes, key.epl) if key.approach == "sharing" else None)
        if len(runs) < 2:
            continue
        scores = [_episode_scores(r) for r in runs]
        e_pilot = len(scores[0]["win_rate"])
        row = {"cell": key.label(), "seeds": len(runs), "episodes": e_pilot}
        for m in ("win_rate", "lead", "collection"):
            means = [s[m].mean() for s in scores]
            within = [s[m].var(ddof=1) for s in scores]
            v = P.seed_variance(means, within, e_pilot)
            seed_v.setdefault(m, []).append(v)
            ep_v[m] = max(ep_v.get(m, 0.0), float(np.mean(within)))
            row[m] = (float(np.var(means, ddof=1)), v, float(np.mean(within)))
        dof.append(len(runs) - 1)
        rows.append(row)
    spread = {}
    for m, vs in seed_v.items():
        _, upper = P.pooled_upper(vs, dof, confidence)
        spread[m] = upper + ep_v[m] / episodes
    return spread, rows


def _upper(values, confidence):
    v = np.asarray([x for x in values if x is not None], dtype=float)
    return P.pooled_upper([float(np.var(v, ddof=1))], [len(v) - 1], confidence)[1]


def pilot_extra_spread(res, lr, confidence=0.8):
    """Planning variances of explorer_gap (sharing 10 x 40) and of step_ms per timing
    cell (CPU ms per step of the pilot's runs made on one CPU model), upper bounds."""
    sharing = res.get("sharing", lr, (10, 40))
    out = {"explorer_gap": _upper([(R.explorer_gap(r) or (None,))[0] for r in sharing],
                                  confidence)}
    steps = {}
    for approach in ("sharing", "marl", "centralised"):
        runs = res.get(approach, lr, (10, 40) if approach == "sharing" else None)
        model = sorted({r.manifest.get("cpu_model", "") for r in runs})[0]
        steps["timing-" + approach] = _upper(
            [R.step_cpu_ms(r) for r in runs if r.manifest.get("cpu_model", "") == model],
            confidence)
    out["step_ms"] = steps
    return out
