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

// What values a parameter accepts, beyond its type.
struct ParamCheck {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  std::string_view choices;  // "a|b|c" for strings; empty means any
  bool non_empty = false;    // lists
};

constexpr ParamCheck Range(double lo, double hi) { return ParamCheck{lo, hi, {}, false}; }
constexpr ParamCheck AtLeast(double lo) {
  return ParamCheck{lo, std::numeric_limits<double>::infinity(), {}, false};
}
constexpr ParamCheck OneOf(std::string_view choices) {
  return ParamCheck{-std::numeric_limits<double>::infinity(),
                    std::numeric_limits<double>::infinity(), choices, false};
}
constexpr ParamCheck NonEmptyList(double lo) {
  return ParamCheck{lo, std::numeric_limits<double>::infinity(), {}, true};
}

// Declares a struct field with its default from a parameter row.
#define FORAGE_DECLARE_FIELD(type, name, default_value, check, unit, doc) \
  type name = default_value;

}  // namespace forage
