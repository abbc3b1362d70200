#include "suite/select.h"

#include <map>
#include <string_view>

#include "suite/names.h"

namespace forage {
namespace {

// The world's parameters ([env] and [reward]) as text: equal text, equal world.
std::string WorldToml(const Config& config) {
  std::string out;
  for (const ParamSpec& p : AllParams()) {
    if (p.table == "env" || p.table == "reward")
      out += p.path() + "=" + FormatValue(p.get(config)) + ";";
  }
  return out;
}

std::string CellNames(const Suite& suite) {
  std::vector<std::string> names;
  for (const Cell& c : suite.cells) names.push_back(c.name);
  return suite::Join(names);
}

}  // namespace

const Cell& WorldCell(const Suite& suite, const std::string& name) {
  if (!name.empty()) {
    for (const Cell& c : suite.cells) {
      if (c.name == name) return c;
    }
    throw SuiteError(suite.path, 0, 0, "cell",
                     "no cell named '" + name + "'; its cells are: " + CellNames(suite));
  }
  for (const Cell& c : suite.cells) {
    if (WorldToml(c.config) != WorldToml(suite.cells.front().config)) {
      throw SuiteError(
          suite.path, 0, 0, "cell",
          "its cells play different worlds (" + suite.cells.front().name + " and " + c.name +
              " differ in [env] or [reward]): name one; its cells are: " + CellNames(suite));
    }
  }
  return suite.cells.front();
}

Config WithOverrides(const Config& base,
                     const std::vector<std::pair<std::string, std::string>>& overrides,
                     const std::string& label) {
  // A one-cell suite: every resolved key, an override's value in place of the base's, and
  // keys no table declares put where the user put them, so the loader names them.
  std::map<std::string, std::string> wanted;
  for (const auto& [key, value] : overrides) {
    if (key.find('.') == std::string::npos || key.front() == '.' || key.back() == '.') {
      throw SuiteError(label, 0, 0, key, "an override's key is table.key, for example env.size");
    }
    wanted[key] = value;
  }
  std::map<std::string, std::string, std::less<>> tables;  // table -> its lines
  std::vector<std::string> order;
  auto add = [&](const std::string& table, const std::string& line) {
    if (!tables.count(table)) order.push_back(table);
    tables[table] += line;
  };
  const bool plan_overridden = wanted.count("run.plan") > 0;
  for (const ParamSpec& p : AllParams()) {
    const auto it = wanted.find(p.path());
    // The base's run.plan is relative to its own suite file, not to `label`: it is carried
    // over below, not looked for again.
    if (p.path() == "run.plan" && it == wanted.end()) continue;
    const std::string value = it != wanted.end() ? it->second : FormatValue(p.get(base));
    if (it != wanted.end()) wanted.erase(it);
    add(std::string(p.table), std::string(p.key) + " = " + value + "\n");
  }
  for (const auto& [key, value] : wanted) {
    const size_t dot = key.rfind('.');
    add(key.substr(0, dot), "\"" + key.substr(dot + 1) + "\" = " + value + "\n");
  }
  std::string text = "[suite]\nname = \"overrides\"\n\n";
  for (const std::string& t : order) text += "[" + t + "]\n" + tables[t] + "\n";
  try {
    Suite s = ParseSuite(text, label);
    Config config = s.cells.front().config;
    if (!plan_overridden) config.run.plan = base.run.plan;
    return config;
  } catch (const SuiteError& e) {
    // The lines are of text made here, not the user's: name the key only.
    throw SuiteError(label, 0, 0, e.key(), e.message());
  }
}

}  // namespace forage
