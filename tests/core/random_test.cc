// Seeded streams: determinism, independence, and the samplers' ranges and moments.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/random.h"

using forage::Stream;

namespace {

std::vector<std::uint64_t> Draws(Stream s, int n) {
  std::vector<std::uint64_t> out;
  for (int i = 0; i < n; ++i) out.push_back(s.Next());
  return out;
}

}  // namespace

TEST_CASE("HashName is FNV-1a 64", "[random]") {
  // Published FNV-1a 64-bit test vectors.
  CHECK(forage::HashName("") == 0xcbf29ce484222325ULL);
  CHECK(forage::HashName("a") == 0xaf63dc4c8601ec8cULL);
  CHECK(forage::HashName("foobar") == 0x85944171f73967e8ULL);
}

TEST_CASE("Mix64 separates nearby inputs", "[random]") {
  // A bijection: distinct inputs give distinct outputs (checked on a run of neighbours).
  std::vector<std::uint64_t> out;
  for (std::uint64_t i = 0; i < 1000; ++i) out.push_back(forage::Mix64(i));
  std::sort(out.begin(), out.end());
  CHECK(std::adjacent_find(out.begin(), out.end()) == out.end());
}

TEST_CASE("A stream is determined by seed, name and index", "[random]") {
  const auto a = Draws(Stream(42, "spawn", 3), 200);
  CHECK(a == Draws(Stream(42, "spawn", 3), 200));
  // The index defaults to 0.
  CHECK(Draws(Stream(42, "spawn"), 50) == Draws(Stream(42, "spawn", 0), 50));

  SECTION("a different seed gives a different sequence") {
    CHECK(a != Draws(Stream(43, "spawn", 3), 200));
  }
  SECTION("a different name gives a different sequence") {
    CHECK(a != Draws(Stream(42, "spawm", 3), 200));
    CHECK(a != Draws(Stream(42, "spawn/", 3), 200));
  }
  SECTION("a different index gives a different sequence") {
    CHECK(a != Draws(Stream(42, "spawn", 4), 200));
    CHECK(a != Draws(Stream(42, "spawn", 0), 200));
  }
  SECTION("streams with different names do not share any early value") {
    const auto b = Draws(Stream(42, "resources", 3), 200);
    for (std::uint64_t x : a) CHECK(std::find(b.begin(), b.end(), x) == b.end());
  }
}

TEST_CASE("Drawing from one stream does not move another", "[random]") {
  Stream a(7, "x"), b(7, "y");
  Stream b_copy(7, "y");
  for (int i = 0; i < 100; ++i) a.Next();
  CHECK(b.Next() == b_copy.Next());
}

TEST_CASE("Below(n) stays in [0, n)", "[random]") {
  Stream s(1, "below");
  for (std::uint64_t n : {1ULL, 2ULL, 3ULL, 5ULL, 7ULL, 10ULL, 1000ULL, (1ULL << 63) + 12345ULL,
                          ~0ULL}) {
    int outside = 0;
    for (int i = 0; i < 2000; ++i) outside += s.Below(n) >= n;
    INFO("n = " << n);
    CHECK(outside == 0);
  }
  for (int i = 0; i < 100; ++i) CHECK(s.Below(1) == 0);
}

TEST_CASE("Below(n) is roughly uniform", "[random]") {
  Stream s(2, "below/uniform");
  for (std::uint64_t n : {2ULL, 3ULL, 7ULL, 10ULL}) {
    constexpr int kDraws = 100000;
    std::vector<int> counts(n, 0);
    for (int i = 0; i < kDraws; ++i) ++counts[s.Below(n)];
    const double expected = static_cast<double>(kDraws) / n;
    double chi2 = 0;
    for (int c : counts) chi2 += (c - expected) * (c - expected) / expected;
    INFO("n = " << n << ", chi-square = " << chi2);
    // n - 1 degrees of freedom: mean n - 1, sd sqrt(2(n - 1)); 40 is far in the tail.
    CHECK(chi2 < 40.0);
  }
}

TEST_CASE("Below(n) is uniform for n near 2^64 (where rejection matters)", "[random]") {
  // n = 3 * 2^62: a naive x % n would put half the mass in the first third.
  const std::uint64_t n = 3ULL << 62;
  const std::uint64_t third = 1ULL << 62;
  Stream s(3, "below/large");
  std::array<int, 3> counts{};
  constexpr int kDraws = 30000;
  int outside = 0;
  for (int i = 0; i < kDraws; ++i) {
    const std::uint64_t v = s.Below(n);
    if (v >= n) {
      ++outside;
      continue;
    }
    ++counts[v / third];
  }
  CHECK(outside == 0);
  for (int c : counts) CHECK(std::abs(c - kDraws / 3) < 600);  // sd about 82
}

TEST_CASE("Uniform lies in [0, 1) with mean 1/2 and variance 1/12", "[random]") {
  Stream s(4, "uniform");
  constexpr int kDraws = 100000;
  double sum = 0, sum2 = 0;
  int low_half = 0, outside = 0;
  for (int i = 0; i < kDraws; ++i) {
    const double u = s.Uniform();
    outside += !(u >= 0.0 && u < 1.0);
    sum += u;
    sum2 += u * u;
    low_half += u < 0.5;
  }
  CHECK(outside == 0);
  const double mean = sum / kDraws;
  const double var = sum2 / kDraws - mean * mean;
  CHECK(mean == Approx(0.5).margin(0.01));
  CHECK(var == Approx(1.0 / 12).margin(0.005));
  CHECK(std::abs(low_half - kDraws / 2) < 1500);
}

TEST_CASE("Bernoulli(p) has frequency p", "[random]") {
  Stream s(5, "bernoulli");
  constexpr int kDraws = 100000;
  for (double p : {0.0, 0.1, 0.5, 1.0}) {
    int hits = 0;
    for (int i = 0; i < kDraws; ++i) hits += s.Bernoulli(p);
    INFO("p = " << p);
    CHECK(static_cast<double>(hits) / kDraws == Approx(p).margin(0.01));
  }
}

TEST_CASE("Normal has mean 0 and variance 1", "[random]") {
  Stream s(6, "normal");
  constexpr int kDraws = 100000;
  double sum = 0, sum2 = 0, sum3 = 0;
  int beyond_196 = 0, not_finite = 0;
  for (int i = 0; i < kDraws; ++i) {
    const double z = s.Normal();
    not_finite += !std::isfinite(z);
    sum += z;
    sum2 += z * z;
    sum3 += z * z * z;
    beyond_196 += std::abs(z) > 1.959964;
  }
  CHECK(not_finite == 0);
  const double mean = sum / kDraws;
  const double var = sum2 / kDraws - mean * mean;
  CHECK(mean == Approx(0.0).margin(0.02));       // sd of the mean: 0.003
  CHECK(var == Approx(1.0).margin(0.03));        // sd of the variance: 0.0045
  CHECK(sum3 / kDraws == Approx(0.0).margin(0.05));  // symmetric
  // Two-sided 5% tail.
  CHECK(static_cast<double>(beyond_196) / kDraws == Approx(0.05).margin(0.005));
}

TEST_CASE("Normal uses exactly two uniforms per call", "[random]") {
  // The header promises the stream's state depends only on the number of calls.
  Stream a(8, "normal/state"), b(8, "normal/state");
  for (int i = 0; i < 37; ++i) a.Normal();
  for (int i = 0; i < 74; ++i) b.Uniform();
  CHECK(a.Next() == b.Next());
}
