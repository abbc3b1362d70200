// The statistical rule of forage verify for one cell (verify/verify.h CellRule): new
// seeds agree with the reference when both means lie within 3 s sqrt(1/n + 1/m).
#include <catch2/catch.hpp>

#include "verify/verify.h"

using forage::verify::CellRule;
using forage::verify::EvalMeans;

namespace {
std::vector<EvalMeans> Cell(std::initializer_list<double> wins, double team) {
  std::vector<EvalMeans> out;
  for (double w : wins) out.push_back({w, team});
  return out;
}
}  // namespace

TEST_CASE("CellRule: a mean within the tolerance agrees, one beyond it does not", "[verify]") {
  const auto ref = Cell({20, 22, 24, 26, 28}, 100);  // SD of wins 3.16
  // s = max(3.16, pooled 0, binomial sqrt(50 p (1 - p)) = 3.53 at p = 0.48) = 3.53;
  // tolerance 3 s sqrt(1/5 + 1/5) = 6.70 wins.
  const auto near = CellRule(Cell({28, 30, 30, 31, 31}, 100), ref, 50, 0.0, 0.0);
  CHECK(near.agrees);  // 30 against 24: 6.0 inside 6.70
  const auto far = CellRule(Cell({31, 31, 31, 31, 31}, 100), ref, 50, 0.0, 0.0);
  CHECK_FALSE(far.agrees);  // 7.0 beyond
  CHECK_THAT(far.text, Catch::Contains("wins 31.00 (n=5) vs 24.00 (n=5), allowed +-6.70"));
}

TEST_CASE("CellRule: the pooled SD widens a cell whose seeds all agree", "[verify]") {
  const auto ref = Cell({0, 0, 0}, 50);  // no spread, and no wins: p = 3/N by the rule of three
  const auto one = Cell({5}, 50);
  // binomial sqrt(10 x 0.1 x 0.9) = 0.95: 3 x 0.95 x sqrt(1 + 1/3) = 3.29 < 5
  CHECK_FALSE(CellRule(one, ref, 10, 0.0, 0.0).agrees);
  CHECK(CellRule(one, ref, 10, 2.0, 0.0).agrees);  // 3 x 2 x sqrt(1 + 1/3) = 6.93
}

TEST_CASE("CellRule: the team's resources are held to the rule too", "[verify]") {
  const auto ref = Cell({10, 10, 10}, 100);
  auto moved = Cell({10, 10, 10}, 100);
  for (auto& e : moved) e.team += 50;
  CHECK_FALSE(CellRule(moved, ref, 50, 0.0, 1.0).agrees);
  CHECK(CellRule(moved, ref, 50, 0.0, 30.0).agrees);
}
