#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "config/config.h"

namespace forage {
namespace {

template <typename T>
struct KindOf;
template <>
struct KindOf<int> {
  static constexpr ParamKind kind = ParamKind::kInt;
};
template <>
struct KindOf<double> {
  static constexpr ParamKind kind = ParamKind::kFloat;
};
template <>
struct KindOf<bool> {
  static constexpr ParamKind kind = ParamKind::kBool;
};
template <>
struct KindOf<std::string> {
  static constexpr ParamKind kind = ParamKind::kString;
};
template <>
struct KindOf<IntList> {
  static constexpr ParamKind kind = ParamKind::kIntList;
};

ParamValue ToValue(int v) { return static_cast<std::int64_t>(v); }
ParamValue ToValue(double v) { return v; }
[[maybe_unused]] ParamValue ToValue(bool v) { return v; }
ParamValue ToValue(const std::string& v) { return v; }
ParamValue ToValue(const IntList& v) { return v; }

// The loader has checked kind and range before a set; these only convert.
void FromValue(const ParamValue& v, int& field) {
  field = static_cast<int>(std::get<std::int64_t>(v));
}
void FromValue(const ParamValue& v, double& field) {
  field = std::holds_alternative<double>(v) ? std::get<double>(v)
                                            : static_cast<double>(std::get<std::int64_t>(v));
}
[[maybe_unused]] void FromValue(const ParamValue& v, bool& field) { field = std::get<bool>(v); }
void FromValue(const ParamValue& v, std::string& field) { field = std::get<std::string>(v); }
void FromValue(const ParamValue& v, IntList& field) { field = std::get<IntList>(v); }

#define FORAGE_REGISTER(type, name, default_value, check, unit, doc)         \
  specs.push_back(                                                           \
      ParamSpec{table, #name, KindOf<type>::kind, check, unit, doc,          \
                [group](const Config& c) { return ToValue(group(c).name); }, \
                [group](Config& c, const ParamValue& v) { FromValue(v, group(c).name); }});

std::vector<ParamSpec> BuildRegistry() {
  std::vector<ParamSpec> specs;
  // One block per table: `table` and `group` (the settings struct) are what
  // FORAGE_REGISTER's rows refer to.
#define FORAGE_TABLE(name, member, PARAMS)                  \
  {                                                         \
    constexpr std::string_view table = name;                \
    auto group = [](auto& c) -> auto& { return c.member; }; \
    PARAMS(FORAGE_REGISTER)                                 \
  }
  FORAGE_TABLE("env", world.env, FORAGE_ENV_PARAMS)
  FORAGE_TABLE("reward", world.reward, FORAGE_REWARD_PARAMS)
  FORAGE_TABLE("run", run, FORAGE_RUN_PARAMS)
  FORAGE_TABLE("network", network, FORAGE_NETWORK_PARAMS)
  FORAGE_TABLE("dqn", dqn, FORAGE_DQN_PARAMS)
  FORAGE_TABLE("epsilon", epsilon, FORAGE_EPSILON_PARAMS)
  FORAGE_TABLE("mutation", mutation, FORAGE_MUTATION_PARAMS)
  FORAGE_TABLE("channel", channel, FORAGE_CHANNEL_PARAMS)
#undef FORAGE_TABLE
  return specs;
}

std::string FormatDouble(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  std::string s(buf, end);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string Quote(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string FormatCheck(const ParamSpec& spec) {
  const ParamCheck& c = spec.check;
  if (spec.kind == ParamKind::kBool) return "true or false";
  if (!c.choices.empty()) return std::string(c.choices);
  if (spec.kind == ParamKind::kString) return "any string";
  const bool integral = spec.kind == ParamKind::kInt || spec.kind == ParamKind::kIntList;
  auto bound = [&](double v) {
    return integral ? std::to_string(static_cast<long long>(v)) : FormatDouble(v);
  };
  std::string out;
  if (std::isfinite(c.min) && std::isfinite(c.max)) {
    out = bound(c.min) + " to " + bound(c.max);
  } else if (std::isfinite(c.min)) {
    out = ">= " + bound(c.min);
  }
  if (c.non_empty) out = "non-empty list, each " + out;
  return out;
}

}  // namespace

const std::vector<ParamSpec>& AllParams() {
  static const std::vector<ParamSpec> specs = BuildRegistry();
  return specs;
}

const std::vector<std::string_view>& AllTables() {
  static const std::vector<std::string_view> tables = [] {
    std::vector<std::string_view> t;
    for (const ParamSpec& p : AllParams()) {
      if (t.empty() || t.back() != p.table) t.push_back(p.table);
    }
    return t;
  }();
  return tables;
}

const ParamSpec* FindParam(std::string_view table, std::string_view key) {
  for (const ParamSpec& p : AllParams()) {
    if (p.table == table && p.key == key) return &p;
  }
  return nullptr;
}

std::string_view KindName(ParamKind kind) {
  switch (kind) {
    case ParamKind::kInt:
      return "integer";
    case ParamKind::kFloat:
      return "number";
    case ParamKind::kBool:
      return "boolean";
    case ParamKind::kString:
      return "string";
    case ParamKind::kIntList:
      return "list of integers";
  }
  return "?";
}

std::string FormatValue(const ParamValue& value) {
  struct Visitor {
    std::string operator()(std::int64_t v) const { return std::to_string(v); }
    std::string operator()(double v) const { return FormatDouble(v); }
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(const std::string& v) const { return Quote(v); }
    std::string operator()(const IntList& v) const {
      std::string out = "[";
      for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + std::to_string(v[i]);
      return out + "]";
    }
  };
  return std::visit(Visitor{}, value);
}

std::string CheckValue(const ParamSpec& spec, const ParamValue& value) {
  const ParamCheck& c = spec.check;
  auto out_of_range = [&](double v) { return v < c.min || v > c.max || std::isnan(v); };
  if (const auto* s = std::get_if<std::string>(&value)) {
    if (c.choices.empty()) return "";
    std::string_view rest = c.choices;
    while (!rest.empty()) {
      const size_t bar = rest.find('|');
      if (rest.substr(0, bar) == *s) return "";
      if (bar == std::string_view::npos) break;
      rest.remove_prefix(bar + 1);
    }
    return "must be one of " + std::string(c.choices);
  }
  if (const auto* list = std::get_if<IntList>(&value)) {
    if (c.non_empty && list->empty()) return "must not be empty";
    for (std::int64_t v : *list) {
      if (out_of_range(static_cast<double>(v))) {
        return "element " + std::to_string(v) + " is out of range: " + FormatCheck(spec);
      }
    }
    return "";
  }
  double v = 0;
  if (const auto* i = std::get_if<std::int64_t>(&value)) v = static_cast<double>(*i);
  if (const auto* d = std::get_if<double>(&value)) v = *d;
  if (std::holds_alternative<bool>(value)) return "";
  if (out_of_range(v)) return "is out of range: must be " + FormatCheck(spec);
  return "";
}

bool Recorded(const ParamSpec& spec, const Config& config) {
  if (spec.check.Has(kNotRecorded)) return false;
  if (!spec.check.Has(kRecordedWhenSet)) return true;
  static const Config defaults;
  return spec.get(config) != spec.get(defaults);
}

std::string ResolvedToml(const Config& config, std::int64_t seed, bool results_only) {
  std::ostringstream os;
  std::string_view table;
  for (const ParamSpec& p : AllParams()) {
    if ((results_only && p.check.Has(kOutputOnly)) || !Recorded(p, config)) continue;
    if (p.table != table) {
      os << (table.empty() ? "" : "\n") << "[" << p.table << "]\n";
      table = p.table;
    }
    if (seed >= 0 && p.table == "run" && p.key == "seeds") {
      os << "seeds = [" << seed << "]\n";
      continue;
    }
    os << p.key << " = " << FormatValue(p.get(config)) << "\n";
  }
  return os.str();
}

std::string ParamsMarkdown() {
  // A '|' inside a cell (choices such as sharing|marl) would end it: escape it.
  auto cell = [](const std::string& text) {
    std::string out;
    for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
    return out;
  };
  std::ostringstream os;
  os << "# Suite parameters\n\nGenerated by `forage params` (`make params-doc`); a test fails when "
        "this file differs from it.\n\n";
  os << "| key | default | unit | valid | meaning |\n|---|---|---|---|---|\n";
  const Config defaults;
  for (const ParamSpec& p : AllParams()) {
    std::string def = FormatValue(p.get(defaults));
    if (p.table == "env" && p.key == "spawn_sigma") def += " (size/10)";
    os << "| `" << p.path() << "` | `" << cell(def) << "` | " << cell(std::string(p.unit)) << " | "
       << cell(FormatCheck(p)) << " | " << cell(std::string(p.doc)) << " |\n";
  }
  return os.str();
}

}  // namespace forage
