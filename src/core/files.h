// Writing results so that nothing is ever half-written: every file goes to a temporary
// name in the same directory and is renamed into place once complete.
#pragma once

#include <stdexcept>
#include <string>

namespace forage {

class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Creates `dir` and its parents. Throws OutputError naming the directory.
void MakeDirs(const std::string& dir);

// Whether `dir` can be made and written: it (and its missing parents) is created, a file
// written in it, and then whatever the probe made is removed again. Returns the
// OutputError's message, or "" when it can.
std::string ProbeWritable(const std::string& dir);

// Writes `content` to `path` atomically (temporary file, fsync, rename). Throws
// OutputError with the path and the system's reason; the temporary file is removed.
void WriteFileAtomic(const std::string& path, const std::string& content);

// Reads a whole file; throws OutputError when it cannot.
std::string ReadFile(const std::string& path);

// Formats a double with enough digits to read back the same value (%.9g is enough
// for floats; results use %.10g so reward parts keep well over 6 significant digits).
std::string Num(double v);

}  // namespace forage
