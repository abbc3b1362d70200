// The suite loader's parts, for its two files: loader.cc (tables, values, the rules
// between keys) and sweep.cc ([[sweep]] axes and their expansion into cells). Not for
// use outside src/suite/: LoadSuite and ParseSuite (suite/loader.h) are the interface.
#pragma once

#include <toml++/toml.h>

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "config/config.h"
#include "suite/loader.h"

namespace forage::suite {

class Loader {
 public:
  explicit Loader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void Fail(const toml::source_region& where, const std::string& key,
                         const std::string& message) const {
    throw SuiteError(path_, static_cast<int>(where.begin.line),
                     static_cast<int>(where.begin.column), key, message);
  }

  // A place in the file as file:line:col, as the start of every message gives it.
  std::string At(const toml::source_region& where) const;

  Suite Load(std::string_view text);

 private:
  // One [[sweep]] table: keys whose listed values vary together (zipped); the cells are
  // the product of the axes.
  struct AxisKey {
    const ParamSpec* spec;
    std::vector<ParamValue> values;
    std::vector<toml::source_region> where;
    toml::source_region list_where;
    toml::source_region key_where;
  };
  struct Axis {
    std::vector<AxisKey> keys;
    std::vector<std::string> names;  // optional names of the values
    toml::source_region names_where;
    toml::source_region where;
    size_t size() const { return keys.empty() ? names.size() : keys[0].values.size(); }
  };

  Axis ReadAxis(const toml::table& t);
  void ReadAxisNames(const toml::node& v, Axis& axis) const;
  AxisKey ReadAxisKey(const std::string& path, const toml::node& v, const toml::key& k) const;
  void CheckAxis(const Axis& axis) const;
  std::vector<Axis> ReadAxes(const toml::array* sweep);
  [[noreturn]] void UnknownTable(const toml::key& key, const toml::node& node) const;

  // More cells than any experiment has (each is a run per seed): the product of a few
  // short [[sweep]] lists in a small file would otherwise take hours and all the memory.
  static constexpr size_t kMaxCells = 100000;
  // The same for runs (cells x seeds): each is a results directory and minutes to hours of
  // training, and a suite of 6 million seeds sat at 1.7 GB writing nothing. A [run] seeds
  // list longer than this is refused before it is copied out of the TOML document.
  static constexpr size_t kMaxRuns = 100000;

  void ExpandCells(const std::vector<Axis>& axes, const Config& base, Suite& suite);

  void ReadSuiteTable(const toml::key& key, const toml::node& node, Suite& suite);

  void ReadParamTable(const std::string& table, const toml::table& t, Config& config);

  ParamValue ReadValue(const ParamSpec& spec, const toml::node& v) const;
  bool LiteralIsNonzero(const toml::source_region& where) const;

  static std::string TypeName(const toml::node& v);

  static toml::source_region Where(const std::map<std::string, toml::source_region>& where,
                                   const std::string& path);

  // Checks and hashes the file run.plan names (set in [run], so one for every cell).
  void ReadPlan(const Config& config, Suite& suite) const;

  // Rules between keys.
  void Validate(Config& config, const std::map<std::string, toml::source_region>& where) const;

  std::string path_;
  std::string_view text_;  // the file being loaded: literals are read back from it
  std::map<std::string, toml::source_region> where_;
};

}  // namespace forage::suite
