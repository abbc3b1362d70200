// Suite files (TOML) -> validated Configs. Every mistake a person can make in a suite is
// a SuiteError naming the file, the line and column, and the key.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "config/config.h"

namespace forage {

class SuiteError : public std::runtime_error {
 public:
  SuiteError(std::string file, int line, int column, std::string key, std::string message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  const std::string& key() const { return key_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  int line_, column_;
  std::string key_;
  std::string message_;
};

// One cell of a suite: a complete configuration (its seeds included) and its name.
struct Cell {
  std::string name;
  Config config;
};

struct Suite {
  std::string name;  // [suite] name, else the file's stem
  std::string path;
  std::string description;
  std::vector<Cell> cells;
  // The analysis plan (run.plan, the same in every cell): its file as found from the suite
  // file's directory, and the sha256 of its bytes, read once when the suite is loaded, so
  // that every run of one invocation records the same plan. Both empty without a plan.
  std::string plan_file;
  std::string plan_sha256;
};

// Reads and validates a suite file. Throws SuiteError.
Suite LoadSuite(const std::string& path);
// The same from text; `path` is used in messages, for the default name and to find
// run.plan (relative to its directory).
Suite ParseSuite(std::string_view text, const std::string& path);

// The closest of `candidates` to `word` when it is a plausible misspelling, else "".
std::string ClosestMatch(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace forage
