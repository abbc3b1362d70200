#include "results/run_dir.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/sha256.h"
#include "results/schema.h"

namespace forage::results {
namespace fs = std::filesystem;
using nlohmann::ordered_json;

std::optional<std::string> ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return s.str();
}

std::string CsvField(const std::string& value) {
  std::string out = "\"";
  for (char c : value) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

namespace {

std::string StringKey(const ordered_json& j, const char* key, const std::string& path) {
  if (!j.contains(key)) throw ResultsError(path + ": no \"" + key + "\"");
  if (!j[key].is_string()) throw ResultsError(path + ": \"" + key + "\" is not a string");
  return j[key].get<std::string>();
}

std::int64_t IntKey(const ordered_json& j, const char* key, const std::string& path) {
  if (!j.contains(key)) throw ResultsError(path + ": no \"" + key + "\"");
  if (!j[key].is_number_integer()) throw ResultsError(path + ": \"" + key + "\" is not an integer");
  return j[key].get<std::int64_t>();
}

bool IsResultKey(const std::string& key) {
  auto in = [&](const std::vector<std::string>& v) {
    return std::find(v.begin(), v.end(), key) != v.end();
  };
  return key != kFilesKey && !in(BitDecidingKeys()) && !in(MachineKeys()) &&
         !in(ProvenanceKeys()) && !in(TimingKeys());
}

}  // namespace

Manifest ReadManifest(const std::string& path) {
  const auto text = ReadText(path);
  if (!text) throw ResultsError(path + ": cannot read");
  Manifest m;
  try {
    m.json = ordered_json::parse(*text);
  } catch (const nlohmann::json::parse_error& e) {
    throw ResultsError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  if (!m.json.is_object()) throw ResultsError(path + ": not a JSON object");
  m.suite = StringKey(m.json, "suite", path);
  m.cell = StringKey(m.json, "cell", path);
  m.approach = StringKey(m.json, "approach", path);
  m.status = StringKey(m.json, "status", path);
  m.config_sha256 = StringKey(m.json, "config_sha256", path);
  m.seed = IntKey(m.json, "seed", path);
  m.training_episodes = static_cast<int>(IntKey(m.json, "training_episodes", path));
  m.eval_episodes = static_cast<int>(IntKey(m.json, "eval_episodes", path));
  m.eval_successes = static_cast<int>(IntKey(m.json, "eval_successes", path));
  if (m.json.contains("same_as")) m.same_as = StringKey(m.json, "same_as", path);
  if (m.json.contains(kFilesKey)) {
    m.has_files = true;
    const auto& files = m.json[kFilesKey];
    if (!files.is_object()) throw ResultsError(path + ": \"files\" is not an object");
    for (const auto& [name, entry] : files.items()) {
      if (!entry.is_object() || !entry.contains("bytes") || !entry.contains("sha256") ||
          !entry["bytes"].is_number_integer() || !entry["sha256"].is_string()) {
        throw ResultsError(path + ": files." + name + " needs bytes and sha256");
      }
      m.files[name] = {entry["bytes"].get<std::int64_t>(), entry["sha256"].get<std::string>()};
    }
  }
  return m;
}

std::string KeyText(const Manifest& m, const std::string& key) {
  if (!m.json.contains(key)) return "";
  const auto& v = m.json[key];
  return v.is_string() ? v.get<std::string>() : v.dump();
}

std::string FactsSignature(const Manifest& m) {
  std::string out;
  for (const std::string& key : BitDecidingKeys()) {
    out += (out.empty() ? "" : ";") + key + "=" + KeyText(m, key);
  }
  return out;
}

RunCheck InspectRun(const std::string& dir) {
  RunCheck check;
  std::error_code ec;
  const std::string path = dir + "/" + kManifest;
  if (!fs::exists(path, ec)) return check;
  try {
    check.manifest = ReadManifest(path);
  } catch (const ResultsError& e) {
    check.state = RunState::kDamaged;
    check.problem = e.what();
    return check;
  }
  const Manifest& m = *check.manifest;
  check.state = RunState::kDamaged;
  if (m.status != "complete") {
    check.problem = path + ": status is \"" + m.status + "\", not complete";
    return check;
  }
  if (!m.has_files) {  // before checksums: the files must at least be there
    for (const std::string& name : RunFiles()) {
      const std::string file = dir + "/" + name;
      if (!fs::exists(file, ec) || fs::file_size(file, ec) == 0) {
        check.problem = file + ": missing or empty";
        return check;
      }
    }
  }
  for (const std::string& name : RunFiles()) {  // a list that leaves a run file out
    if (m.has_files && !m.files.count(name)) {
      check.problem = path + ": does not list " + name;
      return check;
    }
  }
  for (const auto& [name, entry] : m.files) {
    const std::string file = dir + "/" + name;
    const auto text = ReadText(file);
    if (!text) {
      check.problem = file + ": missing (the manifest lists it)";
      return check;
    }
    if (static_cast<std::int64_t>(text->size()) != entry.bytes) {
      check.problem = file + ": " + std::to_string(text->size()) + " bytes, the manifest says " +
                      std::to_string(entry.bytes);
      return check;
    }
    if (Sha256Hex(*text) != entry.sha256) {
      check.problem = file + ": sha256 differs from the manifest's";
      return check;
    }
  }
  check.state = RunState::kComplete;
  return check;
}

std::vector<std::vector<std::string>> ParseCsv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false, any = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
      continue;
    }
    if (c == '"') {
      quoted = true;
      any = true;
    } else if (c == ',') {
      row.push_back(std::move(field));
      field.clear();
      any = true;
    } else if (c == '\n') {
      row.push_back(std::move(field));
      rows.push_back(std::move(row));
      row.clear();
      field.clear();
      any = false;
    } else if (c != '\r') {
      field += c;
      any = true;
    }
  }
  if (any) {
    row.push_back(std::move(field));
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<std::string> DeterministicLines(const std::string& name, const std::string& text) {
  std::vector<std::string> lines;
  if (name == kManifest) {
    ordered_json j;
    try {
      j = ordered_json::parse(text);
    } catch (const nlohmann::json::parse_error&) {
      return {"<manifest.json is not valid JSON>"};
    }
    for (const auto& [key, value] : j.items()) {
      if (IsResultKey(key)) lines.push_back(key + ": " + value.dump());
    }
    return lines;
  }
  if (name.size() > 4 && name.substr(name.size() - 4) == ".csv") {
    const auto rows = ParseCsv(text);
    if (rows.empty()) return lines;
    std::vector<size_t> keep;
    for (size_t i = 0; i < rows[0].size(); ++i) {
      if (!IsTimingColumn(rows[0][i])) keep.push_back(i);
    }
    for (const auto& row : rows) {
      if (name == "cost.csv" && !row.empty() && IsTimingMetric(row[0])) continue;
      std::string line;
      for (size_t k = 0; k < keep.size(); ++k) {
        if (keep[k] < row.size()) line += (k ? "," : "") + row[keep[k]];
      }
      lines.push_back(line);
    }
    return lines;
  }
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> FindRuns(const std::string& root) {
  std::vector<std::string> runs;
  std::error_code ec;
  fs::recursive_directory_iterator it(root, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (it->is_directory(ec) && !name.empty() && name[0] == '.') {
      it.disable_recursion_pending();
      continue;
    }
    if (name == kManifest && it->is_regular_file(ec)) {
      runs.push_back(fs::relative(it->path().parent_path(), root, ec).string());
    }
  }
  std::sort(runs.begin(), runs.end());
  return runs;
}

}  // namespace forage::results
