"""The README's claims table says what results/claims.csv says: each claim's verdict in
the confirmatory columns (the primary family; the tuned family, "-" for a claim outside
it; "planned, not run" / "in progress" while a family has no verdicts) and in each pilot
column, so the front page cannot go stale; and its words on the communication study follow
results/communication.md (planned, under way, or how far the channel shrinks), and each
communication verdict it quotes is results/communication.csv's.

    /usr/bin/python3 -m unittest tests/plots/test_readme.py   (from the repository root)
"""

import csv
import os
import re
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "plots"))
from forage_report import plan as planmod  # noqa: E402
NOT_YET = ("planned, not run", "in progress")


def readme_table(path):
    """({column header: index}, {claim id: [cells]}) of the README's claims table."""
    with open(path, encoding="utf-8") as f:
        lines = [ln.strip() for ln in f]
    start = next(i for i, ln in enumerate(lines) if ln.startswith("| id | claim of the paper |"))
    header = [c.strip() for c in lines[start].strip("|").split("|")]
    rows = {}
    for ln in lines[start + 2:]:
        if not ln.startswith("|"):
            break
        cells = [c.strip() for c in ln.strip("|").split("|")]
        rows[cells[0]] = cells
    return {h: i for i, h in enumerate(header)}, rows


def verdicts(path, family="primary"):
    """{(lr label, id): verdict} of a family of claims.csv."""
    with open(path, encoding="utf-8") as f:
        return {(r["lr"], r["id"]): r["verdict"] for r in csv.DictReader(f)
                if r["family"] == family}


def tuned_ids(plan):
    """{primary claim id: its tuned family's id} of the plan (d1 -> d1.tuned)."""
    return {c.id.split(".")[0]: c.id for c in planmod.load(plan).claims if c.family == "tuned"}


class ReadmeTest(unittest.TestCase):
    def test_the_claims_table_says_what_claims_csv_says(self):
        cols, rows = readme_table(os.path.join(REPO, "README.md"))
        v = verdicts(os.path.join(REPO, "results", "claims.csv"))
        ids = sorted({i for _, i in v})
        self.assertEqual(sorted(rows), ids)
        conf = next(h for h in cols if h.startswith("confirmatory, primary"))
        pilots = {h: re.search(r"lr ([0-9.]+)", h).group(1) for h in cols if h.startswith("pilot")}
        self.assertEqual(sorted(pilots.values()), sorted({lr for lr, _ in v} - {"confirmatory"}))
        for cid in ids:
            row = rows[cid]
            want = v.get(("confirmatory", cid))
            if want is None:
                self.assertIn(row[cols[conf]], NOT_YET, cid)
            else:
                self.assertEqual(row[cols[conf]], want, cid)
            for h, lr in pilots.items():
                self.assertEqual(row[cols[h]], v[(lr, cid)], "%s, %s" % (cid, h))

    def test_the_tuned_column_says_what_claims_csv_says(self):
        cols, rows = readme_table(os.path.join(REPO, "README.md"))
        v = verdicts(os.path.join(REPO, "results", "claims.csv"), "tuned")
        tuned = tuned_ids(os.path.join(REPO, "suites", "confirmatory", "plan.toml"))
        self.assertEqual(sorted(tuned), ["d1", "d2", "d3", "x1"])
        col = cols[next(h for h in cols if h.startswith("confirmatory, tuned"))]
        for cid, row in rows.items():
            if cid not in tuned:
                self.assertEqual(row[col], "-", cid)
            elif ("confirmatory", tuned[cid]) in v:
                self.assertEqual(row[col], v[("confirmatory", tuned[cid])], cid)
            else:
                self.assertIn(row[col], NOT_YET, cid)

    def test_the_communication_study_is_described_as_it_stands(self):
        # The README's words follow results/communication.md: planned, under way, or (a
        # family decided) how far the channel shrinks, with the report's own number.
        with open(os.path.join(REPO, "README.md"), encoding="utf-8") as f:
            readme = " ".join(f.read().split())
        with open(os.path.join(REPO, "results", "communication.md"), encoding="utf-8") as f:
            md = f.read()
        shrink = next((ln for ln in md.splitlines()
                       if ln.startswith("- How far the channel shrinks:")), None)
        if "**Planned, not run**" in md:
            self.assertIn("planned, not yet run", readme)
            return
        self.assertNotIn("planned, not yet run", readme)
        if shrink is None:
            self.assertIn("communication study is under way", readme)
            return
        pct = re.search(r", ([0-9.e+-]+)% of the perfect channel's", shrink)
        self.assertIn(pct.group(1) + "%" if pct else "no degraded channel", readme, shrink)

    def test_quoted_communication_verdicts_are_communication_csvs(self):
        # Each "`id`, verdict: est [lo, hi]" the README quotes is that claim's row of
        # results/communication.csv, no id is named without it, and a decided family is
        # quoted at least once.
        with open(os.path.join(REPO, "README.md"), encoding="utf-8") as f:
            readme = " ".join(f.read().split())
        with open(os.path.join(REPO, "results", "communication.csv"), encoding="utf-8") as f:
            rows = {r["id"]: r for r in csv.DictReader(f)}
        quoted = re.findall(r"`([a-z][a-z0-9.-]*)`, ([a-z ,]+?): (-?[0-9.]+) "
                            r"\[(-?[0-9.]+), (-?[0-9.]+)\]", readme)
        for cid, verdict, est, lo, hi in quoted:
            self.assertIn(cid, rows, "the README quotes %s, which communication.csv lacks" % cid)
            r = rows[cid]
            self.assertEqual(verdict, r["verdict"], cid)
            self.assertEqual((est, lo, hi), tuple("%.1f" % float(r[k])
                                                  for k in ("estimate", "ci_lo", "ci_hi")), cid)
        named = {c for c in re.findall(r"`([a-z][a-z0-9.-]*)`", readme) if c in rows}
        self.assertEqual(named - {c for c, *_ in quoted}, set(), "named without its verdict")
        for family in {r["family"] for r in rows.values()}:
            self.assertIn(family, {rows[c]["family"] for c, *_ in quoted},
                          "family %s is decided but the README quotes none of it" % family)


if __name__ == "__main__":
    unittest.main()
