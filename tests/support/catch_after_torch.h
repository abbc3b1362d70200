// Catch2's CHECK in a test file that includes LibTorch: c10 defines its own CHECK (a fatal
// log that Catch neither counts nor reports, and that drops INFO), so such a file includes
// this header after all the others. The test case below fails in any file where CHECK is
// not Catch's.
#pragma once

#include <catch2/catch.hpp>
#include <string>

#undef CHECK
#define CHECK(...) \
  INTERNAL_CATCH_TEST("CHECK", Catch::ResultDisposition::ContinueOnFailure, __VA_ARGS__)

#define FORAGE_STRING_AFTER_EXPANSION(...) FORAGE_STRING(__VA_ARGS__)
#define FORAGE_STRING(...) #__VA_ARGS__

namespace {
TEST_CASE("CHECK is Catch's in " __BASE_FILE__) {
  // What CHECK expands to here: Catch's assertion handler, not c10's logger.
  const std::string expansion = FORAGE_STRING_AFTER_EXPANSION(CHECK(true));
  REQUIRE(expansion.find("MessageLogger") == std::string::npos);
  REQUIRE(expansion.find("AssertionHandler") != std::string::npos);
}
}  // namespace
