// SHA-256 through OpenSSL: known answers, and every committed run's config_sha256 is
// still the hash of its resolved config (the hashes of the record never change).
#include <catch2/catch.hpp>
#include <filesystem>
#include <regex>
#include <string>

#include "core/sha256.h"
#include "config/config.h"
#include "suite/loader.h"
#include "support/test_files.h"

namespace forage {
namespace {
namespace fs = std::filesystem;

TEST_CASE("sha256: FIPS 180-4 known answers") {
  CHECK(Sha256Hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(Sha256Hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(Sha256Hex(std::string(1000000, 'a')) ==
        "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("sha256: every committed run's config_sha256 is its resolved config's hash") {
  static const std::regex kSha("\"config_sha256\": \"([0-9a-f]{64})\"");
  int checked = 0;
  for (const char* root : {"/tests/golden", "/results"}) {
    const fs::path base = fs::path(FORAGE_SOURCE_DIR) / (root + 1);
    if (!fs::exists(base)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(base)) {
      if (entry.path().filename() != "manifest.json") continue;
      const fs::path dir = entry.path().parent_path();
      if (!fs::exists(dir / "config.toml")) continue;
      std::smatch m;
      const std::string manifest = testing::ReadText(entry.path());
      REQUIRE(std::regex_search(manifest, m, kSha));
      const Suite suite = LoadSuite((dir / "config.toml").string());
      const Config& config = suite.cells.front().config;
      INFO(dir.string());
      CHECK(Sha256Hex(ResolvedToml(config, config.run.seeds.front(), /*results_only=*/true)) == m[1].str());
      ++checked;
    }
  }
  CHECK(checked >= 20);
}

}  // namespace
}  // namespace forage
