#include "core/files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace forage {

void MakeDirs(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw OutputError("cannot create directory " + dir + ": " + ec.message());
}

std::string ProbeWritable(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path d = fs::path(dir).lexically_normal();
  if (d.filename().empty()) d = d.parent_path();
  fs::path first_missing;  // the highest directory the probe makes
  for (fs::path p = d; !p.empty() && !fs::exists(fs::symlink_status(p, ec)); p = p.parent_path()) {
    first_missing = p;
    if (p == p.parent_path()) break;
  }
  const auto status = fs::symlink_status(d, ec);
  if (fs::is_symlink(status) && !fs::exists(d, ec)) {
    return d.string() + " is a symbolic link to nothing (" + fs::read_symlink(d, ec).string() + ")";
  }
  if (fs::exists(status) && !fs::is_directory(d, ec)) {
    return d.string() + " exists and is not a directory";
  }
  std::string error;
  const fs::path probe = d / ".forage-probe";
  try {
    MakeDirs(d.string());
    WriteFileAtomic(probe.string(), "");
  } catch (const OutputError& e) {
    error = e.what();
  }
  fs::remove(probe, ec);
  if (!first_missing.empty()) {  // empty directories only, up to the first one made
    for (fs::path p = d; fs::remove(p, ec) && p != first_missing; p = p.parent_path()) {
    }
  }
  return error;
}

void WriteFileAtomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError("cannot write " + path + ": " + std::strerror(errno));
  size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw OutputError("cannot write " + path + ": " + std::strerror(err));
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw OutputError("cannot write " + path + ": " + std::strerror(err));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw OutputError("cannot write " + path + ": " + std::strerror(err));
  }
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw OutputError("cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

}  // namespace forage
