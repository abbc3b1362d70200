#include "results/manifest.h"

#include "core/sha256.h"
#include "results/run_dir.h"
#include "results/schema.h"

namespace forage::results {
using nlohmann::ordered_json;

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

// Facts, provenance and timing a manifest may lack read as "" or 0: the reader takes
// manifests of every forage version.
std::string OptionalString(const ordered_json& j, const char* key, const std::string& path) {
  return j.contains(key) ? StringKey(j, key, path) : "";
}

double OptionalNumber(const ordered_json& j, const char* key, const std::string& path) {
  if (!j.contains(key)) return 0;
  if (!j[key].is_number()) throw ResultsError(path + ": \"" + key + "\" is not a number");
  return j[key].get<double>();
}

}  // namespace

const FileEntry* Manifest::FindFile(const std::string& name) const {
  for (const FileEntry& f : files) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

FileEntry EntryFor(const std::string& name, const std::string& content) {
  return {name, static_cast<std::int64_t>(content.size()), Sha256Hex(content)};
}

namespace {
ordered_json ToJson(const Manifest& m) {
  ordered_json j;
  j["suite"] = m.suite;
  j["cell"] = m.cell;
  j["approach"] = m.approach;
  if (!m.external.is_null()) j["external"] = m.external;
  j["seed"] = m.seed;
  if (!m.same_as.empty()) j["same_as"] = m.same_as;
  j["config_sha256"] = m.config_sha256;
  if (!m.plan_sha256.empty()) {
    j["plan"] = m.plan;
    j["plan_sha256"] = m.plan_sha256;
  }
  j["status"] = m.status;
  j["training_episodes"] = m.training_episodes;
  j["eval_episodes"] = m.eval_episodes;
  j["eval_successes"] = m.eval_successes;
  j["numerics"] = m.numerics;
  j["torch_version"] = m.torch_version;
  j["blas"] = m.blas;
  j["openblas"] = m.openblas;
  j["blas_variant"] = m.blas_variant;
  j["blas_core"] = m.blas_core;
  j["openblas_core"] = m.openblas_core;
  j["onednn_version"] = m.onednn_version;
  j["onednn_isa"] = m.onednn_isa;
  j["aten_capability"] = m.aten_capability;
  j["threads"] = m.threads;
  j["openblas_coretype"] = m.openblas_coretype;
  j["cpu_model"] = m.cpu_model;
  j["forage_version"] = m.forage_version;
  j["git_commit"] = m.git_commit;
  j["started_utc"] = m.started_utc;
  j["finished_utc"] = m.finished_utc;
  j["wall_s"] = m.wall_s;
  j["cpu_s"] = m.cpu_s;
  ordered_json files = ordered_json::object();
  for (const FileEntry& f : m.files) files[f.name] = {{"bytes", f.bytes}, {"sha256", f.sha256}};
  j[kFilesKey] = files;
  j["config"] = m.config;
  return j;
}

// A value on one line, with ", " and ": " between items (nlohmann's compact form has none).
std::string OneLine(const ordered_json& v) {
  std::string out;
  if (v.is_object()) {
    for (const auto& [key, item] : v.items()) {
      out += (out.empty() ? "" : ", ") + ordered_json(key).dump() + ": " + OneLine(item);
    }
    return "{" + out + "}";
  }
  if (v.is_array()) {
    for (const auto& item : v) out += (out.empty() ? "" : ", ") + OneLine(item);
    return "[" + out + "]";
  }
  return v.dump();
}

// One key a line at the top level, each value on its line: a manifest stays short enough
// to read, and a changed key is one changed line.
std::string Layout(const ordered_json& j) {
  std::string out = "{\n";
  size_t i = 0;
  for (const auto& [key, value] : j.items()) {
    out +=
        "  " + ordered_json(key).dump() + ": " + OneLine(value) + (++i < j.size() ? ",\n" : "\n");
  }
  return out + "}\n";
}
}  // namespace

std::string ManifestText(const Manifest& m) { return Layout(ToJson(m)); }

std::string CopiedManifestText(const Manifest& from, const std::string& suite,
                               const std::string& cell, const std::string& from_id,
                               const std::string& plan, const std::string& plan_sha256) {
  const ordered_json& source = from.json.empty() ? ToJson(from) : from.json;
  ordered_json out;
  for (const auto& [key, value] : source.items()) {
    if (key == "config_sha256") out["same_as"] = from_id;
    // The copy records the plan of its own suite, where ToJson puts it.
    if (key == "same_as" || key == "plan" || key == "plan_sha256") continue;
    out[key] = key == "suite" ? ordered_json(suite) : key == "cell" ? ordered_json(cell) : value;
    if (key == "config_sha256" && !plan_sha256.empty()) {
      out["plan"] = plan;
      out["plan_sha256"] = plan_sha256;
    }
  }
  return Layout(out);
}

Manifest ParseManifest(const std::string& text, const std::string& path) {
  Manifest m;
  try {
    m.json = ordered_json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw ResultsError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  const ordered_json& j = m.json;
  if (!j.is_object()) throw ResultsError(path + ": not a JSON object");
  m.suite = StringKey(j, "suite", path);
  m.cell = StringKey(j, "cell", path);
  m.approach = StringKey(j, "approach", path);
  m.status = StringKey(j, "status", path);
  m.config_sha256 = StringKey(j, "config_sha256", path);
  m.seed = IntKey(j, "seed", path);
  m.training_episodes = static_cast<int>(IntKey(j, "training_episodes", path));
  m.eval_episodes = static_cast<int>(IntKey(j, "eval_episodes", path));
  m.eval_successes = static_cast<int>(IntKey(j, "eval_successes", path));
  if (j.contains("external")) {
    if (!j["external"].is_object()) throw ResultsError(path + ": \"external\" is not an object");
    m.external = j["external"];
  }
  m.same_as = OptionalString(j, "same_as", path);
  m.plan = OptionalString(j, "plan", path);
  m.plan_sha256 = OptionalString(j, "plan_sha256", path);
  std::string* facts[] = {
      &m.numerics,          &m.torch_version, &m.blas,           &m.openblas,   &m.blas_variant,
      &m.blas_core,         &m.openblas_core, &m.onednn_version, &m.onednn_isa, &m.aten_capability,
      &m.openblas_coretype, &m.cpu_model,     &m.forage_version, &m.git_commit, &m.started_utc,
      &m.finished_utc};
  const char* names[] = {
      "numerics",          "torch_version", "blas",           "openblas",   "blas_variant",
      "blas_core",         "openblas_core", "onednn_version", "onednn_isa", "aten_capability",
      "openblas_coretype", "cpu_model",     "forage_version", "git_commit", "started_utc",
      "finished_utc"};
  for (size_t i = 0; i < std::size(names); ++i) *facts[i] = OptionalString(j, names[i], path);
  m.threads = j.contains("threads") ? static_cast<int>(IntKey(j, "threads", path)) : 1;
  m.wall_s = OptionalNumber(j, "wall_s", path);
  m.cpu_s = OptionalNumber(j, "cpu_s", path);
  if (j.contains("config")) m.config = j["config"];
  m.has_files = j.contains(kFilesKey);
  if (m.has_files) {
    const auto& files = j[kFilesKey];
    if (!files.is_object()) throw ResultsError(path + ": \"files\" is not an object");
    for (const auto& [name, entry] : files.items()) {
      if (!entry.is_object() || !entry.contains("bytes") || !entry.contains("sha256") ||
          !entry["bytes"].is_number_integer() || !entry["sha256"].is_string()) {
        throw ResultsError(path + ": files." + name + " needs bytes and sha256");
      }
      m.files.push_back(
          {name, entry["bytes"].get<std::int64_t>(), entry["sha256"].get<std::string>()});
    }
  }
  return m;
}

Manifest ReadManifest(const std::string& path) {
  const auto text = ReadText(path);
  if (!text) throw ResultsError(path + ": cannot read");
  return ParseManifest(*text, path);
}

std::string KeyText(const Manifest& m, const std::string& key) {
  const ordered_json j = m.json.empty() ? ToJson(m) : m.json;
  if (!j.contains(key)) return "";
  const auto& v = j[key];
  return v.is_string() ? v.get<std::string>() : v.dump();
}

std::string FactsSignature(const Manifest& m) {
  std::string out;
  for (const std::string& key : BitDecidingKeys()) {
    out += (out.empty() ? "" : ";") + key + "=" + KeyText(m, key);
  }
  return out;
}

}  // namespace forage::results
