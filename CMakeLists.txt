cmake_minimum_required(VERSION 3.25)
project(forage LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# Every library is position-independent: the Python extensions (src/python) link them.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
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

# One library per folder of src/, in the order of the data flow; only forage_learn
# includes torch, so everything else builds and tests in seconds.
find_package(OpenSSL REQUIRED)
find_package(nlohmann_json REQUIRED)
add_library(forage_core STATIC src/core/random.cc src/core/sha256.cc src/core/files.cc)
target_include_directories(forage_core PUBLIC src)
target_link_libraries(forage_core PUBLIC Threads::Threads OpenSSL::Crypto)

add_library(forage_env STATIC src/env/world.cc)
target_link_libraries(forage_env PUBLIC forage_core)

add_library(forage_agents STATIC src/agents/scripted.cc)
target_link_libraries(forage_agents PUBLIC forage_env)

# The Config aggregate and the parameter registry, below the loader and the learners.
add_library(forage_config STATIC src/config/params.cc)
target_link_libraries(forage_config PUBLIC forage_env)

add_library(forage_suite STATIC src/suite/loader.cc src/suite/sweep.cc src/suite/names.cc
  src/suite/select.cc)
target_link_libraries(forage_suite PUBLIC forage_config tomlplusplus::tomlplusplus)

# The run directory's format: schema, manifest, tables, traces, publishing.
add_library(forage_results STATIC
  src/results/schema.cc
  src/results/run_dir.cc
  src/results/publish.cc
  src/results/manifest.cc
  src/results/trace.cc
)
target_link_libraries(forage_results PUBLIC forage_config nlohmann_json::nlohmann_json)

# `forage simulate`: scripted teams, no learning.
add_library(forage_sim STATIC src/sim/simulate.cc)
target_link_libraries(forage_sim PUBLIC forage_agents forage_config forage_results)

# The cost model of learning (learn/cost_model.h) is torch-free: a library of its own, so
# that list, submit and the torch-free tests use it without LibTorch.
add_library(forage_cost_model STATIC src/learn/cost_model.cc)
target_link_libraries(forage_cost_model PUBLIC forage_config nlohmann_json::nlohmann_json)
# bench/calibration.json is looked for under the working directory, then the source tree.
target_compile_definitions(forage_cost_model PRIVATE FORAGE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The world for Python (src/python): the package forage_env in build/python, the .py files
# beside two extensions: _forage_env (the world, torch-free) and _forage_team (saved teams,
# through forage_train).
set(FORAGE_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with numpy (the first python3 on PATH may lack it)")
set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE ${FORAGE_PYTHON})
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_forage_env src/python/module.cc)
target_link_libraries(_forage_env PRIVATE forage_agents forage_suite)
set_target_properties(_forage_env PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/forage_env)
foreach(py __init__.py spaces.py vector.py)
  configure_file(src/python/forage_env/${py} ${CMAKE_BINARY_DIR}/python/forage_env/${py} COPYONLY)
endforeach()

# Slurm submit and status, which read run directories through forage_results.
add_library(forage_cluster STATIC
  src/cluster/process.cc
  src/cluster/batch_script.cc
  src/cluster/submit.cc
  src/cluster/status.cc
  src/cluster/text.cc
)
target_link_libraries(forage_cluster PUBLIC forage_results)

# `forage verify`: new results against a published record, through forage_results.
add_library(forage_verify STATIC src/verify/verify.cc)
target_link_libraries(forage_verify PUBLIC forage_results)

# Learning: the only library that includes torch.
add_library(forage_learn STATIC
  src/learn/factory.cc
)
target_link_libraries(forage_learn PUBLIC forage_config forage_cost_model forage_numerics ${TORCH_LIBRARIES} OpenMP::OpenMP_CXX)

# One run from start to files, the plan of a `forage run`, the scheduler and progress.
add_library(forage_train STATIC
  src/train/execute.cc
  src/train/plan.cc
  src/train/scheduler.cc
  src/train/progress.cc
  src/train/episode.cc
  src/train/evaluate.cc
  src/train/step_timer.cc
  src/train/version.cc
  src/train/saved_team.cc
  src/train/probe.cc
  src/train/run_tables.cc
  src/train/external.cc
)
target_link_libraries(forage_train PUBLIC forage_learn forage_agents forage_suite forage_results forage_cost_model)
add_dependencies(forage_train forage_git_commit)
target_include_directories(forage_train PRIVATE ${CMAKE_BINARY_DIR}/generated)

# Saved teams for Python (forage_env.load_team): beside _forage_env in build/python.
pybind11_add_module(_forage_team src/python/team_module.cc)
target_link_libraries(_forage_team PRIVATE forage_train)
set_target_properties(_forage_team PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/forage_env)

# The command line: one file per subcommand, each registering itself (src/cli/command.h).
add_executable(forage
  src/cli/main.cc
  src/cli/run.cc
  src/cli/list.cc
  src/cli/validate.cc
  src/cli/verify.cc
  src/cli/simulate.cc
  src/cli/eval.cc
  src/cli/params.cc
  src/cli/submit.cc
)
target_link_libraries(forage PRIVATE forage_train forage_sim forage_verify forage_cluster CLI11::CLI11)

enable_testing()
add_executable(forage_tests_sim
  tests/main.cc
  tests/core/random_test.cc
  tests/core/sha256_test.cc
  tests/learn/cost_model_test.cc
  tests/env/world_test.cc
  tests/agents/scripted_test.cc
  tests/suite/loader_test.cc
  tests/sim/simulate_test.cc
  tests/results/run_dir_test.cc
  tests/cluster/process_test.cc
  tests/cluster/batch_script_test.cc
  tests/cluster/submit_test.cc
  tests/cluster/status_test.cc
  tests/verify/cell_rule_test.cc
)
target_link_libraries(forage_tests_sim PRIVATE forage_sim forage_suite forage_cost_model forage_cluster forage_verify Catch2::Catch2)
target_compile_definitions(forage_tests_sim PRIVATE FORAGE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# The helpers every test shares: #include "support/test_files.h".
target_include_directories(forage_tests_sim PRIVATE tests)
add_test(NAME sim COMMAND forage_tests_sim)

add_executable(forage_tests_learn
  tests/main_learn.cc
  tests/learn/learn_test.cc
  tests/learn/approaches_test.cc
  tests/train/runner_test.cc
  tests/train/probe_test.cc
)
target_link_libraries(forage_tests_learn PRIVATE forage_train Catch2::Catch2)
target_compile_definitions(forage_tests_learn PRIVATE FORAGE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# The helpers every test shares: #include "support/test_files.h".
target_include_directories(forage_tests_learn PRIVATE tests)
add_test(NAME learn COMMAND forage_tests_learn)

# The command line, as a user types it.
add_test(NAME cli COMMAND bash ${CMAKE_SOURCE_DIR}/tests/cli_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})

add_executable(forage_bench
  bench/main.cc
  bench/env_bench.cc
  bench/learn_bench.cc
)
target_link_libraries(forage_bench PRIVATE forage_train benchmark::benchmark)
add_test(NAME resume COMMAND bash ${CMAKE_SOURCE_DIR}/tests/run/resume_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})
add_test(NAME regression COMMAND bash ${CMAKE_SOURCE_DIR}/ci/regression.sh $<TARGET_FILE:forage> /usr/bin/python3)
add_test(NAME plots COMMAND /usr/bin/python3 -m unittest discover -s tests/plots WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME output_errors COMMAND bash ${CMAKE_SOURCE_DIR}/tests/run/output_errors_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})
add_test(NAME plots_committed COMMAND bash ${CMAKE_SOURCE_DIR}/tests/plots/committed_results_test.sh ${CMAKE_SOURCE_DIR} /usr/bin/python3)
add_test(NAME numerics COMMAND bash ${CMAKE_SOURCE_DIR}/tests/run/numerics_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})
add_test(NAME verify COMMAND bash ${CMAKE_SOURCE_DIR}/tests/verify/verify_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})
add_test(NAME trust COMMAND bash ${CMAKE_SOURCE_DIR}/tests/run/trust_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})
# run.plan: the analysis plan's sha256 in every manifest, and resumes refused when it changed.
add_test(NAME plan COMMAND bash ${CMAKE_SOURCE_DIR}/tests/run/plan_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})
add_test(NAME signal COMMAND bash ${CMAKE_SOURCE_DIR}/tests/run/signal_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})
add_test(NAME build_dir COMMAND bash ${CMAKE_SOURCE_DIR}/tests/run/build_dir_test.sh ${CMAKE_SOURCE_DIR})
add_test(NAME communication_study COMMAND bash ${CMAKE_SOURCE_DIR}/tests/run/communication_study_test.sh ${CMAKE_SOURCE_DIR})
add_test(NAME ci_scripts COMMAND /usr/bin/python3 -m unittest discover -s tests/ci WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME learning COMMAND bash ${CMAKE_SOURCE_DIR}/tests/run/learning_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})
# forage_env from Python (pytest): the simulate trace step for step, PettingZoo's API rules.
add_test(NAME python COMMAND ${FORAGE_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python)
set_tests_properties(python PROPERTIES ENVIRONMENT
  "PYTHONPATH=${CMAKE_BINARY_DIR}/python;FORAGE=$<TARGET_FILE:forage>")
# docs/params.md is `forage params`: regenerate it with `make params-doc` when a key changes.
add_test(NAME function_length COMMAND ${FORAGE_PYTHON} ${CMAKE_SOURCE_DIR}/ci/check_function_length.py)
add_test(NAME params_doc COMMAND bash -c "$<TARGET_FILE:forage> params | diff -u ${CMAKE_SOURCE_DIR}/docs/params.md - && echo '1 passed, 0 failed'")
# The Python side reads the schema from plots/schema.json: it must be what forage prints.
add_test(NAME schema_doc COMMAND bash -c "$<TARGET_FILE:forage> schema --json | diff -u ${CMAKE_SOURCE_DIR}/plots/schema.json - && $<TARGET_FILE:forage> schema --markdown | diff -u ${CMAKE_SOURCE_DIR}/docs/results-format.md - && echo '2 passed, 0 failed'")
# forage eval: a run's saved networks give its eval.csv again (run.save_models).
add_test(NAME eval COMMAND bash ${CMAKE_SOURCE_DIR}/tests/run/eval_test.sh $<TARGET_FILE:forage> ${CMAKE_SOURCE_DIR})
# Every repository path and make target that a doc or a comment names exists.
add_test(NAME paths COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/ci/check_paths.py ${CMAKE_SOURCE_DIR})
