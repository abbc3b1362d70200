#include "results/run_dir.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "config/approaches.h"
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

bool IsResultKey(const std::string& key) {
  auto in = [&](const std::vector<std::string>& v) {
    return std::find(v.begin(), v.end(), key) != v.end();
  };
  return key != kFilesKey && !in(BitDecidingKeys()) && !in(MachineKeys()) &&
         !in(ProvenanceKeys()) && !in(TimingKeys());
}

constexpr std::uintmax_t kMaxManifestBytes = std::uintmax_t{16} << 20;

// Why the manifest disagrees with where it is or with itself, or "": a run directory
// named seed-K holds the manifest of seed K, in its cell's directory; counts are not
// negative; the config is an object.
std::string PathProblem(const std::string& dir, const Manifest& m) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  const std::string name = p.filename().string();
  static const std::regex kSeedDir(R"(seed-([0-9]+))");
  std::smatch match;
  if (std::regex_match(name, match, kSeedDir)) {
    if (match[1].str() != std::to_string(m.seed)) {
      return "says seed " + std::to_string(m.seed) + ", its directory is " + name;
    }
    const std::string cell = p.parent_path().filename().string();
    if (!cell.empty() && cell != "." && cell != m.cell) {
      return "says cell \"" + m.cell + "\", its directory is " + cell;
    }
  }
  if (m.training_episodes < 0 || m.eval_episodes < 0 || m.eval_successes < 0 ||
      m.eval_successes > m.eval_episodes) {
    return "episode counts out of range (training " + std::to_string(m.training_episodes) +
           ", evaluation " + std::to_string(m.eval_episodes) + ", successes " +
           std::to_string(m.eval_successes) + ")";
  }
  if (m.config.is_null() || !m.config.is_object()) return "\"config\" is not an object";
  return "";
}

// A run made with run.save_models lists every model file its approach's layout names
// (config/approaches.h), or "" when it does.
std::string MissingModels(const Manifest& m) {
  if (!m.external.is_null()) return "";  // a team trained elsewhere saves no forage models
  const auto run = m.config.find("run");
  const auto env = m.config.find("env");
  if (run == m.config.end() || !run->is_object() || !run->value("save_models", false)) return "";
  const ApproachRow* row = FindApproachRow(m.approach);
  if (!row) return "approach '" + m.approach + "' is none forage knows";
  const int allies = env != m.config.end() && env->is_object() ? env->value("allies", 0) : 0;
  for (const std::string& name : ModelFileNames(row->layout, allies)) {
    if (!m.FindFile(name)) {
      return "does not list " + name + ", a model file of a " + m.approach +
             " run made with run.save_models";
    }
  }
  return "";
}

}  // namespace

RunCheck InspectRun(const std::string& dir) {
  RunCheck check;
  std::error_code ec;
  const std::string path = dir + "/" + kManifest;
  if (!fs::exists(path, ec)) return check;
  if (!fs::is_regular_file(path, ec) || fs::file_size(path, ec) > kMaxManifestBytes) {
    check.state = RunState::kDamaged;
    check.problem = path + ": not a regular file of at most 16 MiB";
    return check;
  }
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
  if (!m.has_files) {  // every manifest forage writes lists its files: nothing to check by
    check.problem = path + ": lists no files (\"files\" is missing), so nothing can be checked";
    return check;
  }
  if (const std::string why = PathProblem(dir, m); !why.empty()) {
    check.problem = path + ": " + why;
    return check;
  }
  if (const std::string why = MissingModels(m); !why.empty()) {
    check.problem = path + ": " + why;
    return check;
  }
  for (const std::string& name :  // a list that leaves a run file out
       m.external.is_null() ? RunFiles() : ExternalRunFiles()) {
    if (m.has_files && !m.FindFile(name)) {
      check.problem = path + ": does not list " + name;
      return check;
    }
  }
  for (const FileEntry& entry : m.files) {
    if (!IsKnownFile(entry.name)) {  // also keeps every read inside DIR
      check.problem = path + ": lists " + entry.name + ", which is no file of a run";
      return check;
    }
    // The size first, of a regular file only (a FIFO would hang the read), then the
    // sha256 read in blocks.
    const std::string file = dir + "/" + entry.name;
    const auto status = fs::status(file, ec);
    if (!fs::exists(status)) {
      check.problem = file + ": missing (the manifest lists it)";
      return check;
    }
    if (!fs::is_regular_file(status)) {
      check.problem = file + ": not a regular file";
      return check;
    }
    const auto bytes = static_cast<std::int64_t>(fs::file_size(file, ec));
    if (ec || bytes != entry.bytes) {
      check.problem =
          file + ": " +
          (ec ? std::string("its size cannot be read") : std::to_string(bytes) + " bytes") +
          ", the manifest says " + std::to_string(entry.bytes);
      return check;
    }
    const auto sha = Sha256FileHex(file);
    if (!sha) {
      check.problem = file + ": cannot be read";
      return check;
    }
    if (*sha != entry.sha256) {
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
        // Quoted: a field holding a comma must not read as two.
        if (keep[k] < row.size()) line += (k ? "," : "") + CsvField(row[keep[k]]);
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
