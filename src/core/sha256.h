// SHA-256 of a byte string, as lowercase hex (FIPS 180-4). Used for config_sha256.
#pragma once

#include <string>
#include <string_view>

namespace forage {
std::string Sha256Hex(std::string_view data);
}  // namespace forage
