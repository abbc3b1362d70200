// What the loader's messages and checks say about names: the closest known key to a
// misspelt one, and whether a suite or cell name can name a results directory.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "config/config.h"
#include "suite/loader.h"

namespace forage::suite {

// The longest name of a directory (NAME_MAX on Linux file systems, in bytes).
inline constexpr size_t kMaxNameBytes = 255;

// Why a name of `size` bytes is too long for a results directory, or "".
std::string TooLong(size_t size);
// A name for a message: long names cut after 40 bytes (at a character boundary).
std::string Shown(const std::string& name);
// Why a suite or cell name cannot name a results directory, or "" when it can.
std::string BadDirectoryName(const std::string& name);
// A value as a cell name shows it: strings bare, the rest as TOML.
std::string ValueName(const ParamValue& v);
// "a, b, c".
std::string Join(const std::vector<std::string>& items);
// The longest candidate of 3 or more characters that `word` starts with
// (case-insensitively), else "".
std::string PrefixMatch(const std::string& word, const std::vector<std::string>& candidates);
// "'key' belongs in [table]", or that no table has it.
std::string WhereKeyBelongs(const std::string& key);

}  // namespace forage::suite
