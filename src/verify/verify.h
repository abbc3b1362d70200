// `forage verify REFERENCE NEW`: every run in NEW against the run at the same path in
// REFERENCE (a published record), then the claims' verdicts. A run is
//   bit-identical        every result file equal to the reference's, timing apart;
//   differs              not equal although every bit-deciding fact is the same (the
//                        first differing file and line is named), or damaged;
//   agrees statistically facts differ (another numerics mode, CPU, library), and its
//                        cell's evaluation means lie within the rule below;
//   differs statistically facts differ and the cell's means lie outside it.
// Rule: for the evaluation wins and the team's resources per evaluation episode, the mean
// over NEW's seeds of a cell may differ from the reference cell's mean by at most
// 3 s sqrt(1/n_new + 1/n_ref), s = max(the cell's seed-to-seed SD, the SD pooled over
// every reference cell of the same suites, and for wins the binomial SD of one run's
// episodes). The report states s as measured.
#pragma once

#include <string>
#include <vector>

namespace forage::verify {

struct Options {
  std::string reference;  // a results root (the published record)
  std::string candidate;  // a results root with some or all of the same runs
  std::string report;     // prefix of the report (.md and .csv); default CANDIDATE/verification
};

// Per-run evaluation means: wins (successful evaluation episodes) and the team's
// resources per evaluation episode.
struct EvalMeans {
  double wins = 0, team = 0;
};

struct CellVerdict {
  bool agrees = false;
  std::string text;  // the means, their counts and the allowed differences
};

// The statistical rule for one cell (above): NEWS against REFS, E = EPISODES evaluation
// episodes a run, SD_WINS and SD_TEAM the spread pooled over the reference's cells.
CellVerdict CellRule(const std::vector<EvalMeans>& news, const std::vector<EvalMeans>& refs,
                     int episodes, double sd_wins, double sd_team);

// Writes the report and prints its headline. Returns 0 when everything agrees, 1 when a
// run or a claim differs, 2 on bad input (a missing root, a run the reference lacks, a
// damaged reference run); the message names the path.
int Verify(const Options& options);

}  // namespace forage::verify
