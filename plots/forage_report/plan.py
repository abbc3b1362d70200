"""The confirmatory plan (suites/confirmatory/plan.toml) read into records: cells, margins
and claims, each claim one record with its parts as linear contrasts. The file is checked
whole: an unknown key, a cell or margin a claim names but the plan does not declare, or a
part without weights is a PlanError naming the file and the key."""

import hashlib
import tomllib
from dataclasses import dataclass, field

import numpy as np

from . import stats

KINDS = ("greater", "within", "ratio_within")
MEASURES = ("win_rate", "lead", "collection", "explorer_gap", "step_ms")
TUNED = "@tuned"

_PLAN_KEYS = {"id", "level", "correction", "power", "eval_episodes", "seeds", "learning_rate"}
_CELL_KEYS = {"approach", "lifetimes", "episodes_per_lifetime", "suite"}
_CLAIM_KEYS = {"id", "family", "paper", "kind", "margin", "margin_from", "parts", "alternative"}
_PART_KEYS = {"measure", "cells", "weights", "slope_x", "threshold"}
_TOP = {"plan", "evaluation", "tuning", "timing", "cells", "margins", "claims"}


class PlanError(ValueError):
    pass


@dataclass(frozen=True)
class Cell:
    name: str
    approach: str
    lifetimes: int = 0
    episodes_per_lifetime: int = 0
    suite: str = ""  # "" for the main suites, "timing" for the timing suite's cells


@dataclass(frozen=True)
class Part:
    measure: str
    cells: tuple
    weights: tuple
    threshold: float = 0.0


@dataclass
class Claim:
    id: str
    family: str
    paper: str
    kind: str
    parts: list
    margin: float = 0.0          # "greater": H_fails is a part below threshold + margin
    band: tuple = (0.0, 0.0)     # "within" / "ratio_within": (lo, hi)
    alternative: dict = field(default_factory=dict)

    def cells(self):
        return sorted({c for p in self.parts for c in p.cells})


@dataclass
class Plan:
    path: str
    sha256: str
    raw: dict
    cells: dict
    claims: list

    @property
    def seeds(self):
        return list(self.raw["plan"]["seeds"])

    @property
    def eval_episodes(self):
        return int(self.raw["plan"]["eval_episodes"])

    @property
    def level(self):
        return float(self.raw["plan"]["level"])

    @property
    def learning_rate(self):
        return float(self.raw["plan"]["learning_rate"])

    def family(self, name):
        return [c for c in self.claims if c.family == name]

    def families(self):
        return list(dict.fromkeys(c.family for c in self.claims))


def _unknown(path, where, table, allowed):
    extra = sorted(set(table) - set(allowed))
    if extra:
        raise PlanError("%s: %s: unknown key '%s'" % (path, where, extra[0]))


def _part(path, where, spec):
    _unknown(path, where, spec, _PART_KEYS)
    if spec.get("measure") not in MEASURES:
        raise PlanError("%s: %s.measure: must be one of %s" % (path, where, ", ".join(MEASURES)))
    cells = tuple(spec.get("cells", ()))
    if "slope_x" in spec:
        weights = tuple(float(w) for w in stats.slope_weights(spec["slope_x"]))
    else:
        weights = tuple(float(w) for w in spec.get("weights", ()))
    return Part(spec["measure"], cells, weights, float(spec.get("threshold", 0.0)))


def _claim(path, i, spec, margins):
    where = "claims[%d]" % i
    _unknown(path, where, spec, _CLAIM_KEYS)
    if spec.get("kind") not in KINDS:
        raise PlanError("%s: %s.kind: must be one of %s" % (path, where, ", ".join(KINDS)))
    parts = [_part(path, "%s.parts[%d]" % (where, j), p) for j, p in enumerate(spec["parts"])]
    claim = Claim(spec["id"], spec["family"], spec["paper"], spec["kind"], parts,
                  alternative=dict(spec.get("alternative", {})))
    source = spec.get("margin_from")
    if source is not None and source not in margins:
        raise PlanError("%s: %s.margin_from: no margin '%s'" % (path, where, source))
    m = margins.get(source, {})
    if claim.kind == "ratio_within":
        claim.band = (float(m["lo"]), float(m["hi"]))
    elif claim.kind == "within":
        claim.band = (-float(m["value"]), float(m["value"]))
    else:
        claim.margin = float(m["value"]) if source else float(spec.get("margin", 0.0))
    for j, p in enumerate(parts):
        want = 2 if claim.kind == "ratio_within" else len(p.cells)
        if len(p.cells) != want or (claim.kind != "ratio_within" and len(p.weights) != want):
            raise PlanError("%s: %s.parts[%d]: needs %d cells and as many weights"
                            % (path, where, j, want))
    return claim


def load(path):
    """The plan at path, checked, with the sha256 of its bytes."""
    with open(path, "rb") as f:
        data = f.read()
    try:
        raw = tomllib.loads(data.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise PlanError("%s: %s" % (path, e)) from None
    try:
        return _build(path, data, raw)
    except (KeyError, TypeError, ValueError, AttributeError) as e:
        if isinstance(e, PlanError):
            raise
        raise PlanError("%s: a table or key is missing or malformed: %s" % (path, e)) from None


def _build(path, data, raw):
    _unknown(path, "top level", raw, _TOP)
    _unknown(path, "[plan]", raw["plan"], _PLAN_KEYS)
    cells = {}
    for name, spec in raw["cells"].items():
        _unknown(path, "[cells.%s]" % name, spec, _CELL_KEYS)
        cells[name] = Cell(name, spec["approach"], int(spec.get("lifetimes", 0)),
                           int(spec.get("episodes_per_lifetime", 0)), spec.get("suite", ""))
    claims = [_claim(path, i, c, raw["margins"]) for i, c in enumerate(raw["claims"])]
    for c in claims:
        for name in c.cells():
            if name.removesuffix(TUNED) not in cells:
                raise PlanError("%s: claim %s: no cell '%s'" % (path, c.id, name))
    return Plan(path, hashlib.sha256(data).hexdigest(), raw, cells, claims)


def ratio_contrasts(part, band):
    """The two linear contrasts of a ratio band a / b in (lo, hi): a - hi b < 0 and
    a - lo b > 0, as weights over the part's two cells."""
    lo, hi = band
    return np.array([1.0, -hi]), np.array([1.0, -lo])
