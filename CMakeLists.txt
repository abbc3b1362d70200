cmake_minimum_required(VERSION 3.25)
project(forage LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Not -ffast-math: results must be bit-identical across builds of the same source.
set(CMAKE_CXX_FLAGS_RELEASE "-O2")
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

option(FORAGE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(FORAGE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Torch REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Catch2 REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED)

# The numerics mode (numerics/numerics.h): torch-free, every computing executable calls it.
add_library(forage_numerics STATIC src/numerics/numerics.cc)
target_include_directories(forage_numerics PUBLIC src)
target_link_libraries(forage_numerics PUBLIC ${CMAKE_DL_LIBS})

# The git commit of the source tree, refreshed at every build (cmake/git_commit.cmake).
add_custom_target(forage_git_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/git_commit.h
          -P ${CMAKE_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/git_commit.h)

# The simulator and the suite loader: no torch, so they build and test in seconds.
add_library(forage_sim STATIC
  src/core/random.cc
  src/core/sha256.cc
  src/env/world.cc
  src/agents/scripted.cc
  src/suite/params.cc
  src/suite/loader.cc
  src/learn/cost_model.cc
  src/core/files.cc
  src/run/simulate.cc
)
target_include_directories(forage_sim PUBLIC src)
find_package(OpenSSL REQUIRED)
target_link_libraries(forage_sim PUBLIC tomlplusplus::tomlplusplus Threads::Threads OpenSSL::Crypto)

# The run directory's format: schema, manifest, completeness (torch-free).
find_package(nlohmann_json REQUIRED)
add_library(forage_results STATIC
  src/results/schema.cc
  src/results/run_dir.cc
  src/results/publish.cc
)
target_link_libraries(forage_results PUBLIC forage_sim nlohmann_json::nlohmann_json)

# Slurm submit and status, which read run directories through forage_results.
add_library(forage_cluster STATIC src/run/slurm.cc)
target_link_libraries(forage_cluster PUBLIC forage_results)

# `forage verify`: new results against a published record, through forage_results.
add_library(forage_verify STATIC src/verify/verify.cc)
target_link_libraries(forage_verify PUBLIC forage_results)

# Learning: the only library that includes torch.
add_library(forage_learn STATIC
  src/learn/torch_learners.cc
)
target_link_libraries(forage_learn PUBLIC forage_sim forage_numerics ${TORCH_LIBRARIES} OpenMP::OpenMP_CXX)

add_library(forage_runner STATIC
  src/run/runner.cc
  src/run/episode.cc
  src/run/step_timer.cc
  src/run/version.cc
)
target_link_libraries(forage_runner PUBLIC forage_learn forage_results)
add_dependencies(forage_runner forage_git_commit)
target_include_directories(forage_runner PRIVATE ${CMAKE_BINARY_DIR}/generated)

add_executable(forage src/run/main.cc)
target_link_libraries(forage PRIVATE forage_runner forage_verify forage_cluster CLI11::CLI11)

enable_testing()
add_executable(forage_tests_sim
  tests/main.cc
  tests/core/random_test.cc
  tests/core/sha256_test.cc
  tests/learn/cost_model_test.cc
  tests/env/world_test.cc
  tests/agents/scripted_test.cc
  tests/suite/loader_test.cc
  tests/run/simulate_test.cc
  tests/run/slurm_test.cc
)
target_link_libraries(forage_tests_sim PRIVATE forage_sim forage_cluster Catch2::Catch2)
target_compile_definitions(forage_tests_sim PRIVATE FORAGE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME sim COMMAND forage_tests_sim)

add_executable(forage_tests_learn
  tests/main_learn.cc
  tests/learn/learn_test.cc
  tests/run/runner_test.cc
)
target_link_libraries(forage_tests_learn PRIVATE forage_runner Catch2::Catch2)
target_compile_definitions(forage_tests_learn PRIVATE FORAGE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME learn COMMAND forage_tests_learn)

# The command line, as a user types it.
add_test(NAME cli COMMAND bash ${CMAKE_SOURCE_DIR}/tests/cli_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})

add_executable(forage_bench
  bench/main.cc
  bench/env_bench.cc
  bench/learn_bench.cc
)
target_link_libraries(forage_bench PRIVATE forage_runner benchmark::benchmark)
add_test(NAME resume COMMAND bash ${CMAKE_SOURCE_DIR}/tests/run/resume_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})
add_test(NAME regression COMMAND bash ${CMAKE_SOURCE_DIR}/ci/regression.sh $<TARGET_FILE:forage> /usr/bin/python3)
add_test(NAME plots COMMAND /usr/bin/python3 -m unittest discover -s tests/plots WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME output_errors COMMAND bash ${CMAKE_SOURCE_DIR}/tests/run/output_errors_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})
add_test(NAME plots_committed COMMAND bash ${CMAKE_SOURCE_DIR}/tests/plots/committed_results_test.sh ${CMAKE_SOURCE_DIR} /usr/bin/python3)
add_test(NAME numerics COMMAND bash ${CMAKE_SOURCE_DIR}/tests/run/numerics_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})
add_test(NAME verify COMMAND bash ${CMAKE_SOURCE_DIR}/tests/verify/verify_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})
add_test(NAME trust COMMAND bash ${CMAKE_SOURCE_DIR}/tests/run/trust_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})
add_test(NAME signal COMMAND bash ${CMAKE_SOURCE_DIR}/tests/run/signal_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})
# docs/params.md is `forage params`: regenerate it with `make params-doc` when a key changes.
add_test(NAME params_doc COMMAND bash -c "$<TARGET_FILE:forage> params | diff -u ${CMAKE_SOURCE_DIR}/docs/params.md - && echo '1 passed, 0 failed'")
# The Python side reads the schema from plots/schema.json: it must be what forage prints.
add_test(NAME schema_doc COMMAND bash -c "$<TARGET_FILE:forage> schema --json | diff -u ${CMAKE_SOURCE_DIR}/plots/schema.json - && echo '1 passed, 0 failed'")
