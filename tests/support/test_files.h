// What the C++ tests share for files and text: a temporary directory removed with its
// contents, whole text files read and written, and text split into lines and fields.
// Header-only; include it as "support/test_files.h".
#pragma once

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace forage::testing {

// A fresh, empty directory under $TMPDIR (or /tmp), unique per process and per
// construction, removed with everything in it when the object goes out of scope.
class TempDir {
 public:
  // `label` goes into the directory's name, to tell which test left it behind.
  explicit TempDir(const std::string& label = "test") {
    // An inline function's static is one object in the whole program, so two test files
    // never get the same name.
    static std::atomic<int> counter{0};
    path_ =
        std::filesystem::temp_directory_path() /
        ("forage-" + label + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }

  // The directory itself.
  const std::filesystem::path& path() const { return path_; }
  // The path of `name` inside the directory (which need not exist yet).
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// The whole content of the file at `path`, byte for byte; throws when it cannot be read.
inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Writes `text` to `path`, replacing the file and creating its directory; throws on failure.
inline void WriteText(const std::filesystem::path& path, const std::string& text) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// Writes a script that its owner may run (rwxr--r--).
inline void WriteExecutable(const std::filesystem::path& path, const std::string& text) {
  namespace fs = std::filesystem;
  WriteText(path, text);
  fs::permissions(path, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
}

// The lines of `text`, without their '\n'; a final '\n' does not start another line.
inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// The fields of `line` between `separator`s; a trailing separator ends an empty field.
inline std::vector<std::string> Split(const std::string& line, char separator = ',') {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, separator)) fields.push_back(field);
  if (!line.empty() && line.back() == separator) fields.emplace_back();
  return fields;
}

}  // namespace forage::testing
