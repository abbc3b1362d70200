#include "suite/names.h"

#include <algorithm>
#include <cctype>

namespace forage {

std::string ClosestMatch(std::string_view word, const std::vector<std::string>& candidates) {
  auto distance = [](std::string_view a, std::string_view b) {
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
      size_t diag = row[0];
      row[0] = i;
      for (size_t j = 1; j <= b.size(); ++j) {
        const size_t up = row[j];
        const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                          std::tolower(static_cast<unsigned char>(b[j - 1]));
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (same ? 0 : 1)});
        diag = up;
      }
    }
    return row[b.size()];
  };
  std::string best;
  size_t best_d = std::max<size_t>(2, word.size() / 3) + 1;
  for (const std::string& c : candidates) {
    const size_t d = distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

namespace suite {

// The longest name of a directory (NAME_MAX on Linux file systems, in bytes): every path
// component a suite makes, <suite>, <cell> and seed-<k>, must fit, or the run trains for
// hours and then fails with "File name too long". (seed-<k> is at most 24 bytes.)

// Why a name of `size` bytes is too long for a results directory, or "".
std::string TooLong(size_t size) {
  if (size <= kMaxNameBytes) return "";
  return "is " + std::to_string(size) + " bytes; a results directory name is at most " +
         std::to_string(kMaxNameBytes) + " bytes";
}

// A name for a message: long names cut after 40 bytes (at a character boundary).
std::string Shown(const std::string& name) {
  if (name.size() <= 60) return name;
  size_t end = 40;
  while (end > 0 && (static_cast<unsigned char>(name[end]) & 0xC0) == 0x80) --end;
  return name.substr(0, end) + "...";
}

// Why a suite or cell name cannot name a results directory, or "" when it can. Results go
// to ROOT/<suite>/<cell>/seed-K: a '/' would nest directories, ".." would leave the root,
// and a leading '.' is how temporary result directories are hidden (readers skip them).
std::string BadDirectoryName(const std::string& name) {
  if (name.empty()) return "must not be empty";
  if (name == "." || name == "..") return "cannot name a results directory";
  if (name[0] == '.') return "must not start with '.' (hidden directories hold temporary results)";
  // seed-<k> is a run's directory: a cell of that name would read as a run (forage status).
  if (name.size() > 5 && name.rfind("seed-", 0) == 0 &&
      name.find_first_not_of("0123456789", 5) == std::string::npos) {
    return "must not have the form seed-<k> (that is a run's directory)";
  }
  for (char c : name) {
    if (c == '/' || c == '\\')
      return "must not contain '" + std::string(1, c) + "' (it names a directory)";
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      return "must not contain control characters";
  }
  return TooLong(name.size());
}

std::string ValueName(const ParamValue& v) {
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  return FormatValue(v);
}

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// The longest candidate of 3 or more characters that `word` starts with
// (case-insensitively), else "".
std::string PrefixMatch(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  for (const std::string& c : candidates) {
    if (c.size() < 3 || c.size() > word.size() || c.size() <= best.size()) continue;
    bool prefix = true;
    for (size_t i = 0; i < c.size() && prefix; ++i) {
      prefix = std::tolower(static_cast<unsigned char>(word[i])) ==
               std::tolower(static_cast<unsigned char>(c[i]));
    }
    if (prefix) best = c;
  }
  return best;
}

std::string WhereKeyBelongs(const std::string& key) {
  for (const ParamSpec& p : AllParams()) {
    if (p.key == key) return "'" + key + "' belongs in [" + std::string(p.table) + "]";
  }
  return "no table has a key '" + key + "'";
}

}  // namespace suite
}  // namespace forage
