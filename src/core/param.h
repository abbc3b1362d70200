// The one declaration of a parameter: its default, its unit, its valid values and a doc
// line. Settings structs in each layer are generated from lists of FORAGE_PARAM rows; the
// suite loader, `forage params` and the manifest all read the same rows through
// ParamCheck and the registry in config/config.h.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace forage {

using IntList = std::vector<std::int64_t>;

// How a key enters a run's record, beyond its value (a row's check column names them).
enum ParamFlag : unsigned {
  // Changes what is written but no result: outside the text config_sha256 is made from.
  kOutputOnly = 1u << 0,
  // Recorded (config.toml, the manifest's config, config_sha256) only when it is not its
  // default: a key added after runs were published keeps their files and sha.
  kRecordedWhenSet = 1u << 1,
  // Never in the recorded config: a path relative to its suite file (run.plan), which
  // config.toml, itself a suite read from the run directory, could not resolve.
  kNotRecorded = 1u << 2,
};

// What values a parameter accepts, beyond its type, and its flags.
struct ParamCheck {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  std::string_view choices;  // "a|b|c" for strings; empty means any
  bool non_empty = false;    // lists
  unsigned flags = 0;        // ParamFlag bits

  constexpr ParamCheck With(unsigned f) const {
    ParamCheck c = *this;
    c.flags |= f;
    return c;
  }
  constexpr bool Has(ParamFlag f) const { return (flags & f) != 0; }
};

constexpr ParamCheck Range(double lo, double hi) { return ParamCheck{lo, hi, {}, false, 0}; }
constexpr ParamCheck AtLeast(double lo) {
  return ParamCheck{lo, std::numeric_limits<double>::infinity(), {}, false, 0};
}
constexpr ParamCheck OneOf(std::string_view choices) {
  return ParamCheck{-std::numeric_limits<double>::infinity(),
                    std::numeric_limits<double>::infinity(), choices, false, 0};
}
constexpr ParamCheck NonEmptyList(double lo) {
  return ParamCheck{lo, std::numeric_limits<double>::infinity(), {}, true, 0};
}

// Declares a struct field with its default from a parameter row.
#define FORAGE_DECLARE_FIELD(type, name, default_value, check, unit, doc) type name = default_value;

}  // namespace forage
