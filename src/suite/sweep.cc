#include <algorithm>
#include <set>

#include "suite/loader_impl.h"
#include "suite/names.h"

namespace forage::suite {

// A [[sweep]] table's name list: one cell name per value, each a valid directory name.
void Loader::ReadAxisNames(const toml::node& v, Axis& axis) const {
  const toml::array* a = v.as_array();
  if (!a) Fail(v.source(), "sweep.name", "expected a list of strings");
  axis.names_where = v.source();
  for (const toml::node& e : *a) {
    if (!e.is_string()) Fail(e.source(), "sweep.name", "expected a list of strings");
    const std::string n = *e.value<std::string>();
    const std::string bad = BadDirectoryName(n);
    if (!bad.empty()) Fail(e.source(), "sweep.name", "cell name '" + Shown(n) + "' " + bad);
    axis.names.push_back(n);
  }
}

// One swept key (table.key) and its values, each checked like the key's value in a table.
Loader::AxisKey Loader::ReadAxisKey(const std::string& path, const toml::node& v,
                                    const toml::key& k) const {
  const size_t dot = path.find('.');
  const std::string table = dot == std::string::npos ? "" : path.substr(0, dot);
  const std::string key = dot == std::string::npos ? path : path.substr(dot + 1);
  const ParamSpec* spec = FindParam(table, key);
  if (!spec) {
    std::vector<std::string> paths;
    for (const ParamSpec& p : AllParams()) paths.push_back(p.path());
    const std::string near = ClosestMatch(path, paths);
    Fail(k.source(), "sweep." + path,
         "unknown parameter '" + path + "' in [[sweep]]; keys are written table.key" +
             (near.empty() ? std::string() : "; did you mean '" + near + "'?"));
  }
  if (spec->table == "run" && spec->key == "seeds") {
    Fail(k.source(), "sweep." + path, "seeds are not a sweep axis: list them in [run] seeds");
  }
  if (spec->table == "run" && spec->key == "plan") {
    Fail(k.source(), "sweep." + path,
         "the analysis plan is one per suite file, not a sweep axis: set it in [run] plan");
  }
  const toml::array* a = v.as_array();
  if (!a || a->empty()) Fail(v.source(), "sweep." + path, "expected a non-empty list of values");
  AxisKey ak{spec, {}, {}, v.source(), k.source()};
  for (const toml::node& e : *a) {
    ParamValue value = ReadValue(*spec, e);
    const std::string why = CheckValue(*spec, value);
    if (!why.empty()) Fail(e.source(), spec->path(), "value " + FormatValue(value) + " " + why);
    ak.values.push_back(std::move(value));
    ak.where.push_back(e.source());
  }
  return ak;
}

Loader::Axis Loader::ReadAxis(const toml::table& t) {
  Axis axis;
  axis.where = t.source();
  auto add = [&](const std::string& path, const toml::node& v, const toml::key& k) {
    if (path == "name") {
      ReadAxisNames(v, axis);
    } else {
      axis.keys.push_back(ReadAxisKey(path, v, k));
    }
  };
  for (auto&& [k, v] : t) {
    const std::string name(k.str());
    if (v.is_table()) {  // dotted keys: run.lifetimes = [...] nests a table "run"
      for (auto&& [k2, v2] : *v.as_table()) add(name + "." + std::string(k2.str()), v2, k2);
    } else {
      add(name, v, k);
    }
  }
  if (axis.keys.empty()) Fail(t.source(), "sweep", "a [[sweep]] table lists no parameter");
  // TOML tables are unordered: name cells in the order the keys are written.
  std::stable_sort(axis.keys.begin(), axis.keys.end(), [](const AxisKey& a, const AxisKey& b) {
    const auto& x = a.where[0].begin;
    const auto& y = b.where[0].begin;
    return x.line != y.line ? x.line < y.line : x.column < y.column;
  });
  CheckAxis(axis);
  return axis;
}

// One key written twice in an axis (quoted "env.size" and dotted env.size: TOML allows
// both) is an error; the keys of an axis vary together, so every list is as long as the
// first one written.
void Loader::CheckAxis(const Axis& axis) const {
  for (size_t i = 0; i < axis.keys.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (axis.keys[j].spec != axis.keys[i].spec) continue;
      Fail(axis.keys[i].key_where, "sweep." + axis.keys[i].spec->path(),
           "twice in one [[sweep]] table (" + At(axis.keys[j].key_where) + " and " +
               At(axis.keys[i].key_where) + ")");
    }
  }
  const AxisKey& first = axis.keys[0];
  const std::string first_path = first.spec->path();
  auto check_length = [&](size_t n, const toml::source_region& where, const std::string& key) {
    if (n == first.values.size()) return;
    Fail(where, "sweep." + key,
         "lists " + std::to_string(n) + " values but '" + first_path + "' lists " +
             std::to_string(first.values.size()) + ": keys of one [[sweep]] vary together");
  };
  for (const AxisKey& k : axis.keys) check_length(k.values.size(), k.list_where, k.spec->path());
  if (!axis.names.empty()) check_length(axis.names.size(), axis.names_where, "name");
}

