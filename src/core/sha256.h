// SHA-256 of a byte string, as lowercase hex (OpenSSL). For config_sha256 and the
// checksums of result files.
#pragma once

#include <string>
#include <string_view>

namespace forage {
std::string Sha256Hex(std::string_view data);
}  // namespace forage
