#include "results/publish.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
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

std::string UnlistedEntries(const std::string& dir, const std::vector<std::string>& listed) {
  std::vector<std::string> extra;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (std::find(listed.begin(), listed.end(), name) == listed.end()) extra.push_back(name);
  }
  if (ec) return dir + " cannot be listed (" + ec.message() + ")";
  std::sort(extra.begin(), extra.end());
  std::string out;
  for (size_t i = 0; i < extra.size() && i < 5; ++i) out += (i ? ", " : "") + extra[i];
  if (extra.size() > 5) out += " and " + std::to_string(extra.size() - 5) + " more";
  return out;
}

std::string LockPathFor(const std::string& final_dir) {
  const fs::path p(final_dir);
  return (p.parent_path() / ("." + p.filename().string() + ".lock")).string();
}

namespace {
struct flock WholeFile(short type) {
  struct flock fl {};
  fl.l_type = type;
  fl.l_whence = SEEK_SET;  // l_start = l_len = 0: the whole file; l_pid = 0, as OFD locks need
  return fl;
}
}  // namespace

RunLock::RunLock(const std::string& final_dir) : path_(LockPathFor(final_dir)) {
  MakeDirs(fs::path(final_dir).parent_path().string());
  // A holder removes the file as it lets go: a lock taken on a file no longer at the
  // path (removed meanwhile) is no lock, so take it again on the new one.
  for (int attempt = 0; attempt < 100; ++attempt) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw OutputError("cannot open " + path_ + ": " + std::strerror(errno));
    struct flock fl = WholeFile(F_WRLCK);
    if (::fcntl(fd_, F_OFD_SETLK, &fl) != 0) {
      const int err = errno;
      ::close(fd_);
      fd_ = -1;
      if (err == EAGAIN || err == EACCES) return;  // another holder has it
      throw OutputError("cannot lock " + path_ + ": " + std::strerror(err));
    }
    struct stat held {
    }, now{};
    if (::fstat(fd_, &held) == 0 && ::stat(path_.c_str(), &now) == 0 && held.st_ino == now.st_ino &&
        held.st_dev == now.st_dev) {
      return;
    }
    ::close(fd_);
    fd_ = -1;
  }
  throw OutputError("cannot lock " + path_ + ": it keeps being replaced");
}

RunLock::~RunLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // before the lock goes: a waiter then finds the path renewed
  ::close(fd_);             // closing the description releases its lock
}

LockState RunLockState(const std::string& final_dir) {
  const int fd = ::open(LockPathFor(final_dir).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return LockState::kNone;
  struct flock fl = WholeFile(F_WRLCK);
  const bool held = ::fcntl(fd, F_OFD_GETLK, &fl) == 0 && fl.l_type != F_UNLCK;
  ::close(fd);
  return held ? LockState::kHeld : LockState::kFree;
}

namespace {
std::string FailurePathFor(const std::string& final_dir) {
  const fs::path p(final_dir);
  return (p.parent_path() / ("." + p.filename().string() + ".failed")).string();
}
}  // namespace

void RecordFailure(const std::string& final_dir, const std::string& message) {
  try {
    WriteFileAtomic(FailurePathFor(final_dir), message.substr(0, 300) + "\n");
  } catch (const OutputError&) {
    // Best effort: the error itself is already on stderr.
  }
}

void ClearFailure(const std::string& final_dir) {
  std::error_code ec;
  fs::remove(FailurePathFor(final_dir), ec);
}

std::string RecordedFailure(const std::string& final_dir) {
  const std::string path = FailurePathFor(final_dir);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec) || fs::file_size(path, ec) > 4096) return "";
  std::string text = ReadFile(path);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text.empty() ? "failed" : text;
}

void ClearTemps(const std::string& final_dir) {
  std::error_code ec;
  const fs::path dir = fs::path(final_dir).parent_path();
  const std::string run_name = fs::path(final_dir).filename().string();
  if (!fs::is_directory(dir, ec)) return;
  std::vector<fs::path> stale;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const auto temp = ParseTempDir(entry.path().filename().string());
    if (temp && temp->run_name == run_name && entry.path().string() != TempDirFor(final_dir)) {
      stale.push_back(entry.path());
    }
  }
  for (const fs::path& p : stale) fs::remove_all(p, ec);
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
