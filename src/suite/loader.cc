#include "suite/loader.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/sha256.h"
#include "suite/loader_impl.h"
#include "suite/names.h"

namespace forage {

SuiteError::SuiteError(std::string file, int line, int column, std::string key, std::string message)
    : std::runtime_error(
          file +
          (line > 0 ? ":" + std::to_string(line) + ":" + std::to_string(column) : std::string()) +
          ": " + (key.empty() ? "" : key + ": ") + message),
      file_(std::move(file)),
      line_(line),
      column_(column),
      key_(std::move(key)),
      message_(std::move(message)) {}

namespace suite {

// A place in the file as file:line:col, as the start of every message gives it.
std::string Loader::At(const toml::source_region& where) const {
  return path_ + ":" + std::to_string(where.begin.line) + ":" + std::to_string(where.begin.column);
}

Suite Loader::Load(std::string_view text) {
  text_ = text;
  toml::table root;
  try {
    root = toml::parse(text, path_);
  } catch (const toml::parse_error& e) {
    const std::string what(e.description());
    // toml++ names a quoted key of a duplicate garbled ('"dqdqn.batch_size"'): say it plainly.
    if (what.find("redefine existing") != std::string::npos) {
      Fail(e.source(), "",
           "TOML syntax error: a key or table defined twice (TOML allows each once per table)");
    }
    Fail(e.source(), "", "TOML syntax error: " + what);
  }
  Suite suite;
  const toml::array* sweep = nullptr;
  suite.path = path_;
  suite.name = std::filesystem::path(path_).stem().string();
  bool named = false;  // by [suite] name (checked where it is written)
  Config config;
  for (auto&& [key, node] : root) {
    const std::string name(key.str());
    if (name == "suite") {
      ReadSuiteTable(key, node, suite);
      named = named || (node.is_table() && node.as_table()->contains("name"));
      continue;
    }
    if (name == "sweep") {
      if (!node.is_array_of_tables()) {
        Fail(key.source(), "sweep",
             "write each sweep axis as its own [[sweep]] table (an array of tables)");
      }
      sweep = node.as_array();
      continue;
    }
    const auto& tables = AllTables();
    if (std::find(tables.begin(), tables.end(), name) == tables.end()) UnknownTable(key, node);
    if (!node.is_table()) Fail(key.source(), name, "[" + name + "] must be a table");
    ReadParamTable(name, *node.as_table(), config);
  }
  if (!named) {
    const std::string too_long = TooLong(suite.name.size());
    if (!too_long.empty()) {
      throw SuiteError(path_, 0, 0, "",
                       "suite name '" + Shown(suite.name) + "' (the file's name) " + too_long +
                           "; name the suite with [suite] name");
    }
  }
  const std::vector<Axis> axes = ReadAxes(sweep);
  ReadPlan(config, suite);
  ExpandCells(axes, config, suite);
  return suite;
}

// A top-level name that is no table of a suite: the nearest table's name, or the list.
void Loader::UnknownTable(const toml::key& key, const toml::node& node) const {
  const std::string name(key.str());
  if (!node.is_table()) {
    Fail(key.source(), name, "keys must sit in a table; " + WhereKeyBelongs(name));
  }
  const auto& tables = AllTables();
  std::vector<std::string> options(tables.begin(), tables.end());
  options.push_back("suite");
  std::string near = ClosestMatch(name, options);
  // A longer spelling of a table name ([environment], [enviroment] for [env]).
  if (near.empty()) near = PrefixMatch(name, options);
  Fail(key.source(), name,
       "unknown table [" + name + "]" +
           (near.empty() ? "; valid tables: " + Join(options) : "; did you mean [" + near + "]?"));
}

// The [[sweep]] tables, each an axis; a key varies in one axis only (in two, one table's
// values would replace the other's in every cell).
std::vector<Loader::Axis> Loader::ReadAxes(const toml::array* sweep) {
  std::vector<Axis> axes;
  if (!sweep) return axes;
  std::map<std::string, toml::source_region> swept;  // where each swept key is written
  for (const toml::node& entry : *sweep) {
    axes.push_back(ReadAxis(*entry.as_table()));
    for (const AxisKey& k : axes.back().keys) {
      const std::string path = k.spec->path();
      const auto [it, fresh] = swept.emplace(path, k.key_where);
      if (!fresh) {
        Fail(k.key_where, "sweep." + path,
             "in two [[sweep]] tables (" + At(it->second) + " and " + At(k.key_where) +
                 "); a key may vary in one [[sweep]] table only (list its values there)");
      }
    }
  }
  return axes;
}

void Loader::ReadPlan(const Config& config, Suite& suite) const {
  namespace fs = std::filesystem;
  const std::string& plan = config.run.plan;
  if (plan.empty()) return;
  const bool relative = fs::path(plan).is_relative();
  const fs::path file = relative ? fs::path(path_).parent_path() / plan : fs::path(plan);
  suite.plan_file = file.lexically_normal().string();
  const toml::source_region where = Where(where_, "run.plan");
  auto fail = [&](const std::string& why) {
    Fail(where, "run.plan", "the analysis plan '" + Shown(suite.plan_file) + "' " + why);
  };
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (!fs::exists(status)) {
    fail(std::string("does not exist") +
         (relative ? " (a relative run.plan is relative to the suite file's directory)" : ""));
  }
  if (fs::is_directory(status)) fail("is a directory, not a file");
  if (!fs::is_regular_file(status)) fail("is not a regular file");
  // A plan is a short text: a larger file is a wrong path (data, an image), and reading it
  // whole would take the memory.
  constexpr std::uintmax_t kMaxPlanBytes = std::uintmax_t{16} << 20;
  if (const std::uintmax_t bytes = fs::file_size(file, ec); !ec && bytes > kMaxPlanBytes) {
    fail("holds " + std::to_string(bytes) + " bytes; a plan is a text of at most 16 MiB");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) fail("cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail("cannot be read");
  suite.plan_sha256 = Sha256Hex(text.str());
}

void Loader::ReadSuiteTable(const toml::key& key, const toml::node& node, Suite& suite) {
  const toml::table* t = node.as_table();
  if (!t) Fail(key.source(), "suite", "[suite] must be a table");
  for (auto&& [k, v] : *t) {
    const std::string name(k.str());
    if (name != "name" && name != "description") {
      const std::string near = ClosestMatch(name, {"name", "description"});
      Fail(k.source(), "suite." + name,
           "unknown key in [suite]" + (near.empty() ? std::string("; valid keys: name, description")
                                                    : "; did you mean '" + near + "'?"));
    }
    if (!v.is_string()) Fail(v.source(), "suite." + name, "expected a string");
    (name == "name" ? suite.name : suite.description) = *v.value<std::string>();
    if (name == "name") {
      const std::string bad = BadDirectoryName(suite.name);
      if (!bad.empty())
        Fail(v.source(), "suite.name", "suite name '" + Shown(suite.name) + "' " + bad);
    }
  }
}

void Loader::ReadParamTable(const std::string& table, const toml::table& t, Config& config) {
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    const ParamSpec* spec = FindParam(table, key);
    if (!spec) {
      std::vector<std::string> keys;
      for (const ParamSpec& p : AllParams()) {
        if (p.table == table) keys.emplace_back(p.key);
      }
      const std::string near = ClosestMatch(key, keys);
      std::string hint;
      if (!near.empty()) {
        hint = "; did you mean '" + near + "'?";
      } else {
        const std::string other = WhereKeyBelongs(key);
        hint = other.rfind("no table", 0) == 0 ? "; valid keys: " + Join(keys) : "; " + other;
      }
      Fail(k.source(), table + "." + key, "unknown key in [" + table + "]" + hint);
    }
    const ParamValue value = ReadValue(*spec, v);
    const std::string why = CheckValue(*spec, value);
    if (!why.empty()) Fail(v.source(), spec->path(), "value " + FormatValue(value) + " " + why);
    spec->set(config, value);
    where_[spec->path()] = v.source();
  }
}

// Whether the float literal at WHERE has a nonzero digit before its exponent (1e-400
// parses to 0.0: an underflow, not the zero written).
bool Loader::LiteralIsNonzero(const toml::source_region& where) const {
  size_t line_start = 0;
  for (std::uint32_t line = 1; line < where.begin.line && line_start < text_.size(); ++line) {
    const size_t nl = text_.find('\n', line_start);
    if (nl == std::string_view::npos) return false;
    line_start = nl + 1;
  }
  for (size_t i = line_start + where.begin.column - 1; i < text_.size(); ++i) {
    const char c = text_[i];
    if (c == 'e' || c == 'E' || c == ',' || c == ']' || c == '\n' || c == ' ' || c == '#') break;
    if (c >= '1' && c <= '9') return true;
  }
  return false;
}

ParamValue Loader::ReadValue(const ParamSpec& spec, const toml::node& v) const {
  auto wrong_type = [&]() {
    Fail(v.source(), spec.path(),
         "expected " + std::string(KindName(spec.kind)) + ", got " + TypeName(v));
  };
  switch (spec.kind) {
    case ParamKind::kInt: {
      if (!v.is_integer()) wrong_type();
      const std::int64_t i = *v.value<std::int64_t>();
      if (i < INT32_MIN || i > INT32_MAX) {
        // The key's declared range (every integer key's lies within 32 bits, else the
        // part of it that does).
        std::string why = CheckValue(spec, i);
        if (why.empty()) {
          const double lo = std::max(spec.check.min, static_cast<double>(INT32_MIN));
          const double hi = std::min(spec.check.max, static_cast<double>(INT32_MAX));
          why = "is out of range: must be " + std::to_string(static_cast<std::int64_t>(lo)) +
                " to " + std::to_string(static_cast<std::int64_t>(hi));
        }
        Fail(v.source(), spec.path(), "value " + std::to_string(i) + " " + why);
      }
      return i;
    }
    case ParamKind::kFloat:
      if (v.is_integer()) return static_cast<double>(*v.value<std::int64_t>());
      if (!v.is_floating_point()) wrong_type();
      if (const double d = *v.value<double>(); d != 0.0) {
        return d;
      } else if (LiteralIsNonzero(v.source())) {
        Fail(v.source(), spec.path(),
             "value underflows to 0.0 (a double holds magnitudes down to about 4.9e-324)");
      }
      return 0.0;  // -0.0 too: one zero, one config
    case ParamKind::kBool:
      if (!v.is_boolean()) wrong_type();
      return *v.value<bool>();
    case ParamKind::kString:
      if (!v.is_string()) wrong_type();
      return *v.value<std::string>();
    case ParamKind::kIntList: {
      const toml::array* a = v.as_array();
      if (!a) wrong_type();
      if (spec.table == "run" && spec.key == "seeds" && a->size() > kMaxRuns) {
        Fail(v.source(), spec.path(),
             "lists " + std::to_string(a->size()) + " seeds; a suite expands to at most " +
                 std::to_string(kMaxRuns) + " runs (cells x seeds)");
      }
      IntList out;
      for (const toml::node& e : *a) {
        if (!e.is_integer()) {
          Fail(e.source(), spec.path(),
               "expected a list of integers, got an element of type " + TypeName(e));
        }
        out.push_back(*e.value<std::int64_t>());
      }
      return out;
    }
  }
  wrong_type();
  return {};
}

std::string Loader::TypeName(const toml::node& v) {
  switch (v.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "a date or time";
  }
}

toml::source_region Loader::Where(const std::map<std::string, toml::source_region>& where,
                                  const std::string& path) {
  auto it = where.find(path);
  if (it != where.end()) return it->second;
  toml::source_region r;
  r.begin = {1, 1};
  return r;
}

// Rules between keys.
void Loader::Validate(Config& config,
                      const std::map<std::string, toml::source_region>& where) const {
  auto Where = [&](const std::string& path) { return Loader::Where(where, path); };
  EnvParams& env = config.world.env;
  if (env.spawn_sigma < 0 && env.spawn_sigma != -1.0) {
    Fail(Where("env.spawn_sigma"), "env.spawn_sigma", "must be >= 0, or -1 for size/10");
  }
  env.spawn_sigma = env.ResolvedSpawnSigma();
  std::vector<std::int64_t> seeds = config.run.seeds;
  std::sort(seeds.begin(), seeds.end());
  if (std::adjacent_find(seeds.begin(), seeds.end()) != seeds.end()) {
    Fail(Where("run.seeds"), "run.seeds", "lists a seed twice");
  }
  const RunParams& run = config.run;
  // Name the line where this cell's split is written (a sweep's value, or [run]).
  const std::string split_key = where.count("run.lifetimes") ? "run.lifetimes"
                                : where.count("run.episodes_per_lifetime")
                                    ? "run.episodes_per_lifetime"
                                    : "run.total_episodes";
  // The product in 64 bits: training_episodes() is an int, and the factors may each be
  // up to 1e6 and 1e8. A run trains at most as many episodes as total_episodes may declare.
  const std::int64_t max_episodes =
      static_cast<std::int64_t>(FindParam("run", "total_episodes")->check.max);
  const std::int64_t product = static_cast<std::int64_t>(run.lifetimes) * run.episodes_per_lifetime;
  if (product > max_episodes) {
    Fail(Where(split_key), split_key,
         "lifetimes x episodes_per_lifetime = " + std::to_string(run.lifetimes) + " x " +
             std::to_string(run.episodes_per_lifetime) + " = " + std::to_string(product) +
             " training episodes; at most " + std::to_string(max_episodes));
  }
  if (run.total_episodes > 0 && run.training_episodes() != run.total_episodes) {
    const std::string& key = split_key;
    Fail(Where(key), key,
         "lifetimes x episodes_per_lifetime = " + std::to_string(run.lifetimes) + " x " +
             std::to_string(run.episodes_per_lifetime) + " = " +
             std::to_string(run.training_episodes()) + ", not the declared total_episodes " +
             std::to_string(run.total_episodes) +
             (key == "run.lifetimes" && where.count("run.episodes_per_lifetime")
                  ? " (episodes_per_lifetime " + std::to_string(run.episodes_per_lifetime) +
                        " is at line " +
                        std::to_string(Where("run.episodes_per_lifetime").begin.line) + ")"
                  : std::string()));
  }
  if (config.epsilon.min > config.epsilon.start) {
    // Name the key the file wrote: min, or start when min is left at its default.
    const std::string key = where.count("epsilon.min") ? "epsilon.min" : "epsilon.start";
    Fail(Where(key), key, "epsilon.min must not exceed epsilon.start");
  }
}

}  // namespace suite

Suite ParseSuite(std::string_view text, const std::string& path) {
  return suite::Loader(path).Load(text);
}

Suite LoadSuite(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw SuiteError(path, 0, 0, "", "no such file");
  if (fs::is_directory(path, ec))
    throw SuiteError(path, 0, 0, "", "is a directory, not a suite file");
  // A FIFO or a device would hang the read or never end: a suite is a regular file.
  if (!fs::is_regular_file(path, ec)) throw SuiteError(path, 0, 0, "", "is not a regular file");
  constexpr std::uintmax_t kMaxSuiteBytes = std::uintmax_t{16} << 20;
  if (const std::uintmax_t bytes = fs::file_size(path, ec); !ec && bytes > kMaxSuiteBytes) {
    throw SuiteError(
        path, 0, 0, "",
        "holds " + std::to_string(bytes) + " bytes; a suite is a text of at most 16 MiB");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SuiteError(path, 0, 0, "", "cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  Suite suite = ParseSuite(text.str(), path);
  // An empty file would be a paper-size run of every default: a wrong path, not a suite.
  if (toml::parse(text.str(), path).empty()) {
    throw SuiteError(path, 0, 0, "",
                     "holds no table: a suite file needs [suite] (its name) and the tables it "
                     "sets, e.g. [env] or [run] (forage params lists them)");
  }
  return suite;
}

}  // namespace forage
