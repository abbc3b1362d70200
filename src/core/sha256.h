// SHA-256 of a byte string, as lowercase hex (OpenSSL). For config_sha256 and the
// checksums of result files.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace forage {
std::string Sha256Hex(std::string_view data);

// SHA-256 of a file's bytes, read in blocks (a large file never sits in memory whole);
// nullopt when it cannot be read.
std::optional<std::string> Sha256FileHex(const std::string& path);
}  // namespace forage
