// Seeded random streams and the samplers that draw from them.
//
// Every random draw of a run comes from a named Stream derived from (seed, name, index),
// so a run's numbers do not depend on thread count, on the order runs are scheduled, or
// on how many draws another stream made. The samplers are written here over the
// engine's raw 64-bit output because std::uniform_int_distribution and friends are not
// specified bit-for-bit and differ between standard libraries.
#pragma once

#include <cstdint>
#include <random>
#include <string_view>

namespace forage {

// SplitMix64 finaliser: a bijective mix used to derive independent seeds.
constexpr std::uint64_t Mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// FNV-1a over the bytes of a name; stable across platforms.
constexpr std::uint64_t HashName(std::string_view name) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

class Stream {
 public:
  // A stream for purpose `name` (and sub-index, e.g. an agent id) of the run `seed`.
  Stream(std::uint64_t seed, std::string_view name, std::uint64_t index = 0)
      : engine_(Mix64(Mix64(seed) ^ HashName(name)) ^ Mix64(index + 0x51ed270b27a4e3c9ULL)) {}

  // mt19937_64's output sequence is fixed by the C++ standard.
  std::uint64_t Next() { return engine_(); }

  // Uniform integer in [0, n), n > 0, by Lemire's multiply-and-reject: unbiased.
  std::uint64_t Below(std::uint64_t n) {
    std::uint64_t x = Next();
    unsigned __int128 m = static_cast<unsigned __int128>(x) * n;
    auto low = static_cast<std::uint64_t>(m);
    if (low < n) {
      const std::uint64_t threshold = (0 - n) % n;
      while (low < threshold) {
        x = Next();
        m = static_cast<unsigned __int128>(x) * n;
        low = static_cast<std::uint64_t>(m);
      }
    }
    return static_cast<std::uint64_t>(m >> 64);
  }

  // Uniform double in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

  bool Bernoulli(double p) { return Uniform() < p; }

  // Standard normal by the Box-Muller transform (one value per call; the partner value
  // is discarded so that the stream's state depends only on the number of calls).
  double Normal();

 private:
  std::mt19937_64 engine_;
};

}  // namespace forage
