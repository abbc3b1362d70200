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

#include "results/run_dir.h"
#include "results/schema.h"
#include "core/files.h"

namespace forage::verify {
namespace fs = std::filesystem;
using results::InspectRun;
using results::Manifest;
using results::RunCheck;
using results::CsvField;
using results::ReadText;
using results::RunState;

namespace {

constexpr double kSigmas = 3.0;

enum class Outcome { kIdentical, kDiffers, kStatAgrees, kStatDiffers };

const char* OutcomeName(Outcome o) {
  switch (o) {
    case Outcome::kIdentical: return "bit-identical";
    case Outcome::kDiffers: return "differs";
    case Outcome::kStatAgrees: return "agrees statistically";
    case Outcome::kStatDiffers: return "differs statistically";
  }
  return "?";
}

struct RunResult {
  std::string id;  // path relative to the roots
  Outcome outcome = Outcome::kIdentical;
  std::string detail;
};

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
      if (x != y) {
        return name + " line " + std::to_string(i + 1) + ": reference `" + x.substr(0, 160) +
               "`, new `" + y.substr(0, 160) + "`";
      }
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

// Per-run evaluation means: wins (successful evaluation episodes) and the team's
// resources per evaluation episode.
struct EvalMeans {
  double wins = 0, team = 0;
};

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

// The claims' verdicts of a root (ROOT/claims.csv from python3 -m forage_report claims): (id, lr) ->
// verdict, and whether it rests on measured time (depends_on = timing).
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
    const bool timing = depends < rows[r].size() ? rows[r][depends] == "timing"
                                                 : base == "e1" || base == "e2";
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

}  // namespace

int Verify(const Options& options) {
  std::error_code ec;
  for (const std::string* root : {&options.reference, &options.candidate}) {
    if (!fs::is_directory(*root, ec)) {
      std::fprintf(stderr, "forage: verify: %s is not a results directory\n", root->c_str());
      return 2;
    }
  }
  const std::vector<std::string> new_runs = results::FindRuns(options.candidate);
  if (new_runs.empty()) {
    std::fprintf(stderr, "forage: verify: no runs under %s\n", options.candidate.c_str());
    return 2;
  }
  const std::vector<std::string> ref_runs = results::FindRuns(options.reference);
  const std::set<std::string> ref_set(ref_runs.begin(), ref_runs.end());

  // Read both sides; a run the reference lacks, or a damaged reference, is bad input.
  std::map<std::string, RunCheck> ref_checks, new_checks;
  std::vector<std::string> bad;
  std::set<std::string> suites;
  for (const std::string& rel : new_runs) {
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
    suites.insert(r.manifest->suite);
    new_checks[rel] = std::move(n);
    ref_checks[rel] = std::move(r);
  }
  if (!bad.empty()) {
    for (const auto& b : bad) std::fprintf(stderr, "forage: verify: %s\n", b.c_str());
    return 2;
  }

  // The reference cells of the same suites: seed-to-seed spread, pooled.
  std::map<std::string, std::vector<EvalMeans>> ref_cells;  // cell path -> per seed
  int ref_runs_of_suites = 0;
  for (const std::string& rel : ref_runs) {
    RunCheck r = InspectRun(options.reference + "/" + rel);
    if (r.state != RunState::kComplete || !suites.count(r.manifest->suite)) continue;
    ++ref_runs_of_suites;
    ref_cells[Parent(rel)].push_back(ReadEvalMeans(options.reference + "/" + rel, *r.manifest));
  }
  double pooled_wins = 0, pooled_team = 0;
  int pooled_df = 0;
  for (const auto& [cell, seeds] : ref_cells) {
    if (seeds.size() < 2) continue;
    std::vector<double> w, t;
    for (const auto& e : seeds) w.push_back(e.wins), t.push_back(e.team);
    const int df = static_cast<int>(seeds.size()) - 1;
    pooled_wins += Summarise(w).var * df;
    pooled_team += Summarise(t).var * df;
    pooled_df += df;
  }
  const double sd_wins = pooled_df ? std::sqrt(pooled_wins / pooled_df) : 0;
  const double sd_team = pooled_df ? std::sqrt(pooled_team / pooled_df) : 0;

  // Run by run.
  std::vector<RunResult> results_list;
  std::map<std::string, std::vector<std::string>> statistical;  // cell -> runs
  std::map<std::string, int> ref_facts, new_facts;
  for (const std::string& rel : new_runs) {
    const RunCheck& n = new_checks[rel];
    const RunCheck& r = ref_checks[rel];
    ref_facts[DescribeFacts(*r.manifest)]++;
    RunResult res{rel, Outcome::kIdentical, ""};
    if (n.state != RunState::kComplete) {
      res.outcome = Outcome::kDiffers;
      res.detail = n.state == RunState::kMissing ? "incomplete" : "damaged: " + n.problem;
      const std::string diff =
          FirstDifference(options.reference + "/" + rel, options.candidate + "/" + rel);
      if (!diff.empty()) res.detail += "; first difference: " + diff;
      results_list.push_back(res);
      continue;
    }
    new_facts[DescribeFacts(*n.manifest)]++;
    if (n.manifest->config_sha256 != r.manifest->config_sha256) {
      res.outcome = Outcome::kDiffers;
      res.detail = "another config (config_sha256 " + n.manifest->config_sha256.substr(0, 12) +
                   " against the reference's " + r.manifest->config_sha256.substr(0, 12) + ")";
      results_list.push_back(res);
      continue;
    }
    const std::string diff =
        FirstDifference(options.reference + "/" + rel, options.candidate + "/" + rel);
    if (diff.empty()) {
      results_list.push_back(res);
      continue;
    }
    if (results::FactsSignature(*n.manifest) == results::FactsSignature(*r.manifest)) {
      res.outcome = Outcome::kDiffers;
      res.detail = "same bit-deciding facts, different results: " + diff;
      results_list.push_back(res);
      continue;
    }
    res.outcome = Outcome::kStatAgrees;  // decided per cell below
    res.detail = diff;
    statistical[Parent(rel)].push_back(rel);
    results_list.push_back(res);
  }

  // The statistical rule, cell by cell.
  std::map<std::string, std::pair<bool, std::string>> cell_verdicts;
  for (const auto& [cell, rels] : statistical) {
    std::vector<double> nw, nt, rw, rt;
    for (const auto& rel : rels) {
      const EvalMeans e = ReadEvalMeans(options.candidate + "/" + rel, *new_checks[rel].manifest);
      nw.push_back(e.wins), nt.push_back(e.team);
    }
    for (const auto& e : ref_cells[cell]) rw.push_back(e.wins), rt.push_back(e.team);
    const Stats sn_w = Summarise(nw), sn_t = Summarise(nt), sr_w = Summarise(rw), sr_t = Summarise(rt);
    const double scale = std::sqrt(1.0 / sn_w.n + 1.0 / std::max(1, sr_w.n));
    // Wins are counts: however alike the reference seeds, one run's wins spread at least
    // binomially, p bounded away from 0 and 1 by the rule of three over the cell's episodes.
    const int episodes = new_checks[rels.front()].manifest->eval_episodes;
    const double bound = 3.0 / std::max(1, sr_w.n * episodes);
    const double p = std::clamp(sr_w.mean / std::max(1, episodes), bound, 1.0 - bound);
    const double binomial = std::sqrt(episodes * p * (1 - p));
    const double tol_w = kSigmas * std::max({std::sqrt(sr_w.var), sd_wins, binomial}) * scale;
    const double tol_t = kSigmas * std::max(std::sqrt(sr_t.var), sd_team) * scale;
    const bool ok = std::fabs(sn_w.mean - sr_w.mean) <= tol_w && std::fabs(sn_t.mean - sr_t.mean) <= tol_t;
    cell_verdicts[cell] = {
        ok, "wins " + Fmt(sn_w.mean) + " (n=" + std::to_string(sn_w.n) + ") vs " + Fmt(sr_w.mean) +
                " (n=" + std::to_string(sr_w.n) + "), allowed +-" + Fmt(tol_w) + "; team resources " +
                Fmt(sn_t.mean) + " vs " + Fmt(sr_t.mean) + ", allowed +-" + Fmt(tol_t)};
  }
  for (RunResult& res : results_list) {
    if (res.outcome != Outcome::kStatAgrees) continue;
    const auto& [ok, text] = cell_verdicts[Parent(res.id)];
    res.outcome = ok ? Outcome::kStatAgrees : Outcome::kStatDiffers;
    res.detail = text + " (first difference: " + res.detail + ")";
  }

  int counts[4] = {0, 0, 0, 0};
  for (const auto& r : results_list) counts[static_cast<int>(r.outcome)]++;
  const int differed = counts[static_cast<int>(Outcome::kDiffers)] +
                       counts[static_cast<int>(Outcome::kStatDiffers)];

  // The claims, when NEW holds every run of its suites that the reference holds.
  std::string claims_line, claims_table;
  int claims_differ = 0;
  const auto ref_claims = ReadClaims(options.reference);
  const auto new_claims = ReadClaims(options.candidate);
  if (ref_claims.empty()) {
    claims_line = "claims not compared: the reference has no claims.csv";
  } else if (static_cast<int>(new_runs.size()) < ref_runs_of_suites) {
    claims_line = "claims not compared: the new results hold " + std::to_string(new_runs.size()) +
                  " of the reference's " + std::to_string(ref_runs_of_suites) +
                  " runs of these suites";
  } else if (new_claims.empty()) {
    claims_line = "claims not compared: no claims.csv in the new results";
  } else {
    int same = 0, counted = 0, timing_changed = 0;
    claims_table = "| claim | published verdict | new verdict |\n|---|---|---|\n";
    for (const auto& [id, claim] : ref_claims) {
      const auto it = new_claims.find(id);
      const std::string now = it == new_claims.end() ? "(missing)" : it->second.verdict;
      const bool equal = now == claim.verdict;
      if (now == "(missing)" || now == "no data") {  // not evaluated from these results
        claims_table += "| " + id + " | " + claim.verdict + " | " + now + " (not counted) |\n";
        continue;
      }
      if (claim.timing) {
        timing_changed += !equal;
      } else {
        ++counted;
        same += equal;
      }
      claims_table += "| " + id + " | " + claim.verdict + " | " + now +
                      (equal ? "" : claim.timing ? " (timing: not counted)" : " **differs**") + " |\n";
    }
    claims_differ = counted - same;
    claims_line = (claims_differ == 0 ? "every claim's verdict reproduced (" + std::to_string(same) +
                                            " of " + std::to_string(counted) + ")"
                                      : std::to_string(claims_differ) + " of " +
                                            std::to_string(counted) + " claim verdicts differ") +
                  (timing_changed ? ", " + std::to_string(timing_changed) +
                                        " verdict(s) resting on measured time changed (not counted)"
                                  : "");
  }

  const std::string headline =
      "verified " + std::to_string(results_list.size()) + " run(s) of " + options.candidate +
      " against " + options.reference + ": " + std::to_string(counts[0]) + " bit-identical, " +
      std::to_string(counts[2]) + " agreed statistically, " + std::to_string(differed) +
      " differed; " + claims_line;

  std::string md = "# Verification\n\n**" + headline + ".**\n\n";
  md += "## Machine facts\n\nReference (" + options.reference + "):\n\n" + FactsTable(ref_facts) +
        "\nNew (" + options.candidate + "):\n\n" + FactsTable(new_facts) + "\n";
  md += "## Rule\n\nA run with the same config and the same bit-deciding facts (" ;
  for (size_t i = 0; i < results::BitDecidingKeys().size(); ++i) {
    md += (i ? ", " : "") + results::BitDecidingKeys()[i];
  }
  md += ") must be byte-identical to the reference, timing apart. Otherwise, per cell: the mean "
        "over the new seeds of the evaluation wins and of the team's resources per evaluation "
        "episode may differ from the reference cell's mean by at most " + Fmt(kSigmas, 0) +
        " s sqrt(1/n_new + 1/n_ref), s = max(the cell's seed-to-seed SD, the SD pooled over the "
        "reference cells of these suites; for wins also the binomial SD sqrt(E p (1 - p)) of E "
        "evaluation episodes, p the cell's win rate kept within [3/N, 1 - 3/N] for its N "
        "reference episodes, the rule of three). Measured pooled SD over " + std::to_string(ref_cells.size()) +
        " reference cells (" + std::to_string(pooled_df) + " degrees of freedom): wins " +
        Fmt(sd_wins) + ", team resources " + Fmt(sd_team) + ".\n\n";
  if (!claims_table.empty()) md += "## Claims\n\n" + claims_table + "\n";
  md += "## Runs\n\n| run | result | detail |\n|---|---|---|\n";
  std::string csv = "run,result,detail\n";
  for (const auto& r : results_list) {
    md += "| " + r.id + " | " + OutcomeName(r.outcome) + " | " + r.detail + " |\n";
    csv += CsvField(r.id) + "," + OutcomeName(r.outcome) + "," + CsvField(r.detail) + "\n";
  }
  std::string prefix = options.report.empty() ? options.candidate + "/verification" : options.report;
  if (prefix.size() > 3 && prefix.substr(prefix.size() - 3) == ".md") prefix.resize(prefix.size() - 3);
  try {
    WriteFileAtomic(prefix + ".md", md);
    WriteFileAtomic(prefix + ".csv", csv);
  } catch (const OutputError& e) {
    std::fprintf(stderr, "forage: verify: %s\n", e.what());
    return 2;
  }
  std::printf("%s\n", headline.c_str());
  for (const auto& r : results_list) {
    if (r.outcome == Outcome::kDiffers || r.outcome == Outcome::kStatDiffers) {
      std::printf("  %s: %s: %s\n", r.id.c_str(), OutcomeName(r.outcome), r.detail.c_str());
    }
  }
  std::printf("report: %s.md, %s.csv\n", prefix.c_str(), prefix.c_str());
  return differed || claims_differ ? 1 : 0;
}

}  // namespace forage::verify
