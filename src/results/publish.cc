#include "results/publish.h"

#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <regex>

#include "core/files.h"

namespace forage::results {
namespace fs = std::filesystem;

std::string ThisHost() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof(buf) - 1) != 0) return "";
  const std::string h = buf;
  return h.substr(0, h.find('.'));
}

std::string TempDirFor(const std::string& final_dir) {
  const fs::path p(final_dir);
  return (p.parent_path() /
          ("." + p.filename().string() + ".tmp-" + std::to_string(::getpid()) + "@" + ThisHost()))
      .string();
}

std::optional<TempDir> ParseTempDir(const std::string& name) {
  static const std::regex kTempDir(R"(\.([^/]+)\.tmp-([0-9]+)(@(.*))?)");
  std::smatch m;
  if (!std::regex_match(name, m, kTempDir)) return std::nullopt;
  return TempDir{m[1].str(), std::atoll(m[2].str().c_str()), m[4].str()};
}

void PublishRun(const std::string& final_dir,
                const std::vector<std::pair<std::string, std::string>>& files) {
  const std::string tmp_dir = TempDirFor(final_dir);
  try {
    MakeDirs(tmp_dir);
    for (const auto& [name, content] : files) WriteFileAtomic(tmp_dir + "/" + name, content);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp_dir, ec);
    throw;
  }
  std::error_code ec;
  fs::remove_all(final_dir, ec);
  fs::rename(tmp_dir, final_dir, ec);
  if (ec) {
    fs::remove_all(tmp_dir, ec);
    throw OutputError("cannot move results into " + final_dir + ": " + ec.message());
  }
}

void ClearStaleTemps(const std::string& final_dir) {
  std::error_code ec;
  const fs::path dir = fs::path(final_dir).parent_path();
  const std::string run_name = fs::path(final_dir).filename().string();
  if (!fs::is_directory(dir, ec)) return;
  const std::string host = ThisHost();
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const auto temp = ParseTempDir(entry.path().filename().string());
    if (!temp || temp->run_name != run_name) continue;
    if (!temp->host.empty() && temp->host != host) continue;  // its pid means nothing here
    const bool alive =
        temp->pid > 0 && temp->pid != ::getpid() && ::kill(static_cast<pid_t>(temp->pid), 0) == 0;
    if (!alive) fs::remove_all(entry.path(), ec);
  }
}

}  // namespace forage::results
