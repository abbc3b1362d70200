"""The plan's claims decided on per-seed data: each claim (a plan.Claim record) gives its
parts' estimates with 95% t intervals, the p-values of H_holds and H_fails, and, after
Holm over its family, one verdict.

Data are {cell name: {measure: 1-D array over seeds}}; nothing here reads files."""

import math
from dataclasses import dataclass, field

import numpy as np

from . import plan as planmod
from . import stats

HOLDS, FAILS, BOTH, UNDECIDED = ("holds", "does not hold", "holds, by less than the margin",
                                 "undecided")
NO_DATA, TOO_FEW, NO_SPREAD = "no data", "too few seeds", "no spread"


@dataclass
class PartResult:
    part: planmod.Part
    ci: stats.CI
    p_holds: float
    p_fails: float
    label: str = ""


@dataclass
class ClaimResult:
    claim: planmod.Claim
    parts: list = field(default_factory=list)
    p_holds: float = math.nan
    p_fails: float = math.nan
    missing: str = ""            # why there is no test (no data, too few seeds)
    adj_holds: float = math.nan
    adj_fails: float = math.nan
    verdict: str = NO_DATA
    seeds: int = 0


def _groups(part, data):
    """The part's per-seed arrays, or the reason there are none."""
    groups = []
    for c in part.cells:
        v = data.get(c, {}).get(part.measure)
        if v is None or len(v) == 0:
            return None, NO_DATA + " (%s)" % c
        groups.append(np.asarray(v, dtype=float))
    n = min(len(g) for g in groups)
    if n < stats.MIN_SEEDS:
        return None, "%s (%d in %s, need %d)" % (TOO_FEW, n, part.cells[
            int(np.argmin([len(g) for g in groups]))], stats.MIN_SEEDS)
    if all(np.all(g == g[0]) for g in groups):
        # A t test needs spread: every seed of every cell scored the same.
        return None, NO_SPREAD + " (every seed of %s scored the same)" % ", ".join(part.cells)
    return groups, ""


def _greater_part(part, groups, margin):
    w = part.weights
    ci = stats.contrast_ci(groups, w)
    p_h = stats.p_greater(groups, w, part.threshold)
    p_f = stats.p_less(groups, w, part.threshold + margin)
    return PartResult(part, ci, p_h, p_f)


def _within_part(part, groups, band):
    lo, hi = band
    w = part.weights
    ci = stats.contrast_ci(groups, w)
    p_h = max(stats.p_greater(groups, w, lo), stats.p_less(groups, w, hi))
    p_f = min(1.0, 2 * min(stats.p_greater(groups, w, hi), stats.p_less(groups, w, lo)))
    return PartResult(part, ci, p_h, p_f)


def _ratio_part(part, groups, band):
    w_hi, w_lo = planmod.ratio_contrasts(part, band)
    ci = stats.ratio_ci(groups[0], groups[1])
    p_h = max(stats.p_less(groups, w_hi, 0.0), stats.p_greater(groups, w_lo, 0.0))
    p_f = min(1.0, 2 * min(stats.p_greater(groups, w_hi, 0.0), stats.p_less(groups, w_lo, 0.0)))
    return PartResult(part, ci, p_h, p_f)


def evaluate(claim, data):
    """One claim on data, before the family's correction."""
    out = ClaimResult(claim)
    for part in claim.parts:
        groups, why = _groups(part, data)
        if groups is None:
            out.missing = why
            out.verdict = next(w for w in (TOO_FEW, NO_SPREAD, NO_DATA) if why.startswith(w))
            out.parts = []
            return out
        if claim.kind == "greater":
            out.parts.append(_greater_part(part, groups, claim.margin))
        elif claim.kind == "within":
            out.parts.append(_within_part(part, groups, claim.band))
        else:
            out.parts.append(_ratio_part(part, groups, claim.band))
        out.seeds = min(out.seeds or 10 ** 9, min(len(g) for g in groups))
    k = len(out.parts)
    # H_holds needs every part (intersection-union); H_fails any part (Bonferroni union).
    out.p_holds = max(p.p_holds for p in out.parts)
    out.p_fails = min(1.0, k * min(p.p_fails for p in out.parts))
    return out


def decide(results, alpha):
    """Holm over the family's tested hypotheses (two per claim with data), then each
    claim's verdict. results: the ClaimResults of one family, changed in place."""
    tested = [r for r in results if not r.missing]
    p = [x for r in tested for x in (r.p_holds, r.p_fails)]
    reject, adj = stats.holm(p, alpha)
    for i, r in enumerate(tested):
        r.adj_holds, r.adj_fails = float(adj[2 * i]), float(adj[2 * i + 1])
        h, f = bool(reject[2 * i]), bool(reject[2 * i + 1])
        r.verdict = BOTH if h and f else HOLDS if h else FAILS if f else UNDECIDED
    return results


def evaluate_family(claims, data, alpha=0.05):
    return decide([evaluate(c, data) for c in claims], alpha)
