// The Catch2 main of the tests that compute with LibTorch: the numerics mode first
// (FORAGE_NUMERICS, portable by default), as forage's own main does.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "learn/team.h"
#include "numerics/numerics.h"

int main(int argc, char** argv) {
  forage::numerics::SetUpFromEnvironment();
  forage::InitLearningThread();
  return Catch::Session().run(argc, argv);
}