void Loader::ExpandCells(const std::vector<Axis>& axes, const Config& base, Suite& suite) {
  size_t count = 1;  // saturates at kMaxCells + 1; each axis lists fewer than 2^32 values
  for (const Axis& axis : axes) count = std::min(count * axis.size(), kMaxCells + 1);
  if (count > kMaxCells) {
    Fail(axes.back().where, "sweep",
         "the " + std::to_string(axes.size()) + " [[sweep]] axes expand to more than " +
             std::to_string(kMaxCells) + " cells (the product of their lengths)");
  }
  // Seeds are no sweep axis: every cell runs the seeds of [run] (at most kMaxRuns).
  const size_t seeds = base.run.seeds.size();
  if (count * seeds > kMaxRuns) {
    Fail(Where(where_, "run.seeds"), "run.seeds",
         std::to_string(count) + " cell" + (count == 1 ? "" : "s") + " x " + std::to_string(seeds) +
             " seeds = " + std::to_string(count * seeds) + " runs; a suite expands to at most " +
             std::to_string(kMaxRuns) + " runs (cells x seeds)");
  }
  std::set<std::string> names;
  std::vector<size_t> index(axes.size(), 0);
  while (true) {
    Config config = base;
    std::map<std::string, toml::source_region> where = where_;
    std::string name;
    for (size_t a = 0; a < axes.size(); ++a) {
      const Axis& axis = axes[a];
      const size_t i = index[a];
      std::string part;
      for (const AxisKey& k : axis.keys) {
        k.spec->set(config, k.values[i]);
        where[k.spec->path()] = k.where[i];
        part += (part.empty() ? "" : ",") + std::string(k.spec->key) + "=" + ValueName(k.values[i]);
      }
      if (!axis.names.empty()) part = axis.names[i];
      name += (name.empty() ? "" : ",") + part;
    }
    if (name.empty()) name = "default";
    const std::string too_long = TooLong(name.size());
    if (!too_long.empty()) {
      Fail(axes.back().where, "sweep",
           "cell name '" + Shown(name) + "' " + too_long +
               "; name the values of the [[sweep]] tables with shorter names, name = [...]");
    }
    Validate(config, where);
    if (!names.insert(name).second) {
      Fail(axes.empty() ? toml::source_region{} : axes.back().where, "sweep",
           "two cells are both named '" + name + "'");
    }
    suite.cells.push_back(Cell{name, config});
    // Next index, last axis fastest.
    size_t a = axes.size();
    while (a > 0) {
      --a;
      if (++index[a] < axes[a].size()) break;
      index[a] = 0;
      if (a == 0) return;
    }
    if (axes.empty()) return;
  }
}

}  // namespace forage::suite
