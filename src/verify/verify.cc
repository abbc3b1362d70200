#include "verify/verify.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "core/files.h"
#include "results/run_dir.h"
#include "results/schema.h"

namespace forage::verify {
namespace fs = std::filesystem;
using results::CsvField;
using results::InspectRun;
using results::Manifest;
using results::ReadText;
using results::RunCheck;
using results::RunState;

namespace {

constexpr double kSigmas = 3.0;

enum class Outcome { kIdentical, kDiffers, kStatAgrees, kStatDiffers };

const char* OutcomeName(Outcome o) {
  switch (o) {
    case Outcome::kIdentical:
      return "bit-identical";
    case Outcome::kDiffers:
      return "differs";
    case Outcome::kStatAgrees:
      return "agrees statistically";
    case Outcome::kStatDiffers:
      return "differs statistically";
  }
  return "?";
}

struct RunResult {
  std::string id;  // path relative to the roots
  Outcome outcome = Outcome::kIdentical;
  std::string detail;
};

// Where lines X and Y (line I of a file whose lines are LINES) first differ: the CSV
// column when the file has a header, and both lines from a little before that place, so
// that a long line's difference is in view.
std::string DifferenceText(const std::vector<std::string>& lines, const std::string& x,
                           const std::string& y, size_t i) {
  size_t at = 0;
  while (at < x.size() && at < y.size() && x[at] == y[at]) ++at;
  std::string column;
  if (i > 0 && !lines.empty()) {
    const auto header = results::ParseCsv(lines[0] + "\n");
    const size_t field = static_cast<size_t>(std::count(x.begin(), x.begin() + at, ','));
    if (!header.empty() && field < header[0].size()) column = ", column " + header[0][field];
  }
  const size_t from = at > 40 ? at - 40 : 0;
  auto excerpt = [&](const std::string& s) {
    return (from > 0 ? "..." : "") + s.substr(std::min(from, s.size()), 160) +
           (s.size() > from + 160 ? "..." : "");
  };
  return column + ": reference `" + excerpt(x) + "`, new `" + excerpt(y) + "`";
}

// The first difference between two runs' deterministic content: "" when none.
std::string FirstDifference(const std::string& ref_dir, const std::string& new_dir) {
  std::vector<std::string> names = results::RunFiles();
  for (const auto& t : results::TraceFiles()) names.push_back(t);
  names.push_back(results::kManifest);
  for (const std::string& name : names) {
    const auto a = ReadText(ref_dir + "/" + name);
    const auto b = ReadText(new_dir + "/" + name);
    if (!a && !b) continue;
    if (!a || !b) return name + ": only in " + (a ? "the reference" : "the new results");
    const auto la = results::DeterministicLines(name, *a);
    const auto lb = results::DeterministicLines(name, *b);
    for (size_t i = 0; i < std::max(la.size(), lb.size()); ++i) {
      const std::string x = i < la.size() ? la[i] : "<end of file>";
      const std::string y = i < lb.size() ? lb[i] : "<end of file>";
      if (x != y) return name + " line " + std::to_string(i + 1) + DifferenceText(la, x, y, i);
    }
  }
  // Model files (run.save_models) are output only: compared, whole, where both sides have
  // them (a record without models agrees with new results that have them).
  std::error_code ec;
  std::vector<std::string> models;
  for (const auto& entry : fs::directory_iterator(ref_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (results::IsModelFile(name)) models.push_back(name);
  }
  std::sort(models.begin(), models.end());
  for (const std::string& name : models) {
    const auto a = ReadText(ref_dir + "/" + name);
    const auto b = ReadText(new_dir + "/" + name);
    if (a && b && *a != *b) return name + ": the networks' bytes differ";
  }
  return "";
}

EvalMeans ReadEvalMeans(const std::string& dir, const Manifest& m) {
  EvalMeans e;
  e.wins = m.eval_successes;
  const auto text = ReadText(dir + "/eval.csv");
  if (!text) return e;
  const auto rows = results::ParseCsv(*text);
  if (rows.size() < 2) return e;
  const auto col = std::find(rows[0].begin(), rows[0].end(), "team_resources") - rows[0].begin();
  double sum = 0;
  for (size_t r = 1; r < rows.size(); ++r) {
    if (static_cast<size_t>(col) < rows[r].size()) sum += std::atof(rows[r][col].c_str());
  }
  e.team = sum / static_cast<double>(rows.size() - 1);
  return e;
}

struct Stats {
  double mean = 0, var = 0;
  int n = 0;
};

Stats Summarise(const std::vector<double>& v) {
  Stats s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= s.n;
  if (s.n > 1) {
    for (double x : v) s.var += (x - s.mean) * (x - s.mean);
    s.var /= s.n - 1;
  }
  return s;
}

std::string Fmt(double v, int digits = 2) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string Parent(const std::string& rel) { return fs::path(rel).parent_path().string(); }

// The claims' verdicts of a root (ROOT/claims.csv from python3 -m forage_report claims): (id, lr)
// -> verdict, and whether it rests on measured time (depends_on = timing).
struct Claim {
  std::string verdict;
  bool timing = false;
};
std::map<std::string, Claim> ReadClaims(const std::string& root) {
  std::map<std::string, Claim> out;
  const auto text = ReadText(root + "/claims.csv");
  if (!text) return out;
  const auto rows = results::ParseCsv(*text);
  if (rows.empty()) return out;
  auto index = [&](const char* name) {
    return static_cast<size_t>(std::find(rows[0].begin(), rows[0].end(), name) - rows[0].begin());
  };
  const size_t id = index("id"), lr = index("lr"), verdict = index("verdict"),
               depends = index("depends_on");
  for (size_t r = 1; r < rows.size(); ++r) {
    if (std::max({id, lr, verdict}) >= rows[r].size()) continue;
    // Without a depends_on column, e1 and e2 are the timing claims.
    const std::string base = rows[r][id].substr(0, rows[r][id].find('.'));
    const bool timing =
        depends < rows[r].size() ? rows[r][depends] == "timing" : base == "e1" || base == "e2";
    out[rows[r][id] + " (lr " + rows[r][lr] + ")"] = {rows[r][verdict], timing};
  }
  return out;
}

// One line per distinct set of facts on a side, with how many runs have it.
std::string FactsTable(const std::map<std::string, int>& facts) {
  std::string out;
  for (const auto& [f, n] : facts) out += "- " + std::to_string(n) + " run(s): " + f + "\n";
  return out;
}

std::string DescribeFacts(const Manifest& m) {
  std::string out = results::FactsSignature(m);
  for (const char* k : {"blas_variant", "cpu_model", "forage_version"}) {
    out += std::string(";") + k + "=" + results::KeyText(m, k);
  }
  // Only runs made under an analysis plan name one; the facts of the others have no
  // plan_sha256.
  if (!m.plan_sha256.empty()) out += ";plan_sha256=" + m.plan_sha256;
  return out;
}

// Both sides' runs: every run of NEW beside the reference's at the same path.
struct Sides {
  std::vector<std::string> new_runs, ref_runs;
  std::map<std::string, RunCheck> ref_checks, new_checks;
  std::set<std::string> suites;  // the reference suites of NEW's runs
};

// Reads both sides into SIDES; returns the bad input found (a run the reference lacks,
// a damaged reference run), one message each.
std::vector<std::string> ReadSides(const Options& options, Sides& sides) {
  sides.new_runs = results::FindRuns(options.candidate);
  sides.ref_runs = results::FindRuns(options.reference);
  const std::set<std::string> ref_set(sides.ref_runs.begin(), sides.ref_runs.end());
  std::vector<std::string> bad;
  for (const std::string& rel : sides.new_runs) {
    RunCheck n = InspectRun(options.candidate + "/" + rel);
    if (!ref_set.count(rel)) {
      bad.push_back(rel + ": no such run in " + options.reference +
                    (n.manifest ? " (suite " + n.manifest->suite + ")" : ""));
      continue;
    }
    RunCheck r = InspectRun(options.reference + "/" + rel);
    if (r.state != RunState::kComplete) {
      bad.push_back(rel + ": the reference run is damaged: " + r.problem);
      continue;
    }
    sides.suites.insert(r.manifest->suite);
    sides.new_checks[rel] = std::move(n);
    sides.ref_checks[rel] = std::move(r);
  }
  return bad;
}

// The reference cells of NEW's suites and their seed-to-seed spread, pooled.
struct Spread {
  std::map<std::string, std::vector<EvalMeans>> cells;  // cell path -> per seed
  int runs = 0;                                         // reference runs of the suites
  int df = 0;
  double sd_wins = 0, sd_team = 0;
};

Spread PooledSpread(const Options& options, const Sides& sides) {
  Spread sp;
  for (const std::string& rel : sides.ref_runs) {
    RunCheck r = InspectRun(options.reference + "/" + rel);
    if (r.state != RunState::kComplete || !sides.suites.count(r.manifest->suite)) continue;
    ++sp.runs;
    sp.cells[Parent(rel)].push_back(ReadEvalMeans(options.reference + "/" + rel, *r.manifest));
  }
  double wins = 0, team = 0;
  for (const auto& [cell, seeds] : sp.cells) {
    if (seeds.size() < 2) continue;
    std::vector<double> w, t;
    for (const auto& e : seeds) w.push_back(e.wins), t.push_back(e.team);
    const int df = static_cast<int>(seeds.size()) - 1;
    wins += Summarise(w).var * df;
    team += Summarise(t).var * df;
    sp.df += df;
  }
  sp.sd_wins = sp.df ? std::sqrt(wins / sp.df) : 0;
  sp.sd_team = sp.df ? std::sqrt(team / sp.df) : 0;
  return sp;
}

// One run of NEW against the reference's: bit-identical, differs, or kStatAgrees when
// the facts differ (its cell's rule decides it later).
RunResult CompareRun(const Options& options, const std::string& rel, const RunCheck& n,
                     const RunCheck& r) {
  RunResult res{rel, Outcome::kIdentical, ""};
  if (n.state == RunState::kComplete && n.manifest->config_sha256 != r.manifest->config_sha256) {
    res.outcome = Outcome::kDiffers;
    res.detail = "another config (config_sha256 " + n.manifest->config_sha256.substr(0, 12) +
                 " against the reference's " + r.manifest->config_sha256.substr(0, 12) + ")";
    return res;
  }
  const std::string diff =
      FirstDifference(options.reference + "/" + rel, options.candidate + "/" + rel);
  if (n.state != RunState::kComplete) {
    res.outcome = Outcome::kDiffers;
    res.detail = n.state == RunState::kMissing ? "incomplete" : "damaged: " + n.problem;
    if (!diff.empty()) res.detail += "; first difference: " + diff;
  } else if (diff.empty()) {
    return res;
  } else if (results::FactsSignature(*n.manifest) == results::FactsSignature(*r.manifest)) {
    res.outcome = Outcome::kDiffers;
    res.detail = "same bit-deciding facts, different results: " + diff;
  } else {
    res.outcome = Outcome::kStatAgrees;
    res.detail = diff;
  }
  return res;
}

// Claims compared: the headline's words, the table, and how many verdicts differ.
struct ClaimsComparison {
  std::string line, table;
  int differ = 0;
};

ClaimsComparison CompareClaims(const std::map<std::string, Claim>& ref_claims,
                               const std::map<std::string, Claim>& new_claims) {
  ClaimsComparison c;
  int same = 0, counted = 0, timing_changed = 0;
  c.table = "| claim | published verdict | new verdict |\n|---|---|---|\n";
  for (const auto& [id, claim] : ref_claims) {
    const auto it = new_claims.find(id);
    const std::string now = it == new_claims.end() ? "(missing)" : it->second.verdict;
    const bool equal = now == claim.verdict;
    if (now == "(missing)" || now == "no data") {  // not evaluated from these results
      c.table += "| " + id + " | " + claim.verdict + " | " + now + " (not counted) |\n";
      continue;
    }
    if (claim.timing) {
      timing_changed += !equal;
    } else {
      ++counted;
      same += equal;
    }
    c.table += "| " + id + " | " + claim.verdict + " | " + now +
               (equal          ? ""
                : claim.timing ? " (timing: not counted)"
                               : " **differs**") +
               " |\n";
  }
  c.differ = counted - same;
  c.line = (c.differ == 0 ? "every claim's verdict reproduced (" + std::to_string(same) + " of " +
                                std::to_string(counted) + ")"
                          : std::to_string(c.differ) + " of " + std::to_string(counted) +
                                " claim verdicts differ") +
           (timing_changed ? ", " + std::to_string(timing_changed) +
                                 " verdict(s) resting on measured time changed (not counted)"
                           : "");
  return c;
}

// The claims, compared only when NEW holds every run of its suites that the reference does.
ClaimsComparison ClaimsOf(const Options& options, const Sides& sides, const Spread& spread) {
  const auto ref_claims = ReadClaims(options.reference);
  const auto new_claims = ReadClaims(options.candidate);
  if (ref_claims.empty()) return {"claims not compared: the reference has no claims.csv", "", 0};
  if (static_cast<int>(sides.new_runs.size()) < spread.runs) {
    return {"claims not compared: the new results hold " + std::to_string(sides.new_runs.size()) +
                " of the reference's " + std::to_string(spread.runs) + " runs of these suites",
            "", 0};
  }
  if (new_claims.empty()) return {"claims not compared: no claims.csv in the new results", "", 0};
  return CompareClaims(ref_claims, new_claims);
}

// Everything the report says.
struct Verification {
  std::vector<RunResult> runs;
  std::map<std::string, int> ref_facts, new_facts;
  Spread spread;
  ClaimsComparison claims;
  int counts[4] = {0, 0, 0, 0};
  int differed = 0;
  std::string headline;
};

std::string RuleText(const Spread& sp) {
  std::string md = "## Rule\n\nA run with the same config and the same bit-deciding facts (";
  for (size_t i = 0; i < results::BitDecidingKeys().size(); ++i) {
    md += (i ? ", " : "") + results::BitDecidingKeys()[i];
  }
  return md +
         ") must be byte-identical to the reference, timing apart. Otherwise, per cell: the mean "
         "over the new seeds of the evaluation wins and of the team's resources per evaluation "
         "episode may differ from the reference cell's mean by at most " +
         Fmt(kSigmas, 0) +
         " s sqrt(1/n_new + 1/n_ref), s = max(the cell's seed-to-seed SD, the SD pooled over the "
         "reference cells of these suites; for wins also the binomial SD sqrt(E p (1 - p)) of E "
         "evaluation episodes, p the cell's win rate kept within [3/N, 1 - 3/N] for its N "
         "reference episodes, the rule of three). Measured pooled SD over " +
         std::to_string(sp.cells.size()) + " reference cells (" + std::to_string(sp.df) +
         " degrees of freedom): wins " + Fmt(sp.sd_wins) + ", team resources " + Fmt(sp.sd_team) +
         ".\n\n";
}

std::string Markdown(const Verification& v, const Options& options) {
  std::string md = "# Verification\n\n**" + v.headline + ".**\n\n";
  md += "## Machine facts\n\nReference (" + options.reference + "):\n\n" + FactsTable(v.ref_facts) +
        "\nNew (" + options.candidate + "):\n\n" + FactsTable(v.new_facts) + "\n";
  md += RuleText(v.spread);
  if (!v.claims.table.empty()) md += "## Claims\n\n" + v.claims.table + "\n";
  md += "## Runs\n\n| run | result | detail |\n|---|---|---|\n";
  for (const auto& r : v.runs) {
    md += "| " + r.id + " | " + OutcomeName(r.outcome) + " | " + r.detail + " |\n";
  }
  return md;
}

std::string Csv(const Verification& v) {
  std::string csv = "run,result,detail\n";
  for (const auto& r : v.runs) {
    csv += CsvField(r.id) + "," + OutcomeName(r.outcome) + "," + CsvField(r.detail) + "\n";
  }
  return csv;
}

// Every run compared, then each statistical cell decided by CellRule.
Verification Compare(const Options& options, Sides& sides) {
  Verification v;
  v.spread = PooledSpread(options, sides);
  std::map<std::string, std::vector<std::string>> statistical;  // cell -> runs
  for (const std::string& rel : sides.new_runs) {
    const RunCheck& n = sides.new_checks[rel];
    v.ref_facts[DescribeFacts(*sides.ref_checks[rel].manifest)]++;
    if (n.state == RunState::kComplete) v.new_facts[DescribeFacts(*n.manifest)]++;
    v.runs.push_back(CompareRun(options, rel, n, sides.ref_checks[rel]));
    if (v.runs.back().outcome == Outcome::kStatAgrees) statistical[Parent(rel)].push_back(rel);
  }
  std::map<std::string, CellVerdict> cells;
  for (const auto& [cell, rels] : statistical) {
    std::vector<EvalMeans> news;
    for (const auto& rel : rels) {
      news.push_back(ReadEvalMeans(options.candidate + "/" + rel, *sides.new_checks[rel].manifest));
    }
    cells[cell] =
        CellRule(news, v.spread.cells[cell], sides.new_checks[rels.front()].manifest->eval_episodes,
                 v.spread.sd_wins, v.spread.sd_team);
  }
  for (RunResult& res : v.runs) {
    if (res.outcome != Outcome::kStatAgrees) continue;
    const CellVerdict& cell = cells[Parent(res.id)];
    res.outcome = cell.agrees ? Outcome::kStatAgrees : Outcome::kStatDiffers;
    res.detail = cell.text + " (first difference: " + res.detail + ")";
  }
  for (const auto& r : v.runs) v.counts[static_cast<int>(r.outcome)]++;
  v.differed = v.counts[static_cast<int>(Outcome::kDiffers)] +
               v.counts[static_cast<int>(Outcome::kStatDiffers)];
  v.claims = ClaimsOf(options, sides, v.spread);
  v.headline = "verified " + std::to_string(v.runs.size()) + " run(s) of " + options.candidate +
               " against " + options.reference + ": " + std::to_string(v.counts[0]) +
               " bit-identical, " + std::to_string(v.counts[2]) + " agreed statistically, " +
               std::to_string(v.differed) + " differed; " + v.claims.line;
  return v;
}

}  // namespace

CellVerdict CellRule(const std::vector<EvalMeans>& news, const std::vector<EvalMeans>& refs,
                     int episodes, double sd_wins, double sd_team) {
  std::vector<double> nw, nt, rw, rt;
  for (const auto& e : news) nw.push_back(e.wins), nt.push_back(e.team);
  for (const auto& e : refs) rw.push_back(e.wins), rt.push_back(e.team);
  const Stats sn_w = Summarise(nw), sn_t = Summarise(nt), sr_w = Summarise(rw),
              sr_t = Summarise(rt);
  const double scale = std::sqrt(1.0 / std::max(1, sn_w.n) + 1.0 / std::max(1, sr_w.n));
  // Wins are counts: however alike the reference seeds, one run's wins spread at least
  // binomially, p bounded away from 0 and 1 by the rule of three over the cell's episodes.
  const double bound = 3.0 / std::max(1, sr_w.n * episodes);
  const double p = std::clamp(sr_w.mean / std::max(1, episodes), bound, 1.0 - bound);
  const double binomial = std::sqrt(episodes * p * (1 - p));
  const double tol_w = kSigmas * std::max({std::sqrt(sr_w.var), sd_wins, binomial}) * scale;
  const double tol_t = kSigmas * std::max(std::sqrt(sr_t.var), sd_team) * scale;
  const bool ok =
      std::fabs(sn_w.mean - sr_w.mean) <= tol_w && std::fabs(sn_t.mean - sr_t.mean) <= tol_t;
  return {ok, "wins " + Fmt(sn_w.mean) + " (n=" + std::to_string(sn_w.n) + ") vs " +
                  Fmt(sr_w.mean) + " (n=" + std::to_string(sr_w.n) + "), allowed +-" + Fmt(tol_w) +
                  "; team resources " + Fmt(sn_t.mean) + " vs " + Fmt(sr_t.mean) + ", allowed +-" +
                  Fmt(tol_t)};
}

int Verify(const Options& options) {
  std::error_code ec;
  for (const std::string* root : {&options.reference, &options.candidate}) {
    if (!fs::is_directory(*root, ec)) {
      std::fprintf(stderr, "forage: verify: %s is not a results directory\n", root->c_str());
      return 2;
    }
  }
  Sides sides;
  const std::vector<std::string> bad = ReadSides(options, sides);
  if (sides.new_runs.empty()) {
    std::fprintf(stderr, "forage: verify: no runs under %s\n", options.candidate.c_str());
    return 2;
  }
  if (!bad.empty()) {
    for (const auto& b : bad) std::fprintf(stderr, "forage: verify: %s\n", b.c_str());
    return 2;
  }
  const Verification v = Compare(options, sides);
  std::string prefix =
      options.report.empty() ? options.candidate + "/verification" : options.report;
  if (prefix.size() > 3 && prefix.substr(prefix.size() - 3) == ".md")
    prefix.resize(prefix.size() - 3);
  // The verdict is printed whatever becomes of the report (a read-only NEW).
  std::printf("%s\n", v.headline.c_str());
  for (const auto& r : v.runs) {
    if (r.outcome == Outcome::kDiffers || r.outcome == Outcome::kStatDiffers) {
      std::printf("  %s: %s: %s\n", r.id.c_str(), OutcomeName(r.outcome), r.detail.c_str());
    }
  }
  std::fflush(stdout);
  try {
    WriteFileAtomic(prefix + ".md", Markdown(v, options));
    WriteFileAtomic(prefix + ".csv", Csv(v));
  } catch (const OutputError& e) {
    std::fprintf(stderr, "forage: verify: the report: %s (--report names another place)\n",
                 e.what());
    return 2;
  }
  std::printf("report: %s.md, %s.csv\n", prefix.c_str(), prefix.c_str());
  return v.differed || v.claims.differ ? 1 : 0;
}

}  // namespace forage::verify
