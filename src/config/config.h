// Everything a suite file sets, as plain settings structs, and the registry of its
// parameters (generated from the FORAGE_*_PARAMS rows of each layer).
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "config/learn_settings.h"
#include "env/world_config.h"

namespace forage {

struct Config {
  WorldConfig world;
  RunParams run;
  NetworkParams network;
  DqnParams dqn;
  EpsilonParams epsilon;
  MutationParams mutation;
  ChannelParams channel;
};

using ParamValue = std::variant<std::int64_t, double, bool, std::string, IntList>;
enum class ParamKind { kInt, kFloat, kBool, kString, kIntList };

struct ParamSpec {
  std::string_view table;
  std::string_view key;
  ParamKind kind;
  ParamCheck check;
  std::string_view unit;
  std::string_view doc;
  std::function<ParamValue(const Config&)> get;
  std::function<void(Config&, const ParamValue&)> set;

  std::string path() const { return std::string(table) + "." + std::string(key); }
};

// Every parameter, table by table in file order.
const std::vector<ParamSpec>& AllParams();
// The tables, in file order.
const std::vector<std::string_view>& AllTables();
const ParamSpec* FindParam(std::string_view table, std::string_view key);

std::string_view KindName(ParamKind kind);
// A value as TOML text: shortest round-trip doubles (always with a '.' or exponent),
// quoted strings, [a, b] lists.
std::string FormatValue(const ParamValue& value);
// Why `value` is not acceptable for `spec`, or empty when it is.
std::string CheckValue(const ParamSpec& spec, const ParamValue& value);

// The resolved parameters as TOML, every recorded key (Recorded), defaults included;
// `seed` (when >= 0) replaces run.seeds by the one seed of a run, so that the text
// is itself a suite that reruns that run.
// With results_only, keys that change no result (kOutputOnly) are left out: the text
// config_sha256 is computed from.
std::string ResolvedToml(const Config& config, std::int64_t seed = -1, bool results_only = false);
// Whether `spec` is part of a run's recorded config (config.toml, the manifest's config,
// the text of config_sha256), by its row's flags (core/param.h ParamFlag): every key but a
// kNotRecorded one, and a kRecordedWhenSet one only when it is not its default.
bool Recorded(const ParamSpec& spec, const Config& config);

// Markdown table of every parameter: default, unit, valid values, doc.
std::string ParamsMarkdown();

}  // namespace forage
